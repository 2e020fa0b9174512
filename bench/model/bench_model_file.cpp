// bench_model_file: what `bipedlqr <command> --model-file TABLE` costs. The first use of a table
// (a fresh cache, the compiler alone, no launcher cache) generates and compiles its model library:
// the generate, compile and link times, and each unit's compile; later uses check the cache entry
// and load it. Whole processes: `bipedlqr variants --model-file` (cached) against `--model` of the
// same table compiled in, in the same run. Prints figures; asserts nothing.
//   build/bench/model/bench_model_file [--repeats N] [--jobs N] [--table FILE]
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "runtime/model/model_cache.h"
#include "runtime/model/model_library.h"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

double process_seconds(const std::string& cmd) {
  const auto t0 = Clock::now();
  if (std::system((cmd + " > /dev/null 2>&1").c_str()) != 0) std::fprintf(stderr, "failed: %s\n", cmd.c_str());
  return since(t0);
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 3, jobs = 0;
  std::string table = BENCH_TABLE;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--repeats")) repeats = std::max(1, std::atoi(argv[i + 1]));
    if (!std::strcmp(argv[i], "--jobs")) jobs = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--table")) table = argv[i + 1];
  }
  const fs::path cache = fs::temp_directory_path() / ("bench_model_file." + std::to_string(::getpid()));
  bipedlqr::ModelBuildOptions o;
  o.cache_dir = cache.string();
  o.use_launcher = false;
  o.jobs = jobs;

  std::printf("bench_model_file: %s, %d first use(s) in a fresh cache, compiler alone, %s jobs\n", table.c_str(),
              repeats, jobs > 0 ? std::to_string(jobs).c_str() : "hardware-thread");
  std::vector<double> first, generate, compile, link;
  bipedlqr::ModelLibraryBuild last;
  for (int r = 0; r < repeats; ++r) {
    fs::remove_all(cache);
    last = bipedlqr::build_model_library(table, o);
    first.push_back(last.total_seconds);
    generate.push_back(last.generate_seconds);
    compile.push_back(last.compile_seconds);
    link.push_back(last.link_seconds);
  }
  std::printf("first use, s (median of %d): total %.2f = generate %.2f + compile %.2f + link %.2f (+ %.2f other)\n",
              repeats, median(first), median(generate), median(compile), median(link),
              median(first) - median(generate) - median(compile) - median(link));
  double unit_sum = 0;
  std::printf("compile per unit (last first use), wall s:\n");
  for (const auto& [unit, s] : last.unit_seconds) {
    std::printf("  %-36s %6.2f\n", unit.c_str(), s);
    unit_sum += s;
  }
  std::printf("  %-36s %6.2f  (%zu units; wall of the parallel compile %.2f s)\n", "sum", unit_sum,
              last.unit_seconds.size(), last.compile_seconds);

  std::vector<double> cached, load;
  for (int r = 0; r < std::max(5, repeats); ++r) {
    const auto t0 = Clock::now();
    const bipedlqr::ModelLibraryBuild b = bipedlqr::build_model_library(table, o);
    cached.push_back(since(t0));
    const auto t1 = Clock::now();
    bipedlqr::load_model_library(b.library);
    load.push_back(since(t1));
  }
  std::printf(
      "later use, in process, ms (median): cache check %.3f, load %.3f (the first load; later ones hit "
      "dlopen's table)\n",
      1e3 * median(cached), 1e3 * load.front());

  const std::string env = "BIPEDLQR_CACHE_DIR=" + cache.string() + " ";
  std::vector<double> file_run, compiled_run;
  for (int r = 0; r < std::max(5, repeats); ++r) {
    file_run.push_back(process_seconds(env + BIPEDLQR_EXE + " variants --model-file " + table));
    compiled_run.push_back(process_seconds(std::string(BIPEDLQR_EXE) + " variants --model five-link-walker"));
  }
  std::printf(
      "whole process `bipedlqr variants`, s (median): --model-file cached %.4f, --model compiled in %.4f, "
      "ratio %.2f\n",
      median(file_run), median(compiled_run), median(file_run) / median(compiled_run));
  fs::remove_all(cache);
  return 0;
}
