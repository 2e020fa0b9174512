// MPI for the life of one object: the process's place in the job (rank, size, ranks on its node),
// and what every rank must agree on before work is handed out. Built only where MPI is found
// (BIPEDLQR_WITH_MPI); a process started without mpirun or srun is a job of one rank.
#pragma once

#include <functional>

namespace bipedlqr::distributed {

class MpiSession {
 public:
  /// MPI_Init_thread with MPI_THREAD_FUNNELED (only the thread that made the session calls MPI; a
  /// rank's own worker threads never do). Throws std::runtime_error if MPI cannot start or is
  /// already running.
  MpiSession();
  /// MPI_Finalize, unless abandon() was called.
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  /// The ranks of the job on this rank's node (MPI_COMM_TYPE_SHARED), this one included: the
  /// threads a rank should use are the node's cores divided by them.
  int ranks_on_node() const { return ranks_on_node_; }
  bool root() const { return rank_ == 0; }

  /// Runs `prepare` on every rank and agrees on its outcome: when it threw on some rank, the
  /// lowest such rank rethrows its exception and every other rank throws the same error (its type
  /// kept: InvalidArgument, NoSolution, IoError, else std::runtime_error), prefixed "rank k: " —
  /// so that a file one node cannot read stops the whole job before any work is handed out.
  void agree(const std::function<void()>& prepare) const;

  /// For a run that ends because the job is being torn down (mpirun ends it after a rank is lost):
  /// the destructor does not call MPI_Finalize, which would wait for ranks that are gone.
  void abandon() { abandoned_ = true; }

 private:
  int rank_ = 0, size_ = 1, ranks_on_node_ = 1;
  bool abandoned_ = false;
};

}  // namespace bipedlqr::distributed
