#include "runtime/distributed/work_farm.h"

#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstring>
#include <exception>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>

#include "runtime/common/error.h"
#include "runtime/distributed/backoff.h"
#include "runtime/distributed/error_transport.h"

namespace bipedlqr::distributed {

namespace {

using Clock = std::chrono::steady_clock;

// The messages' tags (0 is MpiSession::agree's).
constexpr int kReady = 1, kResult = 2, kError = 3, kWork = 4, kStop = 5;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// A message's bytes: a chunk number, then the payload.
std::string with_chunk(std::int64_t chunk, const std::string& payload) {
  std::string bytes(sizeof chunk, '\0');
  std::memcpy(bytes.data(), &chunk, sizeof chunk);
  return bytes + payload;
}

std::int64_t chunk_of(const std::string& bytes) {
  std::int64_t c = -1;
  if (bytes.size() >= sizeof c) std::memcpy(&c, bytes.data(), sizeof c);
  return c;
}

// A farm's own communicator: a rank that has finished one farm and asks for work in the next must not
// be answered by rank 0 still finishing the first.
struct FarmComm {
  MPI_Comm comm = MPI_COMM_NULL;
  FarmComm() { MPI_Comm_dup(MPI_COMM_WORLD, &comm); }
  ~FarmComm() { MPI_Comm_free(&comm); }
  FarmComm(const FarmComm&) = delete;
  FarmComm& operator=(const FarmComm&) = delete;
};

std::string receive(MPI_Comm comm, const MPI_Status& status) {
  int n = 0;
  MPI_Get_count(&status, MPI_CHAR, &n);
  std::string bytes(static_cast<std::size_t>(n), '\0');
  MPI_Recv(bytes.data(), n, MPI_CHAR, status.MPI_SOURCE, status.MPI_TAG, comm, MPI_STATUS_IGNORE);
  return bytes;
}

void send(MPI_Comm comm, const std::string& bytes, int to, int tag) {
  MPI_Send(bytes.data(), static_cast<int>(bytes.size()), MPI_CHAR, to, tag, comm);
}

void run_worker(MPI_Comm comm, const FarmOptions& o) {
  send(comm, "", 0, kReady);
  Backoff backoff;
  for (;;) {
    int flag = 0;
    MPI_Status status;
    MPI_Iprobe(0, MPI_ANY_TAG, comm, &flag, &status);
    if (!flag) {
      backoff.wait();
      continue;
    }
    backoff.reset();
    const std::string bytes = receive(comm, status);
    if (status.MPI_TAG == kStop) return;
    std::int64_t work[3] = {0, 0, 0};
    std::memcpy(work, bytes.data(), std::min(bytes.size(), sizeof work));
    try {
      send(comm, with_chunk(work[0], o.run(static_cast<int>(work[1]), static_cast<int>(work[2]))), 0, kResult);
    } catch (...) {
      send(comm, with_chunk(work[0], encode_error(std::current_exception())), 0, kError);
    }
  }
}

// Rank 0's own chunk, on a thread of its own; its end wakes rank 0's waiting at once (a chunk of one
// short item would otherwise wait out a whole sleep).
struct LocalChunk {
  std::thread thread;
  int chunk = -1;
  std::mutex mu;
  std::condition_variable ended;
  bool done = false;
  std::string text;
  std::exception_ptr error;

