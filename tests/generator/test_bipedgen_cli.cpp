// The bipedgen command line on bad input: a bad link table exits non-zero naming file:line:field,
// a bad --passive set exits 2 with a clear message, and in both cases nothing is written. Good runs
// are deterministic: two runs, on any number of threads, give byte-identical files.
// Runs the built bipedgen (BIPEDGEN_EXE) with std::system in scratch directories under WORK_DIR.
#include <doctest/doctest.h>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "bipedgen_run.h"

namespace fs = std::filesystem;
using namespace bipedgen_run;

namespace {

const std::string kLeines = MODELS_DIR "/leines2010.toml";
const std::string kWalker = CONSUMER_DIR "/walker.toml";

/// leines2010.toml with the first `old` after `anchor` replaced by `repl`, written to tables/<name>.
fs::path bad_table(const std::string& name, const std::string& anchor, const std::string& old,
                   const std::string& repl) {
  std::string text = slurp(kLeines);
  size_t a = text.find(anchor);
  REQUIRE(a != std::string::npos);
  size_t pos = text.find(old, a);
  REQUIRE(pos != std::string::npos);
  text.replace(pos, old.size(), repl);
  fs::path p = kWork / "tables" / name;
  spit(p, text);
  return p;
}

/// The run failed with `code` and wrote nothing: `out` does not exist (when `existed` is false) or
/// is still empty.
void expect_refused(const Run& r, int code, const fs::path& out, bool existed) {
  INFO("stderr: " << r.err);
  CHECK(r.code == code);
  CHECK(r.out.empty());
  CHECK(r.err.rfind("bipedgen: ", 0) == 0);
  if (existed)
    CHECK_MESSAGE(is_empty_dir(out), out << " is no longer empty");
  else
    CHECK_MESSAGE(!fs::exists(out), out << " was created");
}

}  // namespace

TEST_CASE("bipedgen: a bad link table is refused, naming file:line:field, and nothing is written") {
  struct Case {
    std::string name, anchor, old, repl;
    long line;
    std::string field;
  };
  // Lines are those of models/leines2010.toml (checked against the file below).
  const std::vector<Case> cases = {
      {"negative-mass.toml", "name = \"right_shank\"", "mass = 4.38", "mass = -4.38", 37, "link[2].mass"},
      {"nan-inertia.toml", "name = \"right_shank\"", "inertia = 0.0739", "inertia = nan", 38, "link[2].inertia"},
      {"malformed.toml", "name = \"right_shank\"", "length = 0.4403", "length = = 0.4403", 35, "toml"},
      {"unknown-parent.toml", "name = \"left_shank\"", "parent = \"left_thigh\"", "parent = \"left_thig\"", 51,
       "link[4].parent"},
      {"cycle.toml", "name = \"right_thigh\"", "parent = \"torso\"", "parent = \"right_shank\"", 24, "link[1].parent"},
      {"unknown-field.toml", "name = \"torso\"", "inertia = 11.075", "inertia_ = 11.075", 20, "link[0].inertia_"},
      {"com-outside.toml", "name = \"left_thigh\"", "com = 0.1729", "com = 0.5", 45, "link[3].com"},
      {"foot-link.toml", "name = \"left\"", "link = \"left_shank\"", "link = \"left_foot\"", 69, "foot[1].link"},
      {"coordinates.toml", "name = \"right\"", "\"left_knee\"]", "\"left_knee\", \"left_knee\"]", 65,
       "foot[0].coordinates"},
  };
  const std::string base = slurp(kLeines);
  for (const Case& c : cases) {
    CAPTURE(c.name);
    const fs::path table = bad_table(c.name, c.anchor, c.old, c.repl);
    // The edited line is where the test expects the error.
    REQUIRE(slurp(table) != base);
    const std::string where = table.string() + ":" + std::to_string(c.line) + ": " + c.field + ": ";

    const fs::path out = fresh("bad-table-out");
    Run r = bipedgen("--model " + quote(table.string()) + " --out " + quote(out.string()));
    CHECK(r.code != 0);
    CHECK_MESSAGE(r.err.find(where) != std::string::npos, "stderr: " << r.err << "expected: " << where);
    expect_refused(r, 2, out, false);

    // An existing, empty --out directory stays empty.
    fs::create_directories(out);
    r = bipedgen("--model " + quote(table.string()) + " --out " + quote(out.string()) + " --quiet");
    CHECK(r.err.find(where) != std::string::npos);
    expect_refused(r, 2, out, true);
  }
}

