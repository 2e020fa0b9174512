// Hostile input that bipedgen accepts must give code that compiles: every accepted table and option
// of the regression set below (labels and file names with quotes, backslashes, newlines, comment
// ends, trigraph-like and control characters, bytes that are not UTF-8; names that are keywords as
// links or parts of identifiers; numbers at the ends of their range) is generated and each emitted
// .cpp compiled with the flags the build enforces on kernels, -std=c++17 and, for the namespace's
// sake, the GNU mode that predefines `linux`. One of them is built and run: its registry must read
// back the label and the names byte for byte.
#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "bipedgen_run.h"

namespace fs = std::filesystem;
using namespace bipedgen_run;

namespace {

const std::string kWalker = CONSUMER_DIR "/walker.toml";
const std::string kFlags = " -fsyntax-only -Wall -Wextra -Wshadow -Wconversion -Wpedantic -Werror ";

/// The walker's table with every `old` replaced by `repl`, in order.
std::string walker(const std::vector<std::pair<std::string, std::string>>& edits = {}) {
  std::string text = slurp(kWalker);
  for (const auto& edit : edits) {
    const std::string& old = edit.first;  // not bound: REQUIRE_MESSAGE cannot capture a binding in C++17
    const std::string& repl = edit.second;
    size_t at = text.find(old);
    REQUIRE_MESSAGE(at != std::string::npos, "'" << old << "' is not in walker.toml");
    for (; at != std::string::npos; at = text.find(old, at + repl.size())) text.replace(at, old.size(), repl);
  }
  return text;
}

/// Runs a shell command line; its exit status and combined output.
Run shell(const std::string& command) {
  const fs::path log = kWork / "shell.log";
  const int status = std::system((command + " >" + quote(log.string()) + " 2>&1").c_str());
  Run r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(log);
  return r;
}

/// Every .cpp under `dir` compiles without a warning; registry.cpp in the GNU mode too.
void compiles(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".cpp") continue;
    std::vector<std::string> modes{"-std=c++17"};
    if (e.path().filename() == "registry.cpp") modes.push_back("-std=gnu++17");
    for (const std::string& mode : modes) {
      CAPTURE(e.path());
      CAPTURE(mode);
      const Run r = shell(quote(CXX_COMPILER) + " " + mode + kFlags + quote(e.path().string()));
      CHECK_MESSAGE(r.code == 0, r.out);
    }
  }
}

struct Case {
  std::string what, file, table, args;
};

}  // namespace

TEST_CASE("generated output: every accepted hostile table and option compiles") {
  const std::string one = " --phase right --no-single-joint-variants";
  const std::vector<Case> cases = {
      // Regression: labels and file names went unescaped into comments and string literals.
      {"a label with a newline and a directive", "walker.toml", walker(),
       one + " --label " + quote("x\n#error injected")},
      {"a label with a quote", "walker.toml", walker(), one + " --label " + quote("x\"y")},
      {"a label with comment ends, trigraphs, controls, bidi, bytes that are not UTF-8 and a final backslash",
       "walker.toml", walker(),
       one + " --label " + quote("a */ b /* c ?\?/ d ?\?= \t e \x7f f \xc2\x85 g \xe2\x80\xae h \xff\xfe i \\")},
      {"a table file named with a quote and a backslash", "we\"ird\\name.toml", walker(), one},
      {"a label with only UTF-8 text", "walker.toml", walker(), one + " --label " + quote("Gangmodell Läufer θ1…θ5")},
      // Model names whose namespace is unusual but valid.
      {"a model name with a leading digit and a dash", "walker.toml",
       walker({{"name = \"walker\"", "name = \"2nd-walker\""}}), one},
      {"a model name like the generated code's own names", "walker.toml",
       walker({{"name = \"walker\"", "name = \"sin_cos\""}}), one},
      {"a model name of bipedgen's namespace", "walker.toml", walker({{"name = \"walker\"", "name = \"generated\""}}),
       one},
      {"--namespace like the registry's function", "walker.toml", walker(), one + " --namespace model"},
      // Keywords as link names (strings only) and inside longer identifiers; the longest names.
      {"keywords as link, joint, ankle and foot names", "walker.toml",
       walker({{"\"left_leg\"", "\"int\""},
               {"\"right_leg\"", "\"namespace\""},
               {"joint = \"hip\"", "joint = \"class\""},
               {"\"left_ankle\"", "\"delete\""},
               {"name = \"left\"", "name = \"int\""}}),
       ""},
      {"names of 64 bytes", "walker.toml",
       walker({{"joint = \"hip\"", "joint = \"" + std::string(64, 'h') + "\""},
               {"name = \"right\"", "name = \"" + std::string(64, 'r') + "\""}}),
       " --phase " + std::string(64, 'r')},
      {"a foot named like a phase", "walker.toml", walker({{"name = \"left\"", "name = \"left_sspx\""}}),
       " --phase left_sspx --no-single-joint-variants --passive hip"},
      // Numbers at the ends of their range.
      {"inertia 1e100 and mass 1e-100", "walker.toml",
       walker({{"inertia = 0.4               # about the CoM", "inertia = 1e100"}, {"mass = 6.0", "mass = 1e-100"}}),
       one},
      {"a locked set with symbolic parameters", "walker.toml", walker(),
       " --phase left --passive hip --locked --symbolic-parameters --label " + quote("x\"\\\n")},
  };
  for (const Case& c : cases) {
    CAPTURE(c.what);
    const fs::path dir = fresh("compiles");
    const fs::path table = dir / "table" / c.file, out = dir / "out";
    spit(table, c.table);
    const Run r = bipedgen("--model " + quote(table.string()) + " --out " + quote(out.string()) + " --quiet" + c.args);
    REQUIRE_MESSAGE(r.code == 0, r.err);
    compiles(out);
  }
}

TEST_CASE("generated output: the registry reads back a hostile label byte for byte") {
  const std::string label = "x\n#error injected \"quoted\" \\ */ ?\?/ \t \x7f \xc2\x85 \xe2\x80\xae \xff θ \\";
  const fs::path dir = fresh("reads-back"), out = dir / "walker";
  const Run r = bipedgen("--model " + quote(kWalker) + " --out " + quote(out.string()) +
                         " --quiet --phase right --no-single-joint-variants --label " + quote(label));
  REQUIRE_MESSAGE(r.code == 0, r.err);
  spit(dir / "main.cpp", R"(#include <cstdio>
#include <cstring>
#include "walker/registry.h"
int main() {
  const auto& m = bipedlqr::generated::walker::model();
  std::fwrite(m.link_table, 1, std::strlen(m.link_table), stdout);
  return 0;
}
)");
  const fs::path exe = dir / "reads_back";
  const Run built = shell(quote(CXX_COMPILER) + " -std=c++17 -Wall -Wextra -Werror -I" + quote(dir.string()) + " " +
                          quote((dir / "main.cpp").string()) + " " + quote((out / "registry.cpp").string()) + " " +
                          quote((out / "right_ssp.cpp").string()) + " -o " + quote(exe.string()));
  REQUIRE_MESSAGE(built.code == 0, built.out);
  const Run ran = shell(quote(exe.string()));
  CHECK(ran.code == 0);
  CHECK(ran.out == label);
}
