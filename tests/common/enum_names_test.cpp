// Every enum the command line, JSON or CSV spell has one lower-case name per value, to_string and
// its parse_* are inverses, and a bad name is refused with the option and the known names.
#include <doctest/doctest.h>

#include <string>

#include "runtime/common/error.h"
#include "runtime/gait/reference.h"
#include "runtime/linearize/linearize.h"
#include "runtime/model/model_registry.h"
#include "runtime/riccati/care.h"
#include "runtime/simulate/integrator.h"
#include "runtime/simulate/simulate.h"

using namespace bipedlqr;

namespace {
template <class E, class Parse>
void check_round_trip(std::initializer_list<E> values, Parse parse) {
  for (E v : values) {
    const std::string name = to_string(v);
    CAPTURE(name);
    CHECK(name != "unknown");
    for (char c : name) CHECK_FALSE((c >= 'A' && c <= 'Z'));
    CHECK(parse(name) == v);
  }
}
}  // namespace

TEST_CASE("to_string and parse_* are inverses, lower-case") {
  check_round_trip(
      {OperatingTorque::inverse_dynamics, OperatingTorque::gravity, OperatingTorque::zero, OperatingTorque::thesis},
      [](const std::string& s) { return parse_operating_torque(s); });
  check_round_trip({IntegratorKind::rk4, IntegratorKind::dopri5, IntegratorKind::bdf, IntegratorKind::rodas},
                   [](const std::string& s) { return parse_integrator(s); });
  check_round_trip({gait::ReferenceMode::interpolated, gait::ReferenceMode::held, gait::ReferenceMode::polynomial},
                   [](const std::string& s) { return gait::parse_reference_mode(s); });
  check_round_trip({CareMethod::automatic, CareMethod::hamiltonian, CareMethod::pencil},
                   [](const std::string& s) { return parse_care_method(s); });
  check_round_trip({FaultKind::free, FaultKind::locked}, [](const std::string& s) { return parse_fault_kind(s); });
  CHECK(std::string(to_string(CareStatus::success)) == "success");
  CHECK(std::string(to_string(CareStatus::not_stabilizable)) == "not_stabilizable");
  CHECK(std::string(to_string(CareMethod::automatic)) == "auto");
  CHECK(std::string(to_string(VariantKind::locked)) == "locked");
}

TEST_CASE("a bad name names the option and every known value") {
  CHECK_THROWS_WITH_AS(parse_integrator("euler", "--integrator"),
                       "--integrator: 'euler' is not one of rk4, dopri5, bdf, rodas", InvalidArgument);
  CHECK_THROWS_WITH_AS(parse_operating_torque("Thesis", "--operating-torque"),
                       "--operating-torque: 'Thesis' is not one of inverse-dynamics, gravity, zero, thesis",
                       InvalidArgument);
  CHECK_THROWS_WITH_AS(parse_care_method("", "--method"), "--method: '' is not one of auto, hamiltonian, pencil",
                       InvalidArgument);
  CHECK_THROWS_AS(gait::parse_reference_mode("spline"), InvalidArgument);
  CHECK_THROWS_AS(parse_fault_kind("broken"), InvalidArgument);
}