TEST_CASE("bipedgen: a bad link table leaves the output of an earlier good run as it was") {
  const fs::path out = fresh("bad-table-earlier");
  REQUIRE(bipedgen("--model " + quote(kLeines) + " --out " + quote(out.string()) + " --quiet").code == 0);
  const auto before = snapshot(out);
  REQUIRE(before.size() == 48);
  const fs::path table = bad_table("later.toml", "name = \"right_shank\"", "mass = 4.38", "mass = 0");
  Run r = bipedgen("--model " + quote(table.string()) + " --out " + quote(out.string()));
  CHECK(r.code == 2);
  CHECK(r.err.find(table.string() + ":37: link[2].mass: must be positive") != std::string::npos);
  CHECK(snapshot(out) == before);
}

TEST_CASE("bipedgen --version names the generator and its version") {
  const Run r = bipedgen("--version");
  CHECK(r.code == 0);
  CHECK(r.out.rfind("bipedgen 0.", 0) == 0);
}

TEST_CASE("bipedgen: a link table that does not exist") {
  const fs::path out = fresh("missing-table-out");
  const std::string missing = (kWork / "tables" / "no-such-table.toml").string();
  Run r = bipedgen("--model " + quote(missing) + " --out " + quote(out.string()));
  CHECK(r.err.find(missing) != std::string::npos);
  expect_refused(r, 2, out, false);
}

TEST_CASE("bipedgen: a bad --passive set exits 2 with a clear message and writes nothing") {
  struct Case {
    std::string model, args, message;
  };
  const std::vector<Case> cases = {
      {kLeines, "--passive right_kne", "bipedgen: --passive: unknown joint 'right_kne'"},
      {kLeines, "--passive right_kne --locked", "bipedgen: --passive: unknown joint 'right_kne'"},
      {kLeines, "--passive right_knee,,left_knee",
       "bipedgen: --passive: 'right_knee,,left_knee' holds an empty joint name"},
      {kLeines, "--passive ,right_knee", "holds an empty joint name"},
      {kLeines, "--passive right_knee, --locked", "holds an empty joint name"},
      // The swing foot's ankle is not a joint of the phase.
      {kLeines, "--phase right --passive left_ankle",
       "bipedgen: --passive: joint 'left_ankle' is not a joint of the right_ssp support phase"},
      {kLeines, "--phase left --passive right_ankle --locked",
       "bipedgen: --passive: joint 'right_ankle' is not a joint of the left_ssp support phase"},
      // With --phase all the right phase succeeds, the left one is refused: still nothing is written.
      {kLeines, "--passive right_ankle",
       "bipedgen: --passive: joint 'right_ankle' is not a joint of the left_ssp support phase"},
      // Every joint passive: nothing is actuated.
      {kLeines, "--phase right --passive right_knee,right_hip,left_hip,right_ankle,left_knee", "holds every joint"},
      {kLeines,
       "--phase left --passive left_knee,left_hip,right_hip,left_ankle,right_knee --locked --no-single-joint-variants",
       "holds every joint"},
      // Duplicates.
      {kLeines, "--phase right --passive right_knee,right_knee", "joint 'right_knee' is listed twice"},
      {kLeines, "--passive right_knee,left_hip,right_knee --locked", "joint 'right_knee' is listed twice"},
      // The two-link compass walker: two coordinates per phase.
      {kWalker, "--phase right --passive right_ankle,hip", "holds every joint"},
      {kWalker, "--phase right --passive hip,right_ankle --locked", "holds every joint"},
      {kWalker, "--phase left --passive hip,hip", "joint 'hip' is listed twice"},
      {kWalker, "--phase left --passive right_ankle", "joint 'right_ankle' is not a joint of the left_ssp"},
      {kWalker, "--passive knee", "unknown joint 'knee'"},
      // Other usage errors exit 2 as well.
      {kLeines, "--locked", "bipedgen: --locked needs --passive"},
      {kLeines, "--phase middle --passive right_knee", "bipedgen: --phase: 'middle' is neither 'all' nor a foot"},
      {kLeines, "--namespace 2nd_model", "bipedgen: --namespace: '2nd_model' is not a C++ identifier"},
      {kLeines, "--namespace leines2010::v2", "bipedgen: --namespace: 'leines2010::v2' is not a C++ identifier"},
      {kLeines, "--namespace int", "bipedgen: --namespace: 'int' is a C++ keyword"},
      {kLeines, "--namespace and_eq", "is a C++ keyword"},
      {kLeines, "--namespace model__v2", "bipedgen: --namespace: 'model__v2' is reserved in C++"},
      {kLeines, "--namespace _Model", "is reserved in C++"},
      {kLeines, "--namespace std", "bipedgen: --namespace: 'std' is a name the generated code refers to"},
      {kLeines, "--namespace linux", "bipedgen: --namespace: 'linux' is a macro"},
  };
  for (const Case& c : cases) {
    CAPTURE(c.model);
    CAPTURE(c.args);
    const fs::path out = fresh("bad-passive-out");
    Run r = bipedgen("--model " + quote(c.model) + " --out " + quote(out.string()) + " " + c.args);
    CHECK_MESSAGE(r.err.find(c.message) != std::string::npos, "stderr: " << r.err);
    expect_refused(r, 2, out, false);
    fs::create_directories(out);
    r = bipedgen("--model " + quote(c.model) + " --out " + quote(out.string()) + " " + c.args);
    CHECK(r.err.find(c.message) != std::string::npos);
    expect_refused(r, 2, out, true);
  }
}

