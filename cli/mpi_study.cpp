#include "cli/mpi_study.h"

#include <sched.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>

#include "runtime/common/error.h"

namespace bipedlqr::cli {

void add_mpi_flag(CLI::App* command, bool& mpi) {
  command->add_flag("--mpi", mpi,
                    "run as one rank of an MPI job (mpirun -np N bipedlqr … --mpi, or srun): rank 0 hands out the "
                    "work in chunks and prints what one process prints");
}

void require_mpi_build(const std::string& command) {
#if !BIPEDLQR_WITH_MPI
  throw InvalidArgument(command +
                        " --mpi: this bipedlqr was built without MPI (install libopenmpi-dev and openmpi-bin — "
                        "scripts/setup-deps.sh does — and build again)");
#else
  (void)command;
#endif
}

InterruptGuard::InterruptGuard(bool root, void (*handler)(int))
    : previous_int_(std::signal(SIGINT, root ? handler : SIG_IGN)),
      previous_term_(std::signal(SIGTERM, root ? handler : SIG_IGN)) {}

InterruptGuard::~InterruptGuard() {
  std::signal(SIGINT, previous_int_);
  std::signal(SIGTERM, previous_term_);
}

bool& errors_left_to_root() {
  static bool left = false;
  return left;
}

void leave_errors_to_root_of_launcher(int argc, const char* const* argv) {
  bool mpi = false;
  for (int i = 1; i < argc; ++i) mpi |= std::string(argv[i]) == "--mpi" || std::string(argv[i]).rfind("--mpi=", 0) == 0;
  if (!mpi) return;
  // Open MPI's, PMIx's, MPICH's and Slurm's names for the rank.
  for (const char* name : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK", "SLURM_PROCID"})
    if (const char* v = std::getenv(name)) {
      errors_left_to_root() = std::string(v) != "0";
      return;
    }
}

#if BIPEDLQR_WITH_MPI
namespace {

// The cores this process may run on: mpirun binds ranks (Open MPI 4.1: each to a core for up to two
// ranks, to a socket beyond, none when oversubscribed), and threads beyond them share those cores.
int usable_cores(int hardware) {
#ifdef __linux__
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, std::min(hardware, CPU_COUNT(&set)));
#endif
  return hardware;
}

}  // namespace

int rank_threads(int given, const distributed::MpiSession& session) {
  const int hardware = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int usable = usable_cores(hardware);
  if (given > 0) {
    if (given > usable && session.root())
      std::fprintf(stderr,
                   "bipedlqr: note: --threads %d, but rank 0 may run on %d core%s only (mpirun binds ranks: `mpirun "
                   "--bind-to none`, or `--map-by slot:pe=%d`, gives each rank more)\n",
                   given, usable, usable == 1 ? "" : "s", given);
    return given;
  }
  return std::max(1, std::min(usable, hardware / std::max(1, session.ranks_on_node())));
}

std::function<void(const distributed::FarmProgress&)> farm_progress_printer(const std::string& command,
                                                                            const std::string& items, int ranks,
                                                                            double every_s) {
  auto last = std::make_shared<double>(-1e300);
  return [=](const distributed::FarmProgress& p) {
    if (p.chunks_done < p.chunks && p.elapsed_s - *last < every_s) return;
    *last = p.elapsed_s;
    const double rate = p.elapsed_s > 0 ? static_cast<double>(p.items_done) / p.elapsed_s : 0;
    const double left = rate > 0 ? static_cast<double>(p.items - p.items_done) / rate : 0;
    std::fprintf(stderr, "%s: %d/%d chunks, %ld/%ld %s, %.3g %s/s, %.0f s left (%d rank%s)\n", command.c_str(),
                 p.chunks_done, p.chunks, p.items_done, p.items, items.c_str(), rate, items.c_str(), left, ranks,
                 ranks == 1 ? "" : "s");
  };
}

void print_farm_report(const std::string& command, const distributed::FarmReport& r) {
  std::string by_rank;
  for (std::size_t k = 0; k < r.chunks_by_rank.size(); ++k)
    by_rank += (k ? ", " : "") + std::to_string(r.chunks_by_rank[k]);
  const double wall = r.wall_s > 0 ? r.wall_s : 1;
  std::fprintf(stderr,
               "%s: %zu rank%s, chunks run by rank: %s; rank 0's %.3f s: %.2f %% in MPI calls, %.2f %% passing results "
               "on, %zu bytes received\n",
               command.c_str(), r.chunks_by_rank.size(), r.chunks_by_rank.size() == 1 ? "" : "s", by_rank.c_str(),
               r.wall_s, 100 * r.communication_s / wall, 100 * r.delivery_s / wall, r.bytes_received);
}
#endif

}  // namespace bipedlqr::cli
