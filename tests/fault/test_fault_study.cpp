// The fault study (runtime/fault/fault_study.h): deterministic whatever the threads, its tallies,
// the heat map, bad options; shards of it rebuilt into the whole.
#include "runtime/fault/fault_study.h"

#include <doctest/doctest.h>

#include <tuple>
#include <utility>
#include <vector>

#include "runtime/common/error.h"
#include "tests/fault/fault_test_setup.h"

using namespace bipedlqr;

namespace {

FaultStudyOptions small_study(int threads) {
  FaultStudyOptions o;
  o.scenarios = 10;
  o.seed = 7;
  o.threads = threads;
  o.walk = testing::fault_walk_spec(2);
  o.strategies = {FaultStrategy::none, FaultStrategy::switching_brakes};
  return o;
}

}  // namespace

TEST_CASE("fault study: the same JSON with one and two threads; tallies add up") {
  const FaultStudyResult one = run_fault_study(small_study(1)), two = run_fault_study(small_study(2));
  CHECK(two.threads == 2);
  const nlohmann::json j = fault_study_json(one);
  CHECK(j.dump() == fault_study_json(two).dump());
  CHECK(j["scenarios"] == 10);
  REQUIRE(j["strategies"].size() == 2);
  CHECK(j["strategies"][0]["name"] == "none");
  CHECK(j["strategies"][1]["name"] == "switch+brakes");
  for (const auto& s : j["strategies"]) {
    int walks = 0, completed = 0;
    for (const auto& b : s["by_fault"]) walks += b["walks"].get<int>(), completed += b["walks_completed"].get<int>();
    CHECK(walks == 10);
    CHECK(completed == s["walks_completed"].get<int>());
    CHECK(s["steps_completed"].get<int>() <= 2 * 10);
  }
  // Another seed draws other scenarios.
  FaultStudyOptions other = small_study(2);
  other.seed = 8;
  CHECK(fault_study_json(run_fault_study(other))["scenario_list"] != j["scenario_list"]);
  const std::string svg = fault_heat_map_svg(one, 1);
  CHECK(svg.find("switch+brakes") != std::string::npos);
  CHECK(svg.find("left_knee free") != std::string::npos);
}

TEST_CASE("fault study: bad options") {
  FaultStudyOptions o = small_study(1);
  o.scenarios = 0;
  CHECK_THROWS_AS(run_fault_study(o), InvalidArgument);
  o = small_study(1);
  o.strategies.clear();
  CHECK_THROWS_AS(run_fault_study(o), InvalidArgument);
  o = small_study(1);
  o.threads = -1;
  CHECK_THROWS_AS(run_fault_study(o), InvalidArgument);
}