TEST_CASE("bipedgen: good --passive sets on the two-link walker") {
  const fs::path out = fresh("walker-locked-hip");
  Run r = bipedgen("--model " + quote(kWalker) + " --out " + quote(out.string()) +
                   " --phase right --passive hip --locked --no-single-joint-variants --quiet");
  INFO("stderr: " << r.err);
  CHECK(r.code == 0);
  CHECK(r.out.empty());  // --quiet
  std::vector<std::string> names;
  for (const auto& [name, text] : snapshot(out)) names.push_back(name);
  CHECK(names == std::vector<std::string>{"registry.cpp", "registry.h", "right_ssp.cpp", "right_ssp.h",
                                          "right_ssp_locked_hip.cpp", "right_ssp_locked_hip.h", "sin_cos.h",
                                          "variant_registry.h"});
  CHECK(slurp(out / "right_ssp_locked_hip.h").find("inline constexpr int num_q = 1;") != std::string::npos);

  // Every single-joint variant of both phases: 2 × (1 + 2 free + 2 locked), 2 files each, + 4.
  const fs::path all = fresh("walker-all");
  r = bipedgen("--model " + quote(kWalker) + " --out " + quote(all.string()));
  CHECK(r.code == 0);
  CHECK(r.out.find("10 variants") != std::string::npos);
  CHECK(snapshot(all).size() == 24);
}

