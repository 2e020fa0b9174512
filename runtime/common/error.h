// Typed errors of the bipedlqr runtime. Library code throws these and never prints or exits;
// the CLI maps InvalidArgument to exit status 2 and NoSolution to exit status 3 (IoError, like any
// other std::exception, to 1).
#pragma once

#include <stdexcept>
#include <string>

namespace bipedlqr {

/// A caller error: wrong sizes, a value out of its domain, an unknown name. The message names
/// the function and the offending argument.
class InvalidArgument : public std::invalid_argument {
 public:
  explicit InvalidArgument(const std::string& what) : std::invalid_argument(what) {}
};

/// A file could not be written or read (the disk, the directory, permissions). The message names
/// the function, the path and the operating system's reason.
class IoError : public std::runtime_error {
 public:
  explicit IoError(const std::string& what) : std::runtime_error(what) {}
};

/// A numerical refusal: the problem as posed has no (stabilizing, finite, ...) solution.
/// The message names the function and the cause.
class NoSolution : public std::runtime_error {
 public:
  explicit NoSolution(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace bipedlqr
