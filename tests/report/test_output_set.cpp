// OutputSet and the temporaries of write_file_atomic: a failed or killed writer leaves the previous
// complete set and, after the next run, no debris.
#include <sys/wait.h>
#include <unistd.h>

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "runtime/common/error.h"
#include "runtime/report/atomic_file.h"
#include "runtime/report/output_set.h"

namespace fs = std::filesystem;
using namespace bipedlqr;

namespace {

// A fresh directory per test case, so that one case's files never satisfy another's checks.
fs::path fresh(const std::string& name) {
  const fs::path d = fs::path(BIPEDLQR_TEST_OUTPUT_DIR) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Every entry under `d`, relative ("a.csv", "sub/b.svg").
std::set<std::string> tree(const fs::path& d) {
  std::set<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(d)) names.insert(fs::relative(e.path(), d).string());
  return names;
}

// A pid that has certainly ended: a child that exits at once, reaped.
pid_t dead_pid() {
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) ::_exit(0);
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  return pid;
}

void write_set(const fs::path& target, const std::string& tag) {
  report::OutputSet set(target.string());
  set.write("a.csv", "a " + tag);
  set.write("sub/b.svg", "b " + tag);
  set.commit();
}

}  // namespace

TEST_CASE("OutputSet: a committed set is the target, with its marker and no temporaries beside it") {
  const fs::path d = fresh("set_commit"), target = d / "out";
  write_set(target, "1");
  CHECK(tree(d) == std::set<std::string>{"out", "out/.bipedlqr-output", "out/a.csv", "out/sub", "out/sub/b.svg"});
  CHECK(slurp(target / "sub/b.svg") == "b 1");
  // The next set replaces it as a whole: a file the new set does not write is gone.
  {
    report::OutputSet set(target.string() + "/");  // "out/" is the same target
    set.write("c.csv", "c 2");
    set.commit();
  }
  CHECK(tree(d) == std::set<std::string>{"out", "out/.bipedlqr-output", "out/c.csv"});
}

TEST_CASE("OutputSet: a failure in the middle of a set leaves the previous set intact and no debris") {
  const fs::path d = fresh("set_failure"), target = d / "out";
  write_set(target, "old");
  const std::set<std::string> before = tree(d);
  SUBCASE("an exception between two writes") {
    try {
      report::OutputSet set(target.string());
      set.write("a.csv", "a new");
      throw std::runtime_error("the run failed");  // e.g. the next figure's rendering
    } catch (const std::runtime_error&) {}
  }
  SUBCASE("a write that fails") {
    report::OutputSet set(target.string());
    set.write("a.csv", "a new");
    CHECK_THROWS_AS(set.write("a.csv/c.svg", "x"), IoError);  // a.csv is a file, not a directory
  }
  CHECK(tree(d) == before);
  CHECK(slurp(target / "a.csv") == "a old");
  CHECK(slurp(target / "sub/b.svg") == "b old");
}

TEST_CASE("OutputSet: a killed writer's temporary is removed by the next set; a live process' stays") {
  const fs::path d = fresh("set_stale"), target = d / "out";
  write_set(target, "old");
  // A child writes half a set and dies without cleaning up (_exit runs no destructors).
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    auto* set = new report::OutputSet(target.string());
    set->write("a.csv", "half");
    ::_exit(0);
  }
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);
  fs::path stale;  // out.tmp.<child>.<n>: n counts on from the parent's temporaries
  for (const auto& e : fs::directory_iterator(d))
    if (e.path().filename().string().rfind("out.tmp." + std::to_string(child) + ".", 0) == 0) stale = e.path();
  REQUIRE(fs::is_directory(stale));
  CHECK(fs::exists(stale / "a.csv"));
  CHECK(slurp(target / "a.csv") == "a old");  // the killed writer changed nothing in place
  // A temporary of a live process (the test runner's parent) is not this run's to remove.
  const fs::path live = d / ("out.tmp." + std::to_string(::getppid()) + ".7");
  fs::create_directory(live);
  write_set(target, "new");
  CHECK_FALSE(fs::exists(stale));
  CHECK(fs::exists(live));
  fs::remove_all(live);
  CHECK(tree(d) == std::set<std::string>{"out", "out/.bipedlqr-output", "out/a.csv", "out/sub", "out/sub/b.svg"});
  CHECK(slurp(target / "a.csv") == "a new");
}

TEST_CASE("write_file_atomic removes the stale temporaries of its path, of dead processes only") {
  const fs::path d = fresh("atomic_stale"), file = d / "tune.json";
  const pid_t dead = dead_pid();
  for (const std::string& name : std::vector<std::string>{
           "tune.json.tmp." + std::to_string(dead) + ".0", "tune.json.tmp." + std::to_string(dead) + ".12",
           "tune.json.tmp." + std::to_string(::getppid()) + ".0", std::string("tune.json.tmp.x.0"),
           "other.json.tmp." + std::to_string(dead) + ".0"})
    std::ofstream(d / name) << "debris";
  report::write_file_atomic(file.string(), "{}");
  CHECK(tree(d) == std::set<std::string>{"tune.json", "tune.json.tmp." + std::to_string(::getppid()) + ".0",
                                         "tune.json.tmp.x.0", "other.json.tmp." + std::to_string(dead) + ".0"});
  CHECK(report::remove_stale_temporaries(file.string()) == 0);
}

TEST_CASE("OutputSet refuses a directory it did not write, and names that leave the set") {
  const fs::path d = fresh("set_refusals");
  fs::create_directories(d / "mine");
  std::ofstream(d / "mine" / "notes.txt") << "keep";
  CHECK(report::output_set_refusal((d / "mine").string()).find("holds files that bipedlqr did not write") !=
        std::string::npos);
  CHECK_THROWS_AS(report::OutputSet((d / "mine").string()), InvalidArgument);
  CHECK(slurp(d / "mine" / "notes.txt") == "keep");
  std::ofstream(d / "file") << "x";
  CHECK(report::output_set_refusal((d / "file").string()).find("is not a directory") != std::string::npos);
  // An empty directory and a missing one (with missing parents) are accepted.
  fs::create_directories(d / "empty");
  write_set(d / "empty", "1");
  write_set(d / "new" / "deep", "1");
  CHECK(slurp(d / "new" / "deep" / "a.csv") == "a 1");
  report::OutputSet set((d / "names").string());
  for (const char* bad : {"", "/abs.csv", "../out.csv", "a/../b.csv", "./a.csv", ".bipedlqr-output"}) {
    CAPTURE(bad);
    CHECK_THROWS_AS(set.write(bad, "x"), InvalidArgument);
  }
  CHECK_THROWS_AS(report::OutputSet(""), InvalidArgument);
}