TEST_CASE("bipedgen: two runs into two fresh directories, on 1 and on 3 threads, give byte-identical files") {
  struct Case {
    std::string model, args;
    size_t files;
  };
  const std::vector<Case> cases = {
      {kLeines, "", 48},
      {MODELS_DIR "/five-link-walker.toml", "--phase left --passive right_knee,left_hip --locked", 28},
      {kWalker, "--passive hip --symbolic-parameters", 24},
  };
  for (const Case& c : cases) {
    CAPTURE(c.model);
    CAPTURE(c.args);
    const fs::path a = fresh("determinism-a"), b = fresh("determinism-b");
    Run ra = bipedgen("--model " + quote(c.model) + " --out " + quote(a.string()) + " " + c.args + " --jobs 1");
    Run rb = bipedgen("--model " + quote(c.model) + " --out " + quote(b.string()) + " " + c.args + " --jobs 3 --quiet");
    REQUIRE_MESSAGE(ra.code == 0, ra.err);
    REQUIRE_MESSAGE(rb.code == 0, rb.err);
    CHECK(rb.out.empty());
    const auto sa = snapshot(a), sb = snapshot(b);
    CHECK(sa.size() == c.files);
    CHECK(sa.size() == sb.size());
    for (const auto& entry : sa) {
      const auto& name = entry.first;
      const auto& text = entry.second;  // not bound: CAPTURE cannot capture a binding in C++17
      CAPTURE(name);
      CHECK(name.find(".tmp") == std::string::npos);
      auto it = sb.find(name);
      REQUIRE(it != sb.end());
      CHECK_MESSAGE(it->second == text, name << " differs between the two runs");
    }
  }
}

TEST_CASE("bipedgen: an --out that is a file is refused and left alone") {
  const fs::path out = fresh("out-is-a-file");
  spit(out, "not a directory\n");
  Run r = bipedgen("--model " + quote(kLeines) + " --out " + quote(out.string()));
  CHECK(r.code == 2);
  CHECK(r.err.rfind("bipedgen: ", 0) == 0);
  CHECK(r.err.find(out.filename().string()) != std::string::npos);
  CHECK(slurp(out) == "not a directory\n");
}

TEST_CASE("bipedgen: --libm-trig changes only sin_cos.h; --namespace only the namespace") {
  const fs::path base = fresh("trig-inline"), libm = fresh("trig-libm"), renamed = fresh("trig-namespace");
  const std::string args = " --phase right --no-single-joint-variants --quiet";
  REQUIRE(bipedgen("--model " + quote(kLeines) + " --out " + quote(base.string()) + args).code == 0);
  REQUIRE(bipedgen("--model " + quote(kLeines) + " --out " + quote(libm.string()) + args + " --libm-trig").code == 0);
  REQUIRE(
      bipedgen("--model " + quote(kLeines) + " --out " + quote(renamed.string()) + args + " --namespace leines2010_v2")
          .code == 0);
  const auto a = snapshot(base), b = snapshot(libm), c = snapshot(renamed);
  REQUIRE(a.size() == b.size());
  for (const auto& entry : a) {
    const auto& name = entry.first;
    const auto& text = entry.second;  // not bound: CAPTURE cannot capture a binding in C++17
    CAPTURE(name);
    if (name == "sin_cos.h") {
      CHECK(text.find("sin_table") != std::string::npos);        // the inline evaluation for double
      CHECK(b.at(name).find("sin_table") == std::string::npos);  // libm only
      CHECK(b.at(name).find("--libm-trig") != std::string::npos);
    } else {
      CHECK(b.at(name) == text);
    }
    // The same text with the other namespace (and nothing else renamed).
    std::string expect = text;
    for (size_t at = expect.find("generated::leines2010"); at != std::string::npos;
         at = expect.find("generated::leines2010", at + 1))
      expect.replace(at, 21, "generated::leines2010_v2");
    CHECK(c.at(name) == expect);
  }
  // Every kernel calls sin_cos, not sin or cos.
  const std::string source = a.at("right_ssp.cpp");
  const std::string kernels = source.substr(source.find("\nnamespace "));  // the code, not the banner
  CHECK(source.find("#include \"sin_cos.h\"") != std::string::npos);
  // No sin( or cos( call of its own: each is preceded by a letter, digit or '_' (sin_cos(), inv_cos…).
  for (const char* f : {"sin(", "cos("})
    for (size_t at = kernels.find(f); at != std::string::npos; at = kernels.find(f, at + 1)) {
      CAPTURE(kernels.substr(at > 20 ? at - 20 : 0, 40));
      CHECK((std::isalnum(static_cast<unsigned char>(kernels[at - 1])) || kernels[at - 1] == '_'));
    }
  CHECK(kernels.find("= sin_cos(q[0])") != std::string::npos);
}

