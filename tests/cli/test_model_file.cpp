// --model-file and --model-lib as a user runs them: a link table outside models/ is generated,
// compiled into a cached model library once and loaded; its runs equal the compiled-in model's.
#include <sys/wait.h>

#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

struct Run {
  int status;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

const fs::path& work() {
  static const fs::path dir = [] {
    fs::remove_all(WORK_DIR);
    fs::create_directories(WORK_DIR);
    return fs::path(WORK_DIR);
  }();
  return dir;
}

// bipedlqr with `env` (VAR=value …) before it; stdout and stderr kept apart.
Run run(const std::string& env, const std::string& args, const std::string& tag = "run") {
  const fs::path out = work() / (tag + ".out"), err = work() / (tag + ".err");
  const std::string cmd = env + " " + BIPEDLQR_EXE + " " + args + " > " + out.string() + " 2> " + err.string();
  const int st = std::system(cmd.c_str());
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, slurp(out), slurp(err)};
}

std::string cache_env(const fs::path& cache) { return "BIPEDLQR_CACHE_DIR=" + cache.string(); }

std::size_t count(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (auto p = text.find(needle); p != std::string::npos; p = text.find(needle, p + 1)) ++n;
  return n;
}

std::string gait_file() { return std::string(GAIT_DATA_DIR) + "/table4.toml"; }

// The five-link walker's table, copied outside models/.
fs::path walker_copy() {
  const fs::path dir = work() / "tables";
  fs::create_directories(dir);
  const fs::path p = dir / "five-link-walker.toml";
  if (!fs::exists(p)) fs::copy_file(fs::path(MODELS_DIR) / "five-link-walker.toml", p);
  return p;
}

const std::string kSimulate = "simulate --gait " + gait_file() + " --fault free:left_knee@0.3 --json";

// The scores of two runs agree to 1e-12 (relative), key by key.
void same_scores(const json& a, const json& b) {
  for (const char* k : {"pi_position", "pi_velocity", "pi_position_actuated", "swing_foot_error_m"}) {
    INFO(k);
    REQUIRE(a[k].is_number());
    CHECK(std::abs(a[k].get<double>() - b[k].get<double>()) <= 1e-12 * std::max(1.0, std::abs(a[k].get<double>())));
  }
  for (const char* k : {"peak_position_error_deg", "peak_torque_nm"})
    for (auto it = a[k].begin(); it != a[k].end(); ++it) {
      const std::string joint = it.key();
      const double v = it.value().get<double>();
      INFO(k << " " << joint);
      CHECK(std::abs(v - b[k][joint].get<double>()) <= 1e-12 * std::max(1.0, std::abs(v)));
    }
  CHECK(a["status"] == b["status"]);
  CHECK(a["plant_variants"] == b["plant_variants"]);
}

json compiled_in_run() {
  const Run r = run("", kSimulate + " --model five-link-walker", "compiled");
  REQUIRE_MESSAGE(r.status == 0, r.err);
  return json::parse(r.out);
}

// The cache entries (directories) under a cache.
std::vector<fs::path> entries(const fs::path& cache) {
  std::vector<fs::path> e;
  if (fs::exists(cache / "models"))
    for (const auto& d : fs::directory_iterator(cache / "models"))
      if (d.is_directory()) e.push_back(d.path());
  return e;
}

}  // namespace

