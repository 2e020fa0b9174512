// Runs the built bipedgen (BIPEDGEN_EXE) with std::system in scratch directories under WORK_DIR,
// for the tests of the command line: each test executable defines both and has a WORK_DIR of its own.
#pragma once

#include <doctest/doctest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

namespace bipedgen_run {

namespace fs = std::filesystem;

inline const fs::path kWork = WORK_DIR;

inline std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE_MESSAGE(in, "cannot open " << path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void spit(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
  REQUIRE(out.good());
}

/// A shell word.
inline std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// `name` under the work directory, removed if it was there.
inline fs::path fresh(const std::string& name) {
  fs::path p = kWork / name;
  fs::remove_all(p);
  return p;
}

struct Run {
  int code = -1;
  std::string out, err;
};

/// Runs bipedgen with `args` (already shell-quoted), capturing stdout and stderr; `shell` comes
/// first on the command line (e.g. "ulimit -f 50; ").
inline Run bipedgen(const std::string& args, const std::string& shell = "") {
  static int count = 0;
  const fs::path logs = kWork / "logs";
  if (count == 0) fs::remove_all(logs);
  fs::create_directories(logs);
  const fs::path out = logs / (std::to_string(++count) + ".stdout"), err = logs / (std::to_string(count) + ".stderr");
  const std::string cmd =
      shell + quote(BIPEDGEN_EXE) + " " + args + " >" + quote(out.string()) + " 2>" + quote(err.string());
  const int status = std::system(cmd.c_str());
  Run r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

/// Every regular file under `dir`, by relative path, with its bytes.
inline std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) files[fs::relative(e.path(), dir).string()] = slurp(e.path());
  return files;
}

inline bool is_empty_dir(const fs::path& dir) { return fs::is_directory(dir) && fs::is_empty(dir); }

}  // namespace bipedgen_run