TEST_CASE("bipedgen: hostile shapes of input end in a message and exit 1, not a crash") {
  // Regression: a dotted key of 60 000 parts crashed bipedgen (SIGSEGV, exit 139) inside toml++.
  std::string deep = "a";
  for (int i = 1; i < 60000; ++i) deep += ".a";
  const fs::path table = kWork / "tables" / "deep-key.toml";
  spit(table, deep + " = 1\n");
  const fs::path out = fresh("hostile-out");
  Run r = bipedgen("--model " + quote(table.string()) + " --out " + quote(out.string()));
  CHECK(r.err.find(table.string() + ":1: toml: a key of more than 64 dotted parts") != std::string::npos);
  expect_refused(r, 2, out, false);

  // A directory, and a device that never ends.
  // (--quiet where stderr is compared whole: on a loaded machine progress may start before the refusal.)
  r = bipedgen("--model " + quote(MODELS_DIR) + " --out " + quote(out.string()) + " --quiet");
  CHECK(r.err == "bipedgen: " MODELS_DIR ":0: file: is a directory, not a link table\n");
  expect_refused(r, 2, out, false);
  r = bipedgen("--model /dev/zero --out " + quote(out.string()));
  CHECK(r.err.find("/dev/zero:0: file: is larger than") != std::string::npos);
  expect_refused(r, 2, out, false);
}

TEST_CASE("bipedgen: names that would clash are refused before anything is written") {
  // Regression: feet 'r' and 'r_ssp_free_k' with a joint 'k_ssp' gave two variants of one name;
  // bipedgen exited 1 after writing 22 files and 24 temporaries.
  const std::string two_links =
      "[model]\nname = \"clash\"\ngravity = 9.81\n\n"
      "[[link]]\nname = \"a\"\nlength = 1.0\ncom = 0.5\nmass = 1.0\ninertia = 0.1\n\n"
      "[[link]]\nname = \"b\"\nparent = \"a\"\njoint = \"k_ssp\"\nlength = 1.0\ncom = 0.5\nmass = 1.0\ninertia = "
      "0.1\n\n"
      "[[foot]]\nname = \"r\"\nlink = \"b\"\nankle = \"ra\"\n\n"
      "[[foot]]\nname = \"r_ssp_free_k\"\nlink = \"a\"\nankle = \"la\"\n";
  const fs::path table = kWork / "tables" / "clash.toml";
  spit(table, two_links);
  fs::path out = fresh("clash-out");
  Run r = bipedgen("--model " + quote(table.string()) + " --out " + quote(out.string()));
  CHECK(r.err.find(table.string() +
                   ":27: foot[1].name: the variant name 'r_ssp_free_k_ssp' of the full model of foot 'r_ssp_free_k' "
                   "(line 27) is also the variant name of the free variant of joint 'k_ssp' (line 15)") !=
        std::string::npos);
  expect_refused(r, 2, out, false);

  // Regression: a joint named right_hip_left_hip with --passive right_hip,left_hip exited 0 without
  // the requested variant (its name was taken by the single-joint variant of that joint).
  std::string text = slurp(kLeines);
  for (size_t at = text.find("\"right_knee\""); at != std::string::npos; at = text.find("\"right_knee\"", at + 1))
    text.replace(at, 12, "\"right_hip_left_hip\"");
  const fs::path ambiguous = kWork / "tables" / "ambiguous.toml";
  spit(ambiguous, text);
  out = fresh("ambiguous-out");
  r = bipedgen("--model " + quote(ambiguous.string()) + " --out " + quote(out.string()) +
               " --passive right_hip,left_hip --quiet");
  CHECK(r.err ==
        "bipedgen: --passive: the variant name 'right_ssp_free_right_hip_left_hip' of --passive right_hip,left_hip in "
        "the right_ssp support phase is also the variant name of the free variant of joint 'right_hip_left_hip' in the "
        "right_ssp support phase\n");
  expect_refused(r, 2, out, false);
  // ... while asking again for a variant that is emitted anyway is no clash.
  r = bipedgen("--model " + quote(kLeines) + " --out " + quote(out.string()) + " --quiet --passive right_knee");
  CHECK(r.code == 0);
  CHECK(snapshot(out).size() == 48);
}