TEST_CASE(
    "--model-file: two concurrent first calls compile once, later calls load at once, the runs equal the "
    "compiled-in model's, a truncated library is rebuilt") {
  const fs::path cache = work() / "cache";
  const fs::path table = walker_copy();
  const std::string env = cache_env(cache);
  const fs::path o1 = work() / "first1", o2 = work() / "first2";
  // Both start before either has built anything.
  const std::string args = kSimulate + " --model-file " + table.string();
  const std::string both = "(" + env + " " + BIPEDLQR_EXE + " " + args + " > " + o1.string() + ".out 2> " +
                           o1.string() + ".err; echo $? > " + o1.string() + ".status) & (" + env + " " + BIPEDLQR_EXE +
                           " " + args + " > " + o2.string() + ".out 2> " + o2.string() + ".err; echo $? > " +
                           o2.string() + ".status) & wait";
  REQUIRE(std::system(both.c_str()) == 0);
  const std::string err1 = slurp(o1.string() + ".err"), err2 = slurp(o2.string() + ".err");
  INFO("first: " << err1 << "\nsecond: " << err2);
  CHECK(slurp(o1.string() + ".status") == "0\n");
  CHECK(slurp(o2.string() + ".status") == "0\n");
  // One of them built the library (and said so unit by unit), the other waited for it or found it.
  CHECK(count(err1 + err2, "building the model library") == 1);
  CHECK(count(err1 + err2, "compiled 1/") == 1);
  REQUIRE(entries(cache).size() == 1);
  const json reference = compiled_in_run();
  same_scores(json::parse(slurp(o1.string() + ".out")), reference);
  same_scores(json::parse(slurp(o2.string() + ".out")), reference);
  CHECK(json::parse(slurp(o1.string() + ".out"))["inputs"]["model"] == "five-link-walker");

  // Later calls load the cached library: nothing is generated or compiled.
  const fs::path library = entries(cache).front() / "model.so";
  const auto built_at = fs::last_write_time(library);
  Run again = run(env, args, "again");
  REQUIRE_MESSAGE(again.status == 0, again.err);
  CHECK(again.err.find("building") == std::string::npos);
  CHECK(again.err.find("compiled") == std::string::npos);
  CHECK(fs::last_write_time(library) == built_at);
  same_scores(json::parse(again.out), reference);

  // A truncated library fails its check and is rebuilt.
  fs::resize_file(library, fs::file_size(library) / 2);
  Run rebuilt = run(env, args, "rebuilt");
  INFO(rebuilt.err);
  REQUIRE(rebuilt.status == 0);
  CHECK(rebuilt.err.find("rebuilt: its library has") != std::string::npos);
  same_scores(json::parse(rebuilt.out), reference);
  CHECK(entries(cache).size() == 1);

  // A library whose bytes changed (same size) is rebuilt too.
  {
    std::fstream f(library, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(64);
    f.put('\x7f');
  }
  Run rewritten = run(env, args, "rewritten");
  CHECK(rewritten.status == 0);
  CHECK(rewritten.err.find("bytes changed") != std::string::npos);

  // The other commands take it too.
  for (const char* cmd : {"variants", "gait --json", "linearize --json", "lqr --json"}) {
    Run r = run(env, std::string(cmd) + " --model-file " + table.string(), "other");
    CHECK_MESSAGE(r.status == 0, cmd << ": " << r.err);
    CHECK(r.err.find("building") == std::string::npos);
  }
  // With --model it is one model too many.
  Run both_models = run(env, args + " --model leines2010", "two-models");
  CHECK(both_models.status == 2);
  CHECK(both_models.err.find("--model-file") != std::string::npos);
}

TEST_CASE(
    "--model-file: a changed table is compiled anew; a model without a trunk is refused, or runs with fall "
    "detection off") {
  const fs::path cache = work() / "cache";
  // The left leg hung from the right thigh: both feet below one child of the torso, so the torso
  // is not where the legs meet, and the table names no trunk.
  std::string text = slurp(fs::path(MODELS_DIR) / "five-link-walker.toml");
  const std::string from = "name = \"left_thigh\"\nparent = \"torso\"";
  REQUIRE(text.find(from) != std::string::npos);
  text.replace(text.find(from), from.size(), "name = \"left_thigh\"\nparent = \"right_thigh\"");
  const fs::path table = work() / "tables" / "one-sided.toml";
  fs::create_directories(table.parent_path());
  std::ofstream(table) << text;
  const std::string env = cache_env(cache);
  const std::size_t before = entries(cache).size();
  Run refused = run(env, kSimulate + " --model-file " + table.string(), "no-trunk");
  INFO(refused.err);
  CHECK(refused.status == 2);
  CHECK(refused.err.find("building the model library") != std::string::npos);
  CHECK(refused.err.find("has no trunk for fall detection") != std::string::npos);
  CHECK(refused.err.find("--fall-detection off") != std::string::npos);
  CHECK(entries(cache).size() == before + 1);
  Run off = run(env, kSimulate + " --model-file " + table.string() + " --fall-detection off", "no-trunk-off");
  REQUIRE_MESSAGE(off.status == 0, off.err);
  CHECK(off.err.find("building") == std::string::npos);
  const json j = json::parse(off.out);
  CHECK(j["inputs"]["fall_detection"] == false);
  CHECK(j["failure_kind"] != "fall");
}

TEST_CASE("--model-file: bad tables, compile failures and gaits that do not fit exit 2 with the cause") {
  const fs::path cache = work() / "cache-bad";
  const std::string env = cache_env(cache);
  // A table bipedgen refuses: its message, file:line: field.
  std::string text = slurp(fs::path(MODELS_DIR) / "five-link-walker.toml");
  text.replace(text.find("mass = 20.0"), 11, "mass = -20.0");
  const fs::path bad = work() / "tables" / "bad-mass.toml";
  fs::create_directories(bad.parent_path());
  std::ofstream(bad) << text;
  Run r = run(env, "variants --model-file " + bad.string(), "bad-table");
  CHECK(r.status == 2);
  CHECK(std::regex_search(r.err, std::regex("bad-mass\\.toml:[0-9]+: link\\[0\\]\\.mass")));
  CHECK(entries(cache).empty());
  // A missing table.
  r = run(env, "variants --model-file " + (work() / "nowhere.toml").string(), "missing-table");
  CHECK(r.status == 2);
  CHECK(r.err.find("nowhere.toml cannot be read") != std::string::npos);

  // A compiler that fails: its own message, and no entry left behind.
  const fs::path fake = work() / "fake-cxx.sh";
  std::ofstream(fake) << "#!/bin/sh\necho \"fake-cxx: error: out of kernel space\" >&2\nexit 1\n";
  fs::permissions(fake, fs::perms::owner_all);
  r = run(env + " BIPEDLQR_CXX=" + fake.string(), "variants --model-file " + walker_copy().string(), "bad-cxx");
  INFO(r.err);
  CHECK(r.status == 2);
  CHECK(r.err.find("fake-cxx: error: out of kernel space") != std::string::npos);
  CHECK(r.err.find("failed") != std::string::npos);
  CHECK(entries(cache).empty());

  // Not a regular file: refused before it is read (a device would never end).
  r = run(env, "variants --model-file /dev/zero", "device");
  CHECK(r.status == 2);
  CHECK(r.err.find("/dev/zero is not a regular file") != std::string::npos);

  // A missing gait file is refused before the model is built.
  r = run(env, "simulate --model-file " + walker_copy().string() + " --gait " + (work() / "nosuch.toml").string(),
          "missing-gait");
  CHECK(r.status == 2);
  CHECK(r.err.find("--gait: ") != std::string::npos);
  CHECK(r.err.find("building") == std::string::npos);

  // A compiler that exits 0 but writes no shared object: the result does not load, so it is no entry.
  const fs::path liar = work() / "liar-cxx.sh";
  std::ofstream(liar) << "#!/bin/sh\nout=\nwhile [ $# -gt 0 ]; do [ \"$1\" = -o ] && out=$2; shift; done\n"
                         "echo garbage > \"$out\"\n";
  fs::permissions(liar, fs::perms::owner_all);
  r = run(env + " BIPEDLQR_CXX=" + liar.string(), "variants --model-file " + walker_copy().string(), "liar-cxx");
  INFO(r.err);
  CHECK(r.status == 2);
  CHECK(r.err.find("is not a model library") != std::string::npos);
  CHECK(entries(cache).empty());

  // bipedgen reads the bytes the cache key was made of, not the user's file again: a wrapper that
  // edits the table before the real bipedgen runs records what bipedgen was given, then stops.
  {
    const fs::path table = work() / "tables" / "edited-during-build.toml";
    const std::string original = slurp(fs::path(MODELS_DIR) / "five-link-walker.toml");
    std::ofstream(table) << original;
    const fs::path seen = work() / "bipedgen-saw.toml", wrapper = work() / "editing-bipedgen.sh";
    std::ofstream(wrapper) << "#!/bin/sh\nwhile [ $# -gt 0 ]; do [ \"$1\" = --model ] && cp \"$2\" " << seen.string()
                           << "; shift; done\necho '# edited' >> " << table.string() << "\nexit 3\n";
    fs::permissions(wrapper, fs::perms::owner_all);
    r = run(env + " BIPEDLQR_BIPEDGEN=" + wrapper.string(), "variants --model-file " + table.string(), "editing");
    CHECK(r.status == 2);
    CHECK(slurp(seen) == original);
    CHECK(slurp(table) != original);
    CHECK(entries(cache).empty());
  }

  // A gait with a misspelled joint names it.
  std::string gait = slurp(gait_file());
  gait.replace(gait.find("\"right_knee\""), 12, "\"right_kne\"");
  const fs::path misspelled = work() / "misspelled.toml";
  std::ofstream(misspelled) << gait;
  r = run(cache_env(work() / "cache"),
          "simulate --model-file " + walker_copy().string() + " --gait " + misspelled.string(), "misspelled");
  CHECK(r.status == 2);
  CHECK(r.err.find("right_kne") != std::string::npos);
}

TEST_CASE(
    "--model-lib: a library of bipedlqr_add_model_library runs as the compiled-in model; other files are "
    "refused") {
  Run r = run("", kSimulate + " --model-lib " + WALKER_LIBRARY, "lib");
  REQUIRE_MESSAGE(r.status == 0, r.err);
  same_scores(json::parse(r.out), compiled_in_run());
  // Not a shared object, and no file at all.
  r = run("", "variants --model-lib " + walker_copy().string(), "lib-not-so");
  CHECK(r.status == 2);
  CHECK(r.err.find("cannot be loaded") != std::string::npos);
  r = run("", "variants --model-lib " + (work() / "no-such.so").string(), "lib-missing");
  CHECK(r.status == 2);
}
