// `faults --shard i/N --shard-out FILE` and `merge FILE…`: the shards of a study merge into the
// bytes `faults --json` prints, in any order; missing, repeated and foreign shards, files that are
// not shards and bad --shard values are refused with the reason (exit 2).
#include <doctest/doctest.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/cli/cli_run.h"

using cli_test::read_text;
using cli_test::run;
using cli_test::run_all;
using cli_test::work_path;
using cli_test::write_shard;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// Small: 7 scenarios of 2 steps with every strategy (the MJLS reports included), in 0.3 s.
const std::string kStudy = "faults --scenarios 7 --seed 5 --steps 2";

}  // namespace

TEST_CASE("faults --shard: three shards merge, in any order, into the bytes of faults --json") {
  const auto whole = run(kStudy + " --json --threads 2");
  REQUIRE(whole.status == 0);
  const std::string a = write_shard(kStudy, 1, 3, "a.json"), b = write_shard(kStudy, 2, 3, "b.json"),
                    c = write_shard(kStudy + " --threads 1", 3, 3, "c.json");
  for (const std::string& files : {a + " " + b + " " + c, c + " " + a + " " + b, b + " " + c + " " + a}) {
    CAPTURE(files);
    const auto merged = run("merge " + files + " --json");
    REQUIRE(merged.status == 0);
    CHECK(merged.out == whole.out);
  }
  // The shard's provenance: its inputs, its block of the 7 scenarios (⌊(i−1)·7/3⌋ …), the outcomes.
  const json s = json::parse(read_text(b));
  CHECK(s["format"] == "bipedlqr faults shard");
  CHECK(s["shard"] == json{{"index", 2}, {"count", 3}, {"scenario_begin", 2}, {"scenario_end", 4}});
  CHECK(s["inputs"]["seed"] == 5);
  CHECK(s["inputs"]["scenarios"] == 7);
  CHECK(s["inputs"]["walk"]["steps"] == 2);
  CHECK(s["inputs"].contains("bipedlqr_version"));
  REQUIRE(s["outcomes"].size() == 2);
  CHECK(s["outcomes"][0]["index"] == 2);
  // The text report and the heat maps of the merged study.
  const auto text = run("merge " + a + " " + b + " " + c);
  REQUIRE(text.status == 0);
  CHECK(text.out.find("7 scenarios (seed 5)") != std::string::npos);
  CHECK(text.out.find("3 shards") != std::string::npos);
  const fs::path dir = fs::path(WORK_DIR) / "heat", whole_dir = fs::path(WORK_DIR) / "heat-whole";
  fs::remove_all(dir), fs::remove_all(whole_dir);
  REQUIRE(run("merge " + a + " " + b + " " + c + " --svg " + dir.string()).status == 0);
  REQUIRE(run(kStudy + " --svg " + whole_dir.string()).status == 0);
  for (const char* name : {"success_none.svg", "success_mjls-brakes.svg"}) {
    CAPTURE(name);
    REQUIRE(fs::exists(dir / name));
    CHECK(read_text((dir / name).string()) == read_text((whole_dir / name).string()));
  }
}

TEST_CASE("merge: the nominal controller's settings are rebuilt from the shards' inputs (TV-LQR, MPC)") {
  const std::string studies[] = {
      "faults --controller tvlqr --period 0.01 --feedforward --scenarios 3 --seed 2 --steps 1 --strategies none,mjls",
      "faults --controller mpc --period 0.01 --horizon 0.1 --resolve-period 0.02 --torque-limit 300 --scenarios 2 "
      "--steps 1 --strategies none,switch"};
  for (const std::string& study : studies) {
    CAPTURE(study);
    const auto whole = run(study + " --json");
    REQUIRE(whole.status == 0);
    const std::string a = write_shard(study, 1, 2, "c1.json"), b = write_shard(study, 2, 2, "c2.json");
    CHECK(run("merge " + b + " " + a + " --json").out == whole.out);
  }
}

TEST_CASE("merge: missing, repeated and foreign shards are refused, naming the file and the reason") {
  const std::string a = write_shard(kStudy, 1, 3, "r1.json"), b = write_shard(kStudy, 2, 3, "r2.json"),
                    c = write_shard(kStudy, 3, 3, "r3.json");
  const std::string seed6 = write_shard("faults --scenarios 7 --seed 6 --steps 2", 2, 3, "seed6.json");
  const std::string more = write_shard("faults --scenarios 8 --seed 5 --steps 2", 2, 3, "more.json");
  const std::string of4 = write_shard(kStudy, 2, 4, "of4.json");
  const std::string not_json = cli_test::write_temp("not.json", "walk: 3\n");
  const std::string other_json = cli_test::write_temp("other.json", "{\"scenarios\": 7}\n");
  const std::pair<std::string, std::vector<std::string>> cases[] = {
      {a + " " + c, {"shard 2 of 3 missing"}},
      {a, {"shards 2, 3 of 3 missing"}},
      {a + " " + b + " " + b + " " + c, {"shard 2/3 given twice", b}},
      {a + " " + seed6 + " " + c, {seed6, "inputs.seed differs", "5 against 6"}},
      {a + " " + more + " " + c, {more, "inputs.scenarios differs"}},
      {a + " " + of4 + " " + c, {of4, "different N"}},
      {a + " " + not_json, {not_json, "not a shard file"}},
      {other_json, {other_json, "not a shard file"}},
      {a + " " + work_path("no-such-shard.json"), {"no-such-shard.json", "cannot read"}},
  };
  for (const auto& c : cases) {
    const std::string& files = c.first;  // CAPTURE cannot name a structured binding
    const auto& reasons = c.second;
    CAPTURE(files);
    const auto r = run_all("merge " + files + " --json");
    CHECK(r.status == 2);
    for (const std::string& reason : reasons) CHECK_MESSAGE(r.out.find(reason) != std::string::npos, reason);
  }
}

TEST_CASE("faults --shard: bad values and combinations exit 2 with the reason") {
  const std::string out = " --shard-out " + work_path("bad.json");
  cli_test::check_refusals(kStudy, {
                                       {"--shard 0/3" + out, "i runs from 1 to N"},
                                       {"--shard 4/3" + out, "i runs from 1 to N"},
                                       {"--shard 1/0" + out, "N must be at least 1"},
                                       {"--shard x" + out, "is not i/N"},
                                       {"--shard 1/x" + out, "whole numbers"},
                                       {"--shard -1/3" + out, "whole numbers"},
                                       {"--shard 1/8" + out, "more shards than the 7 scenarios"},
                                       {"--shard 1/3", "--shard-out"},
                                       {"--shard 1/3 --json" + out, "merge"},
                                       {"--shard 1/3 --svg " + work_path("svgs") + out, "merge"},
                                   });
  CHECK(!fs::exists(work_path("bad.json")));
}