TEST_CASE("bipedgen: the registry records each variant's phase as derived, not parsed from its name") {
  // Regression: a foot named left_sspx was recorded as phase left_ssp (the name cut at "_ssp").
  std::string text = slurp(kWalker);
  text.replace(text.find("name = \"left\""), 13, "name = \"left_sspx\"");
  const fs::path table = kWork / "tables" / "sspx.toml";
  spit(table, text);
  const fs::path out = fresh("sspx-out");
  const Run r = bipedgen("--model " + quote(table.string()) + " --out " + quote(out.string()) + " --quiet");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  const std::string registry = slurp(out / "registry.cpp");
  CHECK(registry.find("{\"left_sspx_ssp\", \"left_sspx_ssp\", VariantKind::full") != std::string::npos);
  CHECK(registry.find("{\"left_sspx_ssp_free_hip\", \"left_sspx_ssp\", VariantKind::free") != std::string::npos);
  CHECK(registry.find("\"left_ssp\"") == std::string::npos);
}

namespace {

/// The entries of `dir` whose names begin with `prefix`.
std::vector<std::string> entries(const fs::path& dir, const std::string& prefix) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().rfind(prefix, 0) == 0) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

/// The id of a process that has ended (a child, waited for).
long dead_pid() {
  const pid_t child = fork();
  if (child == 0) _exit(0);
  REQUIRE(child > 0);
  int status = 0;
  REQUIRE(waitpid(child, &status, 0) == child);
  return child;
}

}  // namespace

TEST_CASE("bipedgen: a write that fails leaves the previous set, and no temporaries") {
  // Regression: a write failure (ulimit -f 50) left 46 .tmp files, one cut short, in --out.
  const fs::path parent = fresh("write-failure");
  const fs::path out = parent / "gen";
  const std::string args = "--model " + quote(kLeines) + " --out " + quote(out.string()) + " --quiet";
  Run r = bipedgen(args, "ulimit -f 50; ");
  CHECK(r.code == 2);
  CHECK(r.err.find("bipedgen: cannot write " + out.string() + "/") == 0);
  CHECK(r.err.find(": File too large") != std::string::npos);
  CHECK(!fs::exists(out));
  CHECK(entries(parent, "").empty());

  // Over an earlier generation: it stays as it was, byte for byte.
  REQUIRE(bipedgen(args).code == 0);
  const auto before = snapshot(out);
  REQUIRE(before.size() == 48);
  r = bipedgen(args, "ulimit -f 50; ");
  CHECK(r.code == 2);
  CHECK(snapshot(out) == before);
  CHECK(entries(parent, "") == std::vector<std::string>{"gen"});

  // A successful run replaces the whole set: a variant no longer asked for goes with it.
  REQUIRE(bipedgen(args + " --phase right --no-single-joint-variants").code == 0);
  CHECK(snapshot(out).size() == 6);
  CHECK(entries(parent, "") == std::vector<std::string>{"gen"});
}

TEST_CASE("bipedgen: temporaries of runs that are gone are removed, a live run's are not") {
  const fs::path parent = fresh("stale");
  const fs::path out = parent / "gen";
  const std::string args = "--model " + quote(kWalker) + " --out " + quote(out.string()) + " --quiet";
  REQUIRE(bipedgen(args).code == 0);
  const std::string dead = std::to_string(dead_pid()), live = std::to_string(getpid());
  for (const std::string& name : {".gen.bipedgen-tmp-" + dead, ".gen.bipedgen-old-" + dead, ".gen.bipedgen-tmp-" + live,
                                  ".other.bipedgen-tmp-" + dead})
    spit(parent / name / "right_ssp.h", "// Generated by bipedgen, cut short");
  REQUIRE(bipedgen(args).code == 0);
  CHECK(entries(parent, "") ==
        std::vector<std::string>{".gen.bipedgen-tmp-" + live, ".other.bipedgen-tmp-" + dead, "gen"});

  // A run killed between renaming the previous set aside and renaming the new one in (where the
  // two cannot be exchanged at once) left no directory at all: the next run puts the previous
  // set back before it starts, so that a failure then still leaves it.
  const auto before = snapshot(out);
  fs::rename(out, parent / (".gen.bipedgen-old-" + dead));
  const Run r = bipedgen(args, "ulimit -f 1; ");
  CHECK(r.code == 2);
  CHECK(snapshot(out) == before);
  CHECK(entries(parent, ".gen.") == std::vector<std::string>{".gen.bipedgen-tmp-" + live});
}

