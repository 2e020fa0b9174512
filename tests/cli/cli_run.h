// Running the bipedlqr executable as a user does, for the command-line tests: its exit status and
// output, its JSON, files in the test's work directory. BIPEDLQR_EXE and WORK_DIR come from CMake.
#pragma once

#include <sys/wait.h>

#include <doctest/doctest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

namespace cli_test {

struct Run {
  int status;
  std::string out;
};

inline Run run_shell(const std::string& cmd) {
  FILE* p = popen(cmd.c_str(), "r");
  REQUIRE(p);
  std::string out;
  std::array<char, 4096> buf{};
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  int st = pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

inline Run run(const std::string& args) { return run_shell(std::string(BIPEDLQR_EXE) + " " + args + " 2>/dev/null"); }
/// stdout and stderr together.
inline Run run_all(const std::string& args) { return run_shell(std::string(BIPEDLQR_EXE) + " " + args + " 2>&1"); }

inline nlohmann::json run_json(const std::string& args) {
  Run r = run(args);
  REQUIRE_MESSAGE(r.status == 0, "bipedlqr " << args << " exited " << r.status);
  return nlohmann::json::parse(r.out);
}

inline void has_keys(const nlohmann::json& j, std::initializer_list<const char*> keys) {
  for (const char* k : keys) CHECK_MESSAGE(j.contains(k), "missing key " << k);
}

/// WORK_DIR/<name> (WORK_DIR made if missing).
inline std::string work_path(const std::string& name) {
  std::filesystem::create_directories(WORK_DIR);
  return (std::filesystem::path(WORK_DIR) / name).string();
}

/// A whole file's text ("" when it cannot be read).
inline std::string read_text(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// stdout and stderr apart (stderr through a file in WORK_DIR).
struct Split {
  int status;
  std::string out, err;
};
inline Split run_split_shell(const std::string& cmd) {
  const std::string err = work_path("stderr.txt");
  const Run r = run_shell(cmd + " 2>" + err);
  return {r.status, r.out, read_text(err)};
}
inline Split run_split(const std::string& args) { return run_split_shell(std::string(BIPEDLQR_EXE) + " " + args); }

inline bool has(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }

/// Each `command arguments` of `cases` exits 2 with its reason in the output (stdout and stderr).
inline void check_refusals(const std::string& command,
                           std::initializer_list<std::pair<std::string, const char*>> cases) {
  for (const auto& c : cases) {
    const std::string args = command + " " + c.first;
    CAPTURE(args);
    const Run r = run_all(args);
    CHECK(r.status == 2);
    CHECK_MESSAGE(r.out.find(c.second) != std::string::npos, "expected: " << c.second);
  }
}

/// Runs `command --shard i/n --shard-out WORK_DIR/<name>` (it must succeed) and returns the path.
inline std::string write_shard(const std::string& command, int i, int n, const std::string& name) {
  const std::string path = work_path(name);
  std::filesystem::remove(path);
  const Run r = run(command + " --shard " + std::to_string(i) + "/" + std::to_string(n) + " --shard-out " + path);
  REQUIRE_MESSAGE(r.status == 0, command << ": shard " << i << "/" << n << " exited " << r.status);
  REQUIRE(std::filesystem::exists(path));
  return path;
}

/// A sweep's JSON without its runs' wall_time_s: the one number two runs of one process do not share.
inline std::string without_wall_times(const std::string& text) {
  nlohmann::json j = nlohmann::json::parse(text);
  for (nlohmann::json& row : j["rows"]) {
    REQUIRE(row.contains("wall_time_s"));
    row.erase("wall_time_s");
  }
  return j.dump(2);
}

/// tune's JSON without its wall time (a timing; in a merge, the shards' summed).
inline std::string without_wall_time(const std::string& text) {
  nlohmann::json j = nlohmann::json::parse(text);
  REQUIRE(j.contains("wall_time_s"));
  j.erase("wall_time_s");
  return j.dump(2);
}

inline std::string write_temp(const std::string& name, const std::string& content) {
  std::filesystem::path dir = std::filesystem::path(WORK_DIR);
  std::filesystem::create_directories(dir);
  std::filesystem::path p = dir / name;
  std::ofstream(p) << content;
  return p.string();
}

}  // namespace cli_test
