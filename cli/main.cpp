// bipedlqr: the command line. Library errors are mapped to exit statuses here and only here
// (cli/cli_common.h): 2 for a bad option, value, input file or output path; 3 for a numerical
// refusal; 130 when Ctrl-C interrupted a run that wrote what it had; 1 for anything else.
#include <cstdio>
#include <iostream>
#include <string>

#if defined(__GLIBC__)  // <cstdio> says
#include <malloc.h>
#endif

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli/cli_common.h"
#include "cli/mpi_study.h"
#include "runtime/common/error.h"
#include "runtime/model/model_registry.h"
#include "runtime/preset/thesis.h"

using namespace bipedlqr;
using nlohmann::json;

namespace bipedlqr::cli {
Command add_gait_command(CLI::App& root);
Command add_linearize_command(CLI::App& root);
Command add_lqr_command(CLI::App& root);
Command add_care_command(CLI::App& root);
Command add_dare_command(CLI::App& root);
Command add_tvlqr_command(CLI::App& root);
Command add_reproduce_command(CLI::App& root);
Command add_simulate_command(CLI::App& root);
Command add_sweep_command(CLI::App& root);
Command add_tune_command(CLI::App& root);
Command add_walk_command(CLI::App& root);
Command add_faults_command(CLI::App& root);
Command add_merge_command(CLI::App& root);
Command add_gait_design_command(CLI::App& gait);
}  // namespace bipedlqr::cli

namespace {

json variant_json(const Variant& v) {
  json j{{"name", v.name},   {"phase", v.phase}, {"kind", to_string(v.kind)},
         {"num_q", v.num_q}, {"num_u", v.num_u}, {"num_p", v.num_p}};
  j["coordinate_names"] = std::vector<std::string>(v.coordinate_names, v.coordinate_names + v.num_q);
  j["input_names"] = std::vector<std::string>(v.input_names, v.input_names + v.num_u);
  j["passive"] = std::vector<std::string>(v.passive_names, v.passive_names + v.num_passive);
  j["param_names"] = std::vector<std::string>(v.param_names, v.param_names + v.num_p);
  j["operation_counts"] = v.operation_counts;
  return j;
}

void print_variants(const Model& m) {
  std::printf("model %s (link table %s, FNV-1a 64 %s): %d variants\n", m.name, m.link_table, m.content_hash,
              m.num_variants);
  std::printf("%-34s %-10s %-7s %5s %5s %5s  %s\n", "variant", "phase", "kind", "num_q", "num_u", "num_p", "passive");
  for (int i = 0; i < m.num_variants; ++i) {
    const Variant& v = m.variants[i];
    std::string passive;
    for (int k = 0; k < v.num_passive; ++k) passive += (k ? "," : "") + std::string(v.passive_names[k]);
    std::printf("%-34s %-10s %-7s %5d %5d %5d  %s\n", v.name, v.phase, to_string(v.kind), v.num_q, v.num_u, v.num_p,
                passive.empty() ? "-" : passive.c_str());
  }
}

// The error on stderr, once per job: an MPI rank other than 0 leaves it and the exit status to rank 0
// (--mpi), which has the same error — a rank that failed first would have mpirun end rank 0 before
// it said why.
int report_error(const std::exception& e, int status) {
  if (cli::errors_left_to_root()) return 0;
  std::cerr << "bipedlqr: " << e.what() << "\n";
  return status;
}

}  // namespace

int main(int argc, char** argv) {
#if defined(__GLIBC__)
  // glibc hands a large freed block back to the kernel at once (mmap above 128 kB, trimming the
  // heap's top) on the main thread's heap: a simulation's buffers, freed and taken again every run,
  // were page-faulted in anew each time — up to 40 % of a fine-step study on one thread (an MPI
  // worker's evaluations run there). The command keeps up to 64 MB of them.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 64 << 20);
#endif
  CLI::App app{"bipedlqr: LQR control of a planar biped that keeps walking when a joint actuator fails"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("bipedlqr ") + BIPEDLQR_VERSION);
  std::string model_name = thesis::kModel, model_file, model_lib;
  bool as_json = false;

  CLI::App* variants = app.add_subcommand("variants", "list the generated variants of a model");
  cli::add_model_options(variants, model_name, model_file, model_lib);
  variants->add_flag("--json", as_json, "print JSON");

  CLI::App* summary = app.add_subcommand("summary", "summary of every compiled model: variants, sizes, op counts");
  summary->add_flag("--json", as_json, "print JSON");

  std::vector<cli::Command> commands{
      cli::add_gait_command(app),  cli::add_linearize_command(app), cli::add_lqr_command(app),
      cli::add_care_command(app),  cli::add_dare_command(app),      cli::add_simulate_command(app),
      cli::add_sweep_command(app), cli::add_reproduce_command(app), cli::add_tune_command(app),
      cli::add_walk_command(app),  cli::add_faults_command(app),    cli::add_tvlqr_command(app),
      cli::add_merge_command(app)};

  // `gait design` before `gait`: the parent command counts as given with its subcommand.
  commands.insert(commands.begin(), cli::add_gait_design_command(*commands.front().app));

  cli::refuse_empty_values(app);
  cli::leave_errors_to_root_of_launcher(argc, argv);
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --help-all, --version: under mpirun, rank 0's only
    return cli::errors_left_to_root() ? 0 : app.exit(e);
  } catch (const CLI::ParseError& e) {
    return report_error(e, 2);
  }

  try {
    for (const cli::Command& c : commands)
      if (*c.app) return c.run();
    if (*variants) {
      cli::resolve_model_source(model_name, model_file, model_lib);
      const Model& m = find_model(model_name);
      if (as_json) {
        json j = json::array();
        for (int i = 0; i < m.num_variants; ++i) j.push_back(variant_json(m.variants[i]));
        std::cout << json{{"model", m.name}, {"variants", j}}.dump(2) << "\n";
      } else {
        print_variants(m);
      }
    } else if (*summary) {
      json all = json::array();
      for (const Model* m : models()) {
        if (as_json) {
          json j = json::array();
          for (int i = 0; i < m->num_variants; ++i) j.push_back(variant_json(m->variants[i]));
          all.push_back(json{{"model", m->name}, {"link_table", m->link_table}, {"variants", j}});
          continue;
        }
        print_variants(*m);
        std::printf("operation counts (add+mul+div+call) of %s/right_ssp: %s\n\n", m->name,
                    find_variant(*m, "right_ssp").operation_counts);
      }
      if (as_json) std::cout << all.dump(2) << "\n";
    }
  } catch (const InvalidArgument& e) {
    return report_error(e, 2);
  } catch (const IoError& e) {
    return report_error(e, 2);
  } catch (const NoSolution& e) {
    return report_error(e, 3);
  } catch (const std::exception& e) {
    return report_error(e, 1);
  }
  return 0;
}