TEST_CASE("bipedgen: an --out that holds other files, or the working directory, is refused and left alone") {
  const fs::path out = fresh("foreign");
  spit(out / "notes.txt", "mine\n");
  Run r = bipedgen("--model " + quote(kWalker) + " --out " + quote(out.string()) + " --quiet");
  CHECK(r.err == "bipedgen: --out " + out.string() +
                     ": holds 'notes.txt', which bipedgen did not write; bipedgen replaces the directory as a whole, "
                     "so it must be empty or hold an earlier generation\n");
  CHECK(r.code == 2);
  CHECK(snapshot(out) == std::map<std::string, std::string>{{"notes.txt", "mine\n"}});
  r = bipedgen("--model " + quote(kWalker) + " --out .", "cd " + quote(out.string()) + " && ");
  CHECK(r.code == 2);
  CHECK(r.err.find("is the working directory or holds it") != std::string::npos);
  // The .tmp files an earlier bipedgen left are its own: they go with the rest.
  fs::remove(out / "notes.txt");
  spit(out / "right_ssp.h.tmp", "");
  r = bipedgen("--model " + quote(kWalker) + " --out " + quote(out.string()) + " --quiet");
  CHECK(r.code == 0);
  CHECK(!fs::exists(out / "right_ssp.h.tmp"));
}

TEST_CASE("bipedgen: a model larger than the symbolic stage takes is refused before any derivation") {
  // 10 001 links in a chain: validated in a fraction of a second (it took 423 s), then refused with
  // the limit and the table's size. 65 links: the first size past the limit.
  for (int n : {10001, 65}) {
    CAPTURE(n);
    std::string text = "[model]\nname = \"chain\"\ngravity = 9.81\n";
    for (int i = 0; i < n; ++i) {
      text += "\n[[link]]\nname = \"l" + std::to_string(i) + "\"\n";
      if (i > 0) text += "parent = \"l" + std::to_string(i - 1) + "\"\njoint = \"j" + std::to_string(i) + "\"\n";
      text += "length = 0.5\ncom = 0.25\nmass = 1.0\ninertia = 0.02\n";
    }
    text += "\n[[foot]]\nname = \"right\"\nlink = \"l" + std::to_string(n - 1) + "\"\nankle = \"right_ankle\"\n";
    text += "\n[[foot]]\nname = \"left\"\nlink = \"l0\"\nankle = \"left_ankle\"\nat = 0.0\n";
    const fs::path table = kWork / "tables" / "chain.toml", out = fresh("chain-out");
    spit(table, text);
    const Run r = bipedgen("--model " + quote(table.string()) + " --out " + quote(out.string()) + " --quiet");
    // The 65th link's [[link]] header: the root's is on line 5, each further link takes 9 lines.
    CHECK(r.err == "bipedgen: " + table.string() + ":579: link: the table has " + std::to_string(n) +
                       " links; bipedgen derives models of at most 64 (kMaxLinks, generator/model/limits.h)\n");
    expect_refused(r, 2, out, false);
  }
}

