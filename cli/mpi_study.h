// `--mpi` on the study commands (faults, sweep, tune): the flag, and what the commands share when
// they run as one rank of an MPI job — the threads a rank uses, progress on rank 0, the farm's
// figures. Without MPI in the build, --mpi is refused with how to get it.
#pragma once

#include <functional>
#include <string>

#include <CLI/CLI.hpp>

#if BIPEDLQR_WITH_MPI
#include "runtime/distributed/mpi_session.h"
#include "runtime/distributed/work_farm.h"
#endif

namespace bipedlqr::cli {

/// Adds --mpi to a study command.
void add_mpi_flag(CLI::App* command, bool& mpi);

/// Throws InvalidArgument naming --mpi when this build has no MPI.
void require_mpi_build(const std::string& command);

#if BIPEDLQR_WITH_MPI
/// The threads of one rank: `given` when > 0 (rank 0 notes on stderr when that is more than the cores
/// it may run on: mpirun binds ranks to cores), else the node's cores shared by the job's ranks on
/// that node, but no more than the cores the rank is bound to (at least 1).
int rank_threads(int given, const distributed::MpiSession& session);

/// Rank 0's progress for the whole job, on stderr: chunks and items done, items per second and
/// the time left, at most every `every_s` seconds and at the last chunk. `items` names them
/// ("scenarios", "γ values", "starts").
std::function<void(const distributed::FarmProgress&)> farm_progress_printer(const std::string& command,
                                                                            const std::string& items, int ranks,
                                                                            double every_s = 2);

/// Rank 0's summary of a farm on stderr: ranks, chunks each ran, the share of time in
/// communication and in passing results on.
void print_farm_report(const std::string& command, const distributed::FarmReport& report);

#endif

/// The signals of a run that keeps what it did when stopped, for the guard's life: SIGINT and SIGTERM
/// go to `handler` (it stops and says what is done) in one process or rank 0 of a job (`root`); the
/// other ranks of a job ignore them — mpirun sends SIGTERM to every rank
/// when it ends a job (Ctrl-C, a lost rank) and SIGKILL a moment later (Open MPI 4.1: 1 s), so a rank
/// that died at once would have rank 0 killed before it spoke. Restores the previous handlers.
class InterruptGuard {
 public:
  InterruptGuard(bool root, void (*handler)(int));
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

 private:
  void (*previous_int_)(int);
  void (*previous_term_)(int);
};

/// Set on a rank other than 0: it prints no error, rank 0 reports it once (cli/main.cpp asks).
bool& errors_left_to_root();
/// Sets errors_left_to_root() before the command line is parsed (its errors too) when it has --mpi
/// and the launcher (mpirun, srun) says this process is not rank 0.
void leave_errors_to_root_of_launcher(int argc, const char* const* argv);

}  // namespace bipedlqr::cli
