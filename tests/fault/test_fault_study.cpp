// The fault study (runtime/fault/fault_study.h): deterministic whatever the threads, its tallies,
// the heat map, bad options.
#include "runtime/fault/fault_study.h"

#include <doctest/doctest.h>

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
