// Faults in a walk: the text form and the checks against the walk (runtime/fault/fault_events.h).
#include "runtime/fault/fault_events.h"

#include <doctest/doctest.h>

#include "runtime/common/error.h"

using namespace bipedlqr;

namespace {

std::string refusal(const std::vector<WalkFault>& f) {
  try {
    check_walk_faults(f, {"left_knee", "right_hip"}, 4, 0.9, 0.5);
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST_CASE("walk faults: both forms, their text, and malformed ones") {
  const WalkFault a = parse_walk_fault("free:left_knee@1.25");
  CHECK(a.kind == FaultKind::free);
  CHECK(a.joint == "left_knee");
  CHECK(a.time == 1.25);
  CHECK(a.step == -1);
  const WalkFault b = parse_walk_fault("locked:right_hip@step:3:0.4");
  CHECK(b.kind == FaultKind::locked);
  CHECK(b.step == 2);
  CHECK(b.time == 0.4);
  CHECK(to_string(b) == "locked:right_hip@step:3:0.4");
  CHECK(parse_walk_fault("repair:left_knee@2").kind == FaultKind::repair);
  for (const char* bad :
       {"free:left_knee", "left_knee@1", "broken:left_knee@1", "free:@1", "free:left_knee@-1", "free:left_knee@x",
        "free:left_knee@step:0:0.1", "free:left_knee@step:2", "free:left_knee@inf", "free:left_knee@ 0.5",
        "free:left_knee@+0.5", "free:left_knee@0x1p-1", "free:left_knee@step:+1:0.1"})
    CHECK_THROWS_AS(parse_walk_fault(bad), InvalidArgument);
}

TEST_CASE("walk faults: checked against the walk's joints, steps, duration and order") {
  CHECK(refusal({parse_walk_fault("free:left_knee@0.3"), parse_walk_fault("repair:left_knee@1"),
                 parse_walk_fault("locked:right_hip@step:3:0.2")}) == "no error");
  CHECK(refusal({parse_walk_fault("free:nose@0.3")}).find("not a joint that can fail") != std::string::npos);
  CHECK(refusal({parse_walk_fault("free:left_knee@step:5:0.1")}).find("4 steps") != std::string::npos);
  CHECK(refusal({parse_walk_fault("free:left_knee@step:2:1.4")}).find("at most 1.35 s") != std::string::npos);
  CHECK(refusal({parse_walk_fault("free:left_knee@5.5")}).find("lasts at most 5.4 s") != std::string::npos);
  CHECK(refusal({parse_walk_fault("repair:left_knee@1")}).find("has not failed") != std::string::npos);
  CHECK(refusal({parse_walk_fault("free:left_knee@1"), parse_walk_fault("free:right_hip@2")}).find("repair it first") !=
        std::string::npos);
  CHECK(refusal({parse_walk_fault("free:left_knee@2"), parse_walk_fault("repair:left_knee@1")}).find("walk's order") !=
        std::string::npos);
}
