// bench_generate: bipedgen's generation time, peak memory, output size and emitted operation counts
// for planar biped trees of 5 to 20 links (a torso chain and two legs), every default variant
// (the full model, and every single-joint free and locked variant, of both phases), in one run, so
// the larger trees are read against the 5-link time of the same run. Also the growth of the kernels'
// operation counts with the number of links. Prints figures; asserts nothing.
//   cmake --build build --target bench_generate && build/bench/generator/bench_generate [--repeats 3]
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

// A planar biped of n links: a torso chain of n − 2k links and two legs of k = (n − 1)/2 links each.
std::string tree_table(int n) {
  const int k = (n - 1) / 2, t = n - 2 * k;
  std::ostringstream o;
  o << "[model]\nname = \"tree" << n << "\"\ngravity = 9.81\n\n";
  for (int i = 0; i < t; ++i) {
    o << "[[link]]\nname = \"torso" << i << "\"\n";
    if (i > 0) o << "parent = \"torso" << i - 1 << "\"\njoint = \"spine" << i << "\"\n";
    o << "length = 0.3\ncom = 0.15\nmass = 5.0\ninertia = 0.05\n\n";
  }
  for (const char* side : {"right", "left"}) {
    std::string parent = "torso0";
    for (int j = 0; j < k; ++j) {
      const std::string name = std::string(side) + "_" + std::to_string(j);
      o << "[[link]]\nname = \"" << name << "\"\nparent = \"" << parent << "\"\njoint = \"" << side << "_j" << j
        << "\"\n";
      if (j == 0) o << "parent_at = 0.3\n";
      o << "length = " << 0.8 / k << "\ncom = " << 0.4 / k << "\nmass = 3.0\ninertia = 0.03\n\n";
      parent = name;
    }
  }
  for (const char* side : {"right", "left"})
    o << "[[foot]]\nname = \"" << side << "\"\nlink = \"" << side << "_" << k - 1 << "\"\nankle = \"" << side
      << "_ankle\"\n\n";
  return o.str();
}

struct Run {
  double wall_s = 0, cpu_s = 0, peak_mb = 0;
  std::string out;
};

// bipedgen as a child process: its wall time, CPU time (user + system) and peak resident memory.
Run run_bipedgen(const std::vector<std::string>& args) {
  int pipefd[2];
  if (pipe(pipefd) != 0) std::exit(1);
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(pipefd[1], STDOUT_FILENO);
    close(pipefd[0]);
    std::vector<char*> argv{const_cast<char*>(BIPEDGEN_EXECUTABLE)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(BIPEDGEN_EXECUTABLE, argv.data());
    _exit(127);
  }
  close(pipefd[1]);
  Run r;
  char buf[4096];
  for (ssize_t got; (got = read(pipefd[0], buf, sizeof buf)) > 0;) r.out.append(buf, static_cast<size_t>(got));
  close(pipefd[0]);
  int status = 0;
  rusage ru{};
  wait4(pid, &status, 0, &ru);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.cpu_s = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
            1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
  r.peak_mb = static_cast<double>(ru.ru_maxrss) / 1024.0;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::fprintf(stderr, "bench_generate: bipedgen failed:\n%s\n", r.out.c_str());
    std::exit(1);
  }
  return r;
}

// The operation counts bipedgen prints for one variant: "name=count" pairs on its line.
std::map<std::string, long> op_counts(const std::string& out, const std::string& variant) {
  std::map<std::string, long> ops;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    std::string first;
    words >> first;
    if (first != variant) continue;
    for (std::string w; words >> w;)
      if (const auto eq = w.find('='); eq != std::string::npos) ops[w.substr(0, eq)] = std::stol(w.substr(eq + 1));
  }
  return ops;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 3;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--repeats") == 0) repeats = std::max(1, std::atoi(argv[i + 1]));
  const fs::path dir = fs::temp_directory_path() / ("bench_generate." + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::vector<int> sizes{5, 9, 13, 17, 20};
  const unsigned cores = std::max(1L, sysconf(_SC_NPROCESSORS_ONLN));
  std::printf(
      "bipedgen on planar trees (torso chain + two legs), every default variant, %d repeat(s), medians; "
      "%u hardware threads; load is the machine's at the time\n\n",
      repeats, cores);
  std::printf("%6s %8s %10s %10s %12s %10s %9s %10s\n", "links", "variants", "wall (s)", "cpu (s)", "cpu, 1 thr",
              "peak (MB)", "out (MB)", "vs 5 links");
  std::map<int, std::map<std::string, long>> ops;
  double wall5 = 0;
  for (int n : sizes) {
    const fs::path table = dir / ("tree" + std::to_string(n) + ".toml");
    std::ofstream(table) << tree_table(n);
    const fs::path out = dir / ("out" + std::to_string(n));
    std::vector<double> wall, cpu, cpu1, peak;
    Run last;
    for (int r = 0; r < repeats; ++r) {
      last = run_bipedgen({"--model", table.string(), "--out", out.string(), "--progress-after", "1e6"});
      wall.push_back(last.wall_s), cpu.push_back(last.cpu_s), peak.push_back(last.peak_mb);
      cpu1.push_back(
          run_bipedgen({"--model", table.string(), "--out", out.string(), "--jobs", "1", "--progress-after", "1e6"})
              .cpu_s);
    }
    std::uintmax_t bytes = 0;
    int files = 0;
    for (const auto& e : fs::directory_iterator(out)) bytes += fs::file_size(e.path()), ++files;
    const int variants =
        (files - 4) / 2;  // a header and a source per variant; registry.h/.cpp, variant_registry.h, sin_cos.h
    ops[n] = op_counts(last.out, "right_ssp");
    if (n == 5) wall5 = median(wall);
    std::printf("%6d %8d %10.3f %10.3f %12.3f %10.1f %9.1f %9.1fx\n", n, variants, median(wall), median(cpu),
                median(cpu1), median(peak), static_cast<double>(bytes) / 1e6, median(wall) / wall5);
  }
  std::printf(
      "\noperations of right_ssp's kernels (add + mul + div + call), and their growth exponent "
      "log(ops(20)/ops(13)) / log(20/13):\n%-22s",
      "kernel");
  for (int n : sizes) std::printf(" %8d", n);
  std::printf(" %9s\n", "exponent");
  for (const auto& [name, count] : ops[5]) {
    (void)count;
    std::printf("%-22s", name.c_str());
    for (int n : sizes) std::printf(" %8ld", ops[n][name]);
    std::printf(" %9.2f\n", std::log(static_cast<double>(ops[20][name]) / static_cast<double>(ops[13][name])) /
                                std::log(20.0 / 13.0));
  }
  fs::remove_all(dir);
  return 0;
}
