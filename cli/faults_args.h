// The options of `faults` as the command and the Python module (python/) read them, and the fault
// study (runtime/fault/fault_study.h) they describe.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "cli/walk_args.h"
#include "runtime/fault/fault_study.h"

namespace bipedlqr::cli {

/// The study's options: a walk's (without --fault: the study draws its own) and its own.
struct FaultsArgs : WalkArgs {
  int scenarios = 100, threads = 0, time_bins = 8;
  unsigned long seed = 1;
  std::string strategies = "none,switch,mjls,switch+brakes,mjls+brakes";
  std::string shard, shard_out;  ///< the command's --shard i/N and --shard-out FILE
  /// The command's --checkpoint FILE, --checkpoint-every K (scenarios per chunk; 0: a twentieth of
  /// the scenarios walked, at least 1), --resume and --stop-after-chunks N (0: never).
  std::string checkpoint;
  int checkpoint_every = 0, stop_after_chunks = 0;
  bool resume = false;
  bool mpi = false;       ///< --mpi: one rank of an MPI job (cli/mpi_study.h)
  int mpi_lose_rank = 0;  ///< --mpi-test-lose-rank R (0: none), a test's lost rank
};

/// The options of `faults` but its outputs: --scenarios, --seed, --strategies, --threads,
/// --time-bins, the experiment's but --fault, the walk's (4 steps by default) and the fault
/// tolerance's shared by every walk (the command adds --svg and --json).
void add_faults_options(CLI::App* command, FaultsArgs& args);

/// The study the options describe; the model must be loaded (resolve_model_source). Throws
/// InvalidArgument naming the option: a start no fault walk takes (check_fault_walk_start), an
/// unknown or repeated strategy, a bad walk.
FaultStudyOptions make_fault_study_options(const FaultsArgs& args);

}  // namespace bipedlqr::cli