TEST_CASE("fault study: shards walk the whole study's scenarios and rebuild it to the bit") {
  // The shards tile the scenarios in order, ⌊S/n⌋ or ⌈S/n⌉ each.
  CHECK(fault_study_shard_range(10, 1, 3) == std::pair{0, 3});
  CHECK(fault_study_shard_range(10, 2, 3) == std::pair{3, 6});
  CHECK(fault_study_shard_range(10, 3, 3) == std::pair{6, 10});
  CHECK(fault_study_shard_range(1'000'000, 1'000'000, 1'000'000) == std::pair{999'999, 1'000'000});
  CHECK_THROWS_AS(fault_study_shard_range(10, 0, 3), InvalidArgument);
  CHECK_THROWS_AS(fault_study_shard_range(10, 4, 3), InvalidArgument);
  CHECK_THROWS_AS(fault_study_shard_range(2, 1, 3), InvalidArgument);

  const FaultStudyResult whole = run_fault_study(small_study(2));
  std::vector<nlohmann::json> parts;
  for (int i : {3, 1, 2}) {  // in any order
    FaultStudyOptions o = small_study(1);
    std::tie(o.range_begin, o.range_end) = fault_study_shard_range(o.scenarios, i, 3);
    const FaultStudyResult part = run_fault_study(o);
    REQUIRE(part.scenarios.size() == static_cast<std::size_t>(o.range_end - o.range_begin));
    CHECK(part.scenarios.front().index == o.range_begin);  // scenario k of a shard is scenario k of the study
    // Through text, as a shard file carries it.
    parts.push_back(nlohmann::json::parse(fault_study_part_json(part).dump()));
  }
  const FaultStudyResult merged = fault_study_from_parts(parts);
  CHECK(fault_study_json(merged).dump() == fault_study_json(whole).dump());
  CHECK(fault_heat_map_svg(merged, 1) == fault_heat_map_svg(whole, 1));
  // The whole study's part is the study.
  CHECK(fault_study_json(fault_study_from_parts({fault_study_part_json(whole)})).dump() ==
        fault_study_json(whole).dump());

  // A gap, an overlap, another study's part.
  CHECK_THROWS_WITH_AS(fault_study_from_parts({parts[0], parts[1]}), doctest::Contains("leave [3, 6) to no part"),
                       InvalidArgument);
  CHECK_THROWS_WITH_AS(fault_study_from_parts({parts[1], parts[2]}), doctest::Contains("[6, 10) are in no part"),
                       InvalidArgument);
  CHECK_THROWS_WITH_AS(fault_study_from_parts({parts[0], parts[1], parts[2], parts[2]}), doctest::Contains("overlap"),
                       InvalidArgument);
  FaultStudyOptions other = small_study(1);
  other.seed = 8, other.range_end = 3;
  CHECK_THROWS_WITH_AS(fault_study_from_parts({parts[1], parts[2], fault_study_part_json(run_fault_study(other))}),
                       doctest::Contains("inputs differ"), InvalidArgument);
  // An empty range, or one past the scenarios.
  FaultStudyOptions bad = small_study(1);
  bad.range_begin = 4, bad.range_end = 4;
  CHECK_THROWS_AS(run_fault_study(bad), InvalidArgument);
  bad.range_begin = 0, bad.range_end = 11;
  CHECK_THROWS_AS(run_fault_study(bad), InvalidArgument);
}

TEST_CASE("fault study: a workspace reused over the chunks of a study changes no result") {
  const FaultStudyResult whole = run_fault_study(small_study(1));
  FaultStudyWorkspace workspace;
  FaultStudyProgress reuse;
  reuse.workspace = &workspace;
  std::vector<nlohmann::json> parts;
  // Chunks out of order, on 2 threads then 1, through the same workspace: its designs are those of
  // the first call.
  for (const auto& [b, e, threads] : {std::tuple{6, 10, 2}, std::tuple{0, 3, 1}, std::tuple{3, 6, 2}}) {
    FaultStudyOptions o = small_study(threads);
    o.range_begin = b, o.range_end = e;
    parts.push_back(fault_study_part_json(run_fault_study(o, reuse)));
  }
  CHECK(fault_study_json(fault_study_from_parts(parts)).dump() == fault_study_json(whole).dump());
  // Other options in the same workspace: designed afresh (another seed, the same walk).
  FaultStudyOptions other = small_study(1);
  other.seed = 8;
  CHECK(fault_study_json(run_fault_study(other, reuse)).dump() == fault_study_json(run_fault_study(other)).dump());
}

TEST_CASE("fault study: parts that follow one another join into the part of their range") {
  std::vector<nlohmann::json> parts;
  for (const auto& [b, e] : {std::pair{0, 3}, std::pair{3, 4}, std::pair{4, 10}}) {
    FaultStudyOptions o = small_study(1);
    o.range_begin = b, o.range_end = e;
    parts.push_back(fault_study_part_json(run_fault_study(o)));
  }
  const nlohmann::json joined = fault_study_join_parts(parts);
  CHECK(joined["range"] == nlohmann::json{0, 10});
  CHECK(joined["outcomes"].size() == 10);
  CHECK(fault_study_json(fault_study_from_parts({joined})).dump() ==
        fault_study_json(run_fault_study(small_study(1))).dump());
  CHECK(fault_study_join_parts({parts[1], parts[2]})["range"] == nlohmann::json{3, 10});
  CHECK_THROWS_WITH_AS(fault_study_join_parts({parts[0], parts[2]}),
                       doctest::Contains("part 2 begins at scenario 4, the parts before it end at 3"), InvalidArgument);
  nlohmann::json other = parts[1];
  other["joints"] = nlohmann::json::array({"hip"});
  CHECK_THROWS_WITH_AS(fault_study_join_parts({parts[0], other}), doctest::Contains("part 2's joints differ"),
                       InvalidArgument);
  CHECK_THROWS_AS(fault_study_join_parts({}), InvalidArgument);
}
