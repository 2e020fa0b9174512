// A study's items handed out over MPI: rank 0 cuts [begin, end) into chunks and hands them out one
// at a time to the ranks that ask (a slow rank takes fewer; rank 0 walks chunks itself, on a thread
// of its own, while it hands them out); each rank runs a chunk with its own threads and returns its
// result as bytes; rank 0 receives them and passes them on in chunk order, whatever rank ran them
// and when, so that what it builds from them is the same for every number of ranks.
//
// Generic: an item is whatever the caller numbers (scenarios, γ values, tuning starts). Only the
// thread that made the MpiSession calls MPI.
#pragma once

#include <atomic>
#include <cstddef>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "runtime/distributed/mpi_session.h"

namespace bipedlqr::distributed {

struct FarmProgress {
  int chunks_done = 0, chunks = 0;  ///< passed on (in order) so far, and in all
  long items_done = 0, items = 0;
  double elapsed_s = 0;
};

struct FarmOptions {
  int begin = 0, end = 0;  ///< the items, [begin, end), begin ≤ end (none: the ranks are told at once)
  int chunk = 1;           ///< items per chunk, ≥ 1 (the last one may be shorter)
  /// Runs items [b, e) on any rank (on rank 0 in another thread than the session's); its text is
  /// what on_result receives. May throw: the error reaches rank 0, which stops handing out, waits for
  /// the chunks still running, passes on those before the failed one and throws it (the lowest
  /// failed chunk's, its type kept).
  std::function<std::string(int b, int e)> run;
  /// Rank 0 only, in chunk order: chunk c's items [b, e) and run's text. Returning false stops the
  /// farm there (the other ranks' chunks are waited for and dropped; after the last chunk it is no
  /// stop). An exception stops it as a chunk's error does.
  std::function<bool(int c, int b, int e, std::string&& text)> on_result;
  /// Rank 0 only, after every chunk passed on.
  std::function<void(const FarmProgress&)> progress;
  /// Rank 0 only: once set (a signal handler), no chunk is handed out any more and run_farm returns
  /// as soon as rank 0's own chunk has ended (run should watch the same flag; that chunk's result is
  /// dropped), without waiting for the other ranks; what they returned before is passed on. This
  /// is how a job that mpirun tears down ends.
  const std::atomic<bool>* stop = nullptr;
};

struct FarmReport {
  int chunks = 0, chunks_done = 0;  ///< chunks done = passed on to on_result
  bool stopped = false;             ///< by FarmOptions::stop (or on_result returning false)
  bool interrupted = false;         ///< by FarmOptions::stop: the other ranks were not waited for
  std::vector<int> chunks_by_rank;  ///< chunks handed to each rank (rank 0's own included)
  long items_returned = 0;          ///< items of every chunk that came back, passed on or not
  /// Chunks handed out that had not come back when the farm returned (interrupted): chunk, rank.
  std::vector<std::pair<int, int>> unfinished;
  double wall_s = 0;               ///< rank 0's time in run_farm
  double communication_s = 0;      ///< rank 0's time in MPI calls (probes, sends, receives)
  double delivery_s = 0;           ///< rank 0's time in on_result
  std::size_t bytes_received = 0;  ///< results received from the other ranks
};

/// Runs the farm on every rank of the session (every rank must call it, with the same begin, end
/// and chunk). Returns on rank 0 once every chunk was passed on (or it stopped); on the others
/// once rank 0 tells them there is nothing more (their report is empty).
FarmReport run_farm(const MpiSession& session, const FarmOptions& options);

}  // namespace bipedlqr::distributed
