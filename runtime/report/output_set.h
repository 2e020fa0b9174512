// A set of output files (a run's figures, a sweep's CSVs, reproduce's report) put in place as a
// whole: a failed or killed run leaves the previous complete set or the new one, never a mixture,
// and no temporaries that pile up.
#pragma once

#include <string>
#include <string_view>

#include "runtime/report/atomic_file.h"

namespace bipedlqr::report {

/// The file every set holds at its top (a line saying what wrote it): it marks a directory that a
/// new set may replace.
inline constexpr const char* kOutputSetMarker = ".bipedlqr-output";

/// Why `directory` may not be replaced by a set — it exists and is not a directory, or holds
/// entries but no kOutputSetMarker (files a set did not write: replacing them would lose them) —
/// or "" when it may: it is missing, empty or a previous set. Never throws.
std::string output_set_refusal(const std::string& directory);

/// The files of one set, written into a temporary directory `<target>.tmp.<pid>.<n>` beside the
/// target (same file system, so that the rename is atomic) and renamed into place by commit(). A set
/// that is destroyed without commit() — an exception on the way, a failed write — removes its
/// temporary; one whose process is killed leaves it to the next set's remove_stale_temporaries.
class OutputSet {
 public:
  /// Creates the temporary directory (and the target's missing parents), after removing the stale
  /// temporaries beside the target. Throws InvalidArgument if `target` is empty or
  /// output_set_refusal refuses it; IoError naming the path and the OS error if a directory cannot
  /// be created.
  explicit OutputSet(const std::string& target);
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;
  ~OutputSet();

  /// Writes `contents` to the relative path `name` ("a.csv", "gamma-1e-07/errors.svg": its
  /// directories are created) in the set. Throws InvalidArgument for an empty or absolute name, a
  /// '..' or '.' part, or the marker's name, or after commit(); IoError if the file cannot be
  /// written.
  void write(const std::string& name, std::string_view contents);

  /// Puts the set in place as `target`: renamed there if `target` is missing; otherwise exchanged
  /// with it in one step (Linux renameat2 RENAME_EXCHANGE; where the file system cannot, the old
  /// set is renamed aside first, so that `target` is briefly missing but never mixed) and the old
  /// set removed. Throws InvalidArgument if `target` has become unreplaceable meanwhile, IoError if
  /// a rename fails; the temporary is removed then and the previous set stays.
  void commit();

  const std::string& target() const { return target_; }
  /// The temporary directory the set is written into (for tests and messages).
  const std::string& temporary() const { return temporary_; }

 private:
  std::string target_, temporary_;
  bool committed_ = false;
};

}  // namespace bipedlqr::report