TEST_CASE("bipedgen --max-seconds: generation stops at the limit and writes nothing") {
  const fs::path out = fresh("max-seconds-out");
  // Checked between steps: 1 ms is over before the first variant is emitted.
  Run r = bipedgen("--model " + quote(kWalker) + " --out " + quote(out.string()) + " --max-seconds 0.001");
  CHECK(r.err.rfind("bipedgen: stopped after ", 0) == 0);
  CHECK(r.err.find("at the time limit (--max-seconds 0.001), while ") != std::string::npos);
  CHECK(r.err.find("; nothing was written\n") != std::string::npos);
  expect_refused(r, 3, out, false);
  // A step that never ends (reading a FIFO nobody writes to) is stopped by the watcher.
  const fs::path fifo = fresh("never-written.fifo");
  REQUIRE(mkfifo(fifo.c_str(), 0600) == 0);
  r = bipedgen("--model " + quote(fifo.string()) + " --out " + quote(out.string()) + " --max-seconds 0.3");
  CHECK(r.err.find("at the time limit (--max-seconds 0.3), while reading the link table " + fifo.string() +
                   "; nothing was written\n") != std::string::npos);
  expect_refused(r, 3, out, false);
}

TEST_CASE("bipedgen --max-memory-mb: generation stops when its resident memory passes the limit") {
  const fs::path out = fresh("max-memory-out");
  // Every process holds more than 1 MiB: the watcher's first sample stops the run.
  Run r = bipedgen("--model " + quote(kWalker) + " --out " + quote(out.string()) + " --max-memory-mb 1");
  CHECK(r.err.rfind("bipedgen: stopped after ", 0) == 0);
  CHECK(r.err.find("MiB, passed the limit (--max-memory-mb 1), while ") != std::string::npos);
  CHECK(r.err.find("; nothing was written\n") != std::string::npos);
  expect_refused(r, 3, out, false);
}

TEST_CASE("bipedgen: a limit that is not one finite number of its range is refused, exit 2") {
  const fs::path out = fresh("bad-limit-out");
  // nan passed CLI11's own range checks: --max-seconds nan never stopped and its watcher spun.
  for (const std::string& bad :
       {"--max-seconds nan", "--max-seconds inf", "--max-seconds 0", "--max-seconds ''", "--max-memory-mb nan",
        "--max-memory-mb -1", "--max-memory-mb 1e999", "--progress-after nan", "--progress-after -1",
        "--max-seconds 5x", "--jobs -1", "--jobs x"}) {
    CAPTURE(bad);
    Run r = bipedgen("--model " + quote(kWalker) + " --out " + quote(out.string()) + " " + bad);
    expect_refused(r, 2, out, false);
    CHECK(r.err.find(bad.substr(0, bad.find(' '))) != std::string::npos);
    CHECK(r.err.find("179769") == std::string::npos);  // no bound printed with 300 digits
  }
  Run r = bipedgen("--model " + quote(kWalker) + " --out " + quote(out.string()) + " --no-such-option");
  expect_refused(r, 2, out, false);
}

TEST_CASE("bipedgen: progress on stderr, a line per phase and variant once generation takes a while") {
  const fs::path out = fresh("progress-out");
  const std::string args = "--model " + quote(kWalker) + " --out " + quote(out.string()) + " --phase right";
  Run r = bipedgen(args + " --progress-after 0");
  CHECK(r.code == 0);
  std::vector<std::string> steps;
  std::istringstream lines(r.err);
  for (std::string line; std::getline(lines, line);) {
    REQUIRE(line.rfind("bipedgen: ", 0) == 0);
    steps.push_back(line.substr(line.find(" s: ") + 4));
  }
  CHECK(steps == std::vector<std::string>{
                     "reading the link table " + kWalker, "deriving the right_ssp support phase (phase 1 of 1)",
                     "emitting right_ssp (variant 1 of 5)", "emitting right_ssp_free_right_ankle (variant 2 of 5)",
                     "emitting right_ssp_free_hip (variant 3 of 5)",
                     "emitting right_ssp_locked_right_ankle (variant 4 of 5)",
                     "emitting right_ssp_locked_hip (variant 5 of 5)", "emitting the registry"});
  CHECK(r.out.find("5 variants") != std::string::npos);
  r = bipedgen(args + " --progress-after 0 --quiet");
  CHECK(r.code == 0);
  CHECK(r.err.empty());
  CHECK(r.out.empty());
}