  bool busy() const { return chunk >= 0; }
  void start(const FarmOptions& o, int c, int b, int e) {
    chunk = c, done = false, text.clear(), error = nullptr;
    thread = std::thread([this, &o, b, e] {
      std::string t;
      std::exception_ptr err;
      try {
        t = o.run(b, e);
      } catch (...) {
        err = std::current_exception();
      }
      {
        const std::lock_guard<std::mutex> lock(mu);
        text = std::move(t), error = err, done = true;
      }
      ended.notify_one();
    });
  }
  bool finished() {
    const std::lock_guard<std::mutex> lock(mu);
    return done;
  }
  /// Sleeps for `d`, or less if the chunk under way ends meanwhile.
  void wait(std::chrono::microseconds d) {
    std::unique_lock<std::mutex> lock(mu);
    if (busy()) {
      ended.wait_for(lock, d, [this] { return done; });
    } else {
      lock.unlock();
      std::this_thread::sleep_for(d);
    }
  }
  void join() {
    if (thread.joinable()) thread.join();
  }
};

}  // namespace

FarmReport run_farm(const MpiSession& session, const FarmOptions& o) {
  if (o.begin > o.end || o.chunk < 1 || !o.run) throw InvalidArgument("run_farm: begin > end, a chunk < 1 or no run");
  FarmReport report;
  const FarmComm farm_comm;
  const MPI_Comm comm = farm_comm.comm;
  if (!session.root()) {
    run_worker(comm, o);
    return report;
  }
  const Clock::time_point t0 = Clock::now();
  const int items = o.end - o.begin;
  const int chunks = (items + o.chunk - 1) / o.chunk;
  report.chunks = chunks;
  report.chunks_by_rank.assign(static_cast<std::size_t>(session.size()), 0);
  const auto range_of = [&](int c) {
    const int b = o.begin + c * o.chunk;
    return std::pair{b, std::min(b + o.chunk, o.end)};
  };
  int next = 0, delivered = 0;
  int running_remote = 0;                              // chunks handed to other ranks and not yet back
  std::map<int, std::string> waiting;                  // results that came before an earlier chunk's
  std::optional<std::pair<int, std::string>> failure;  // the lowest chunk that failed, its error
  bool stopping = false;                               // no chunk is handed out any more
  bool ended = false;             // on_result asked to stop (or threw): no result is passed on any more
  std::set<int> stopped_ranks;    // told to stop
  std::map<int, int> running_on;  // chunk → the rank it was handed to, until it is back
  LocalChunk local;
  // Short sleeps: a result waiting unnoticed holds up its rank's next chunk (a generation's points
  // take milliseconds each).
  Backoff backoff(250);

  const auto timed = [&](auto&& f) {
    const Clock::time_point c0 = Clock::now();
    f();
    report.communication_s += seconds_since(c0);
  };
  const auto fail = [&](int c, std::string bytes) {
    if (!failure || c < failure->first) failure = {c, std::move(bytes)};
    stopping = true;
  };
  const auto hand_out = [&](int to) {
    if (stopping || next >= chunks) {
      timed([&] { send(comm, "", to, kStop); });
      stopped_ranks.insert(to);
      return;
    }
    const auto [b, e] = range_of(next);
    const std::int64_t work[3] = {next, b, e};
    std::string bytes(sizeof work, '\0');
    std::memcpy(bytes.data(), work, sizeof work);
    timed([&] { send(comm, bytes, to, kWork); });
    running_on[next] = to;
    ++next, ++running_remote;
    ++report.chunks_by_rank[static_cast<std::size_t>(to)];
  };
  // In chunk order; after a failure, the chunks before the failed one still (as one process would).
  const auto deliver = [&] {
    for (auto it = waiting.find(delivered); it != waiting.end() && !ended && (!failure || delivered < failure->first);
         it = waiting.find(delivered)) {
      const auto [b, e] = range_of(delivered);
      const Clock::time_point d0 = Clock::now();
      bool more = true;
      try {
        more = !o.on_result || o.on_result(delivered, b, e, std::move(it->second));
      } catch (...) {
        // Rank 0's own error (a checkpoint that cannot be written): the farm winds down as for a chunk's.
        fail(delivered, encode_error(std::current_exception()));
        ended = true;
      }
      report.delivery_s += seconds_since(d0);
      waiting.erase(it);
      ++delivered;
      if (o.progress) {
        FarmProgress p;
        p.chunks_done = delivered, p.chunks = chunks;
        p.items_done = range_of(delivered - 1).second - o.begin, p.items = items;
        p.elapsed_s = seconds_since(t0);
        o.progress(p);
      }
      if (!more && delivered < chunks) ended = stopping = report.stopped = true;
    }
  };

  for (;;) {
    if (o.stop && o.stop->load() && !report.interrupted) stopping = report.stopped = report.interrupted = true;
    if (local.busy() && local.finished()) {
      local.join();
      running_on.erase(local.chunk);
      if (local.error) {
        fail(local.chunk, encode_error(local.error));
      } else if (!(o.stop && o.stop->load())) {
        report.items_returned += range_of(local.chunk).second - range_of(local.chunk).first;
        waiting.emplace(local.chunk, std::move(local.text));
      }  // else dropped: rank 0's own chunk may have ended early on the stop, with part of its items
      local.chunk = -1;
      deliver();
    }
    if (!local.busy() && !stopping && next < chunks) {
      const auto [b, e] = range_of(next);
      local.start(o, next, b, e);
      running_on[next] = 0;
      ++next;
      ++report.chunks_by_rank[0];
    }
    int flag = 0;
    MPI_Status status;
    timed([&] { MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, comm, &flag, &status); });
    if (flag) {
      backoff.reset();
      std::string bytes;
      timed([&] { bytes = receive(comm, status); });
      const int from = status.MPI_SOURCE;
      if (status.MPI_TAG == kResult || status.MPI_TAG == kError) {
        const int c = static_cast<int>(chunk_of(bytes));
        running_on.erase(c);
        if (status.MPI_TAG == kResult) report.items_returned += range_of(c).second - range_of(c).first;
      }
      if (status.MPI_TAG == kResult) {
        --running_remote;
        report.bytes_received += bytes.size();
        waiting.emplace(static_cast<int>(chunk_of(bytes)), bytes.substr(sizeof(std::int64_t)));
        deliver();
      } else if (status.MPI_TAG == kError) {
        --running_remote;
        fail(static_cast<int>(chunk_of(bytes)), bytes.substr(sizeof(std::int64_t)));
      }
      hand_out(from);
      continue;
    }
    const bool all_told = static_cast<int>(stopped_ranks.size()) == session.size() - 1;
    if (report.interrupted && !local.busy()) break;  // the others are not waited for
    if (!local.busy() && running_remote == 0 && all_told && (stopping || delivered == chunks)) break;
    local.wait(backoff.next());
  }
  report.chunks_done = delivered;
  report.unfinished.assign(running_on.begin(), running_on.end());
  report.wall_s = seconds_since(t0);
  if (failure) throw_encoded(failure->second, "");
  return report;
}

}  // namespace bipedlqr::distributed
