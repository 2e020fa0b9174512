#include "cli/faults_args.h"

#include "cli/cli_common.h"
#include "runtime/common/error.h"

namespace bipedlqr::cli {

void add_faults_options(CLI::App* c, FaultsArgs& a) {
  add_number_option(c, "--scenarios", a.scenarios, "scenarios to draw (1 … 10⁶)", {1, 1e6})->capture_default_str();
  add_number_option(c, "--seed", a.seed, "seed of the scenarios", kNonNegative)->capture_default_str();
  c->add_option("--strategies", a.strategies, "comma-separated: none, switch, mjls, switch+brakes, mjls+brakes")
      ->capture_default_str();
  add_number_option(c, "--threads", a.threads, "worker threads (0: every core)", {0, 256})->capture_default_str();
  add_number_option(c, "--time-bins", a.time_bins, "columns of the heat maps (1 … 100)", {1, 100})
      ->capture_default_str();
  add_experiment_options(c, a);
  c->remove_option(c->get_option("--fault"));  // the study draws its own
  add_walk_options(c, a, 4);
  add_fault_tolerance_options(c, a.fault_tolerance, false);
}

FaultStudyOptions make_fault_study_options(const FaultsArgs& a) {
  check_fault_walk_start(a);
  FaultStudyOptions o;
  o.scenarios = a.scenarios;
  o.seed = a.seed;
  o.threads = a.threads;
  o.time_bins = a.time_bins;
  o.strategies.clear();
  for (const std::string& name : split(a.strategies, ','))
    o.strategies.push_back(parse_fault_strategy(name, "--strategies"));
  for (std::size_t i = 0; i < o.strategies.size(); ++i)
    for (std::size_t k = 0; k < i; ++k)
      if (o.strategies[i] == o.strategies[k])
        throw InvalidArgument(std::string("--strategies: ") + to_string(o.strategies[i]) + " twice");
  o.walk.walk = make_walk_spec(a, true);
  apply_fault_tolerance(a.fault_tolerance, o.walk);
  return o;
}

}  // namespace bipedlqr::cli
