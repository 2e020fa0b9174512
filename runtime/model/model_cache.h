// A link table made into a model library on first use and cached (bipedlqr --model-file): bipedgen
// generates the kernels, the C++ compiler this program was built with compiles them with this
// build's flags into a shared object, one translation unit per variant in parallel, and the result
// is kept in a per-user cache directory keyed by the table, the program's version and the compiler.
// Later uses find it at once. One process builds an entry at a time (a lock file beside it); a
// second waits and then uses the first's. An entry is checked (size and hash of the library,
// recorded in its manifest) before it is used, and rebuilt when it fails the check.
//
// Cache directory: $BIPEDLQR_CACHE_DIR, else $XDG_CACHE_HOME/bipedlqr, else ~/.cache/bipedlqr; each
// entry is models/<table stem>-<key>/ holding model.so, manifest and the generated sources (src/).
// Deleting the directory (or any entry) is always safe: it is rebuilt when next needed.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace bipedlqr {

struct ModelBuildOptions {
  std::string cache_dir;  ///< default: default_model_cache_dir()
  /// The generator; default: $BIPEDLQR_BIPEDGEN, else bipedgen beside the running program (an
  /// installed bipedlqr), else this build's bipedgen, else bipedgen from PATH. It must be this
  /// program's version.
  std::string bipedgen;
  /// The C++ compiler; default: $BIPEDLQR_CXX, else the compiler this program was built with (run
  /// through the build's compiler launcher, e.g. ccache, when that is installed).
  std::string compiler;
  bool use_launcher = true;  ///< false: the compiler alone, never the build's launcher (a cold build)
  int jobs = 0;              ///< compiles at a time; 0: one per hardware thread
  /// Build even though the entry passes its check (its library failed to load), unless another
  /// process has rebuilt it since rebuild_since (its manifest is newer).
  bool rebuild = false;
  std::filesystem::file_time_type rebuild_since{};
  /// Called with a line of progress (generating, each unit compiled, waiting for another process);
  /// empty: silent.
  std::function<void(const std::string&)> progress;
};

struct ModelLibraryBuild {
  std::string library;  ///< the shared object to load (load_model_library)
  std::string entry;    ///< its cache entry directory
  bool built = false;   ///< false: the cache held it
  double generate_seconds = 0, compile_seconds = 0, link_seconds = 0, total_seconds = 0;
  /// Each translation unit's compile, wall seconds from start to end, in the order they finished.
  std::vector<std::pair<std::string, double>> unit_seconds;
};

/// The cache directory the defaults name (see above); "" when no variable gives one.
std::string default_model_cache_dir();

/// The cache entry of `link_table`, built if it is missing or fails its check. Throws
/// InvalidArgument naming the cause: the table cannot be read, bipedgen refuses it (its message),
/// bipedgen or the compiler cannot be run or is of another version, a unit fails to compile (the
/// compiler's message); IoError when the cache directory cannot be written. A failed build leaves
/// no entry behind.
ModelLibraryBuild build_model_library(const std::string& link_table, const ModelBuildOptions& options = {});

}  // namespace bipedlqr
