#include "runtime/distributed/farm_rounds.h"

#include <mpi.h>

#include <cstdint>
#include <cstring>
#include <exception>
#include <limits>
#include <string>

#include "runtime/common/error.h"
#include "runtime/distributed/backoff.h"

namespace bipedlqr::distributed {

namespace {

// A round's header: {1, begin, end, chunk}, or {0, …} for the end of the rounds.
constexpr std::size_t kHeader = 4 * sizeof(std::int64_t);

// Short sleeps: the ranks wait here between generations, which follow each other closely.
void wait_for(MPI_Request& request) {
  Backoff backoff(250);
  for (int done = 0;;) {
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
    if (done) return;
    backoff.wait();
  }
}

// MPI_COMM_WORLD's broadcast from rank 0 of a size, then the bytes, each waited for without spinning.
void broadcast(std::string& bytes) {
  if (bytes.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw InvalidArgument("farm rounds: an input of " + std::to_string(bytes.size()) +
                          " bytes is more than one MPI message holds");
  std::int64_t n = static_cast<std::int64_t>(bytes.size());
  MPI_Request request;
  MPI_Ibcast(&n, 1, MPI_INT64_T, 0, MPI_COMM_WORLD, &request);
  wait_for(request);
  bytes.resize(static_cast<std::size_t>(n));
  if (n == 0) return;
  MPI_Ibcast(bytes.data(), static_cast<int>(n), MPI_CHAR, 0, MPI_COMM_WORLD, &request);
  wait_for(request);
}

std::string header(std::int64_t kind, std::int64_t begin, std::int64_t end, std::int64_t chunk) {
  const std::int64_t h[4] = {kind, begin, end, chunk};
  std::string bytes(kHeader, '\0');
  std::memcpy(bytes.data(), h, kHeader);
  return bytes;
}

void require_root(const MpiSession& session, bool root, const char* what) {
  if (session.root() != root)
    throw InvalidArgument(std::string(what) + (root ? ": rank 0's call" : ": not rank 0's call"));
}

}  // namespace

FarmReport run_farm_round(const MpiSession& session, const std::string& input, const FarmOptions& options) {
  require_root(session, true, "run_farm_round");
  std::string bytes = header(1, options.begin, options.end, options.chunk) + input;
  broadcast(bytes);
  return run_farm(session, options);
}

void end_farm_rounds(const MpiSession& session) {
  require_root(session, true, "end_farm_rounds");
  std::string bytes = header(0, 0, 0, 1);
  broadcast(bytes);
}

void serve_farm_rounds(
    const MpiSession& session,
    const std::function<std::function<std::string(int b, int e)>(const std::string& input)>& make_run) {
  require_root(session, false, "serve_farm_rounds");
  for (;;) {
    std::string bytes;
    broadcast(bytes);
    std::int64_t h[4] = {0, 0, 0, 1};
    if (bytes.size() >= kHeader) std::memcpy(h, bytes.data(), kHeader);
    if (h[0] == 0) return;
    FarmOptions o;
    o.begin = static_cast<int>(h[1]), o.end = static_cast<int>(h[2]), o.chunk = static_cast<int>(h[3]);
    try {
      o.run = make_run(bytes.substr(kHeader));
    } catch (...) {
      // The round still runs here (rank 0 waits for every rank), its chunks failing with this error.
      const std::exception_ptr error = std::current_exception();
      o.run = [error](int, int) -> std::string { std::rethrow_exception(error); };
    }
    run_farm(session, o);
  }
}

}  // namespace bipedlqr::distributed
