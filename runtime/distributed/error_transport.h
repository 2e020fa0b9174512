// An exception as bytes, for another rank to throw again: its type (the runtime's typed errors)
// and message.
#pragma once

#include <exception>
#include <string>

namespace bipedlqr::distributed {

/// The exception as bytes: one byte of kind (InvalidArgument, NoSolution, IoError, other) and
/// its message.
std::string encode_error(const std::exception_ptr& error);
/// Throws the encoded exception again, its message prefixed by `prefix`.
[[noreturn]] void throw_encoded(const std::string& bytes, const std::string& prefix);

}  // namespace bipedlqr::distributed
