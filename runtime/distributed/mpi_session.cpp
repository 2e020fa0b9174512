#include "runtime/distributed/mpi_session.h"

#include <mpi.h>

#include <stdexcept>
#include <string>

#include "runtime/common/error.h"
#include "runtime/distributed/error_transport.h"

namespace bipedlqr::distributed {

std::string encode_error(const std::exception_ptr& error) {
  try {
    std::rethrow_exception(error);
  } catch (const InvalidArgument& e) {
    return std::string("A") + e.what();
  } catch (const NoSolution& e) {
    return std::string("N") + e.what();
  } catch (const IoError& e) {
    return std::string("I") + e.what();
  } catch (const std::exception& e) {
    return std::string("E") + e.what();
  } catch (...) {
    return "Ean unknown error";
  }
}

void throw_encoded(const std::string& bytes, const std::string& prefix) {
  const std::string what = prefix + (bytes.empty() ? std::string() : bytes.substr(1));
  switch (bytes.empty() ? 'E' : bytes[0]) {
    case 'A':
      throw InvalidArgument(what);
    case 'N':
      throw NoSolution(what);
    case 'I':
      throw IoError(what);
    default:
      throw std::runtime_error(what);
  }
}

MpiSession::MpiSession() {
  int running = 0;
  MPI_Initialized(&running);
  if (running) throw std::runtime_error("MPI is already running in this process");
  int provided = 0;
  if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
    throw std::runtime_error("MPI could not start (MPI_Init_thread failed)");
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  MPI_Comm node;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL, &node);
  MPI_Comm_size(node, &ranks_on_node_);
  MPI_Comm_free(&node);
}

MpiSession::~MpiSession() {
  if (!abandoned_) MPI_Finalize();
}

void MpiSession::agree(const std::function<void()>& prepare) const {
  std::exception_ptr error;
  try {
    prepare();
  } catch (...) {
    error = std::current_exception();
  }
  // The lowest rank that failed (size_ when none) tells every rank its error.
  int failed = error ? rank_ : size_, lowest = size_;
  MPI_Allreduce(&failed, &lowest, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  if (lowest == size_) return;
  std::string bytes = lowest == rank_ ? encode_error(error) : std::string();
  int n = static_cast<int>(bytes.size());
  MPI_Bcast(&n, 1, MPI_INT, lowest, MPI_COMM_WORLD);
  bytes.resize(static_cast<std::size_t>(n));
  MPI_Bcast(bytes.data(), n, MPI_CHAR, lowest, MPI_COMM_WORLD);
  if (rank_ == lowest) std::rethrow_exception(error);
  throw_encoded(bytes, "rank " + std::to_string(lowest) + ": ");
}

}  // namespace bipedlqr::distributed
