// Runs a fuzz harness's LLVMFuzzerTestOneInput once on each file given (a directory: each file in
// it), without libFuzzer: the ordinary build (any compiler, and the sanitizer build) replays the
// seed corpus and the regression inputs through the harness as a test. Exits 0 when every input
// was run; a finding ends the process as it would under the fuzzer (an exception, a crash).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);  // NOLINT(readability-identifier-naming)

namespace {

namespace fs = std::filesystem;

void run_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string bytes = ss.str();
  std::fprintf(stderr, "replay %s (%zu bytes)\n", path.c_str(), bytes.size());
  LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 0;
  for (int i = 1; i < argc; ++i) {
    std::vector<fs::path> files;
    if (fs::is_directory(argv[i])) {
      for (const auto& entry : fs::directory_iterator(argv[i]))
        if (entry.is_regular_file()) files.push_back(entry.path());
    } else {
      files.emplace_back(argv[i]);
    }
    std::sort(files.begin(), files.end());  // the same order on every run
    for (const fs::path& f : files) run_file(f), ++runs;
  }
  std::fprintf(stderr, "replayed %d input%s\n", runs, runs == 1 ? "" : "s");
  return runs > 0 ? 0 : 1;  // no input at all: a wrong path, not a pass
}
