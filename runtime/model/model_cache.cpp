#include "runtime/model/model_cache.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <thread>

#include "generator/model/limits.h"  // kMaxTableBytes: bipedgen's own bound, checked before hashing
#include "runtime/common/error.h"
#include "runtime/common/format.h"
#include "runtime/model/child_process.h"
#include "runtime/model/model_library.h"

// Written by runtime/CMakeLists.txt: this build's version, bipedgen, compiler, launcher and flags.
#ifndef BIPEDLQR_VERSION
#error "BIPEDLQR_VERSION must be defined by the build"
#endif

namespace fs = std::filesystem;

namespace bipedlqr {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::uint64_t fnv1a(std::uint64_t h, const std::string& bytes) {
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  return h;
}
constexpr std::uint64_t kFnvBasis = 14695981039346656037ull;

std::string hex(std::uint64_t h) {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}

// The library's check hash: FNV-1a over 64-bit words (then the tail's bytes), eight times fewer
// multiplications than bytewise for the megabytes of a model library, which every use checks.
std::string library_hash(const std::string& bytes) {
  std::uint64_t h = kFnvBasis;
  const std::size_t words = bytes.size() / 8;
  for (std::size_t i = 0; i < words; ++i) {
    std::uint64_t w = 0;
    std::memcpy(&w, bytes.data() + 8 * i, 8);
    h = (h ^ w) * 1099511628211ull;
  }
  return hex(fnv1a(h, bytes.substr(8 * words)));
}

// A whole file, read at once (its size known).
std::string read_library(const fs::path& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw InvalidArgument("library " + path.string() + " cannot be read");
  std::string bytes(static_cast<std::size_t>(in.tellg()), '\0');
  in.seekg(0);
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!in) throw InvalidArgument("library " + path.string() + " cannot be read");
  return bytes;
}

// The link table's bytes: a regular file of at most bipedgen's kMaxTableBytes, so that a device, a
// pipe or a huge file is refused before it is read (bipedgen is then given exactly these bytes).
std::string read_table(const std::string& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st))
    throw InvalidArgument("link table " + path + " cannot be read: " + (ec ? ec.message() : "no such file"));
  if (fs::is_directory(st)) throw InvalidArgument("link table " + path + " is a directory, not a file");
  if (!fs::is_regular_file(st)) throw InvalidArgument("link table " + path + " is not a regular file");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (!ec && size > gen::kMaxTableBytes)
    throw InvalidArgument("link table " + path + " is larger than the " + std::to_string(gen::kMaxTableBytes) +
                          " bytes (8 MiB) a link table may have");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InvalidArgument("link table " + path + " cannot be read: " + std::strerror(errno));
  std::string text;
  char buf[1 << 16];
  while (text.size() <= gen::kMaxTableBytes && in.read(buf, sizeof buf).gcount() > 0)
    text.append(buf, static_cast<std::size_t>(in.gcount()));
  if (in.bad()) throw InvalidArgument("link table " + path + " cannot be read");
  if (text.size() > gen::kMaxTableBytes)
    throw InvalidArgument("link table " + path + " is larger than the " + std::to_string(gen::kMaxTableBytes) +
                          " bytes (8 MiB) a link table may have");
  return text;
}

// How a child ended, for a message: "exit status N" or "stopped by signal N".
std::string ending(int status) {
  return status > 128 ? "stopped by signal " + std::to_string(status - 128) : "exit status " + std::to_string(status);
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  if (from.empty()) return s;
  for (auto p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size())) s.replace(p, from.size(), to);
  return s;
}

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

std::vector<std::string> split_words(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

// Whether `program` can be run: an existing file when it names a path, else found in PATH.
bool runnable(const std::string& program) {
  if (program.find('/') != std::string::npos) return access(program.c_str(), X_OK) == 0;
  for (const std::string& dir : [] {
         std::vector<std::string> dirs;
         std::stringstream ss(env("PATH"));
         for (std::string d; std::getline(ss, d, ':');) dirs.push_back(d.empty() ? "." : d);
         return dirs;
       }())
    if (access((dir + "/" + program).c_str(), X_OK) == 0) return true;
  return false;
}

std::string default_bipedgen() {
  if (std::string e = env("BIPEDLQR_BIPEDGEN"); !e.empty()) return e;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path beside = self.parent_path() / "bipedgen";
    if (access(beside.c_str(), X_OK) == 0) return beside.string();
  }
  if (access(BIPEDLQR_BUILD_BIPEDGEN, X_OK) == 0) return BIPEDLQR_BUILD_BIPEDGEN;
  return "bipedgen";  // from PATH: an installed runtime linked into a program of its own
}

// The compile command's first words: the launcher (when installed) and the compiler.
std::vector<std::string> compiler_command(const ModelBuildOptions& o) {
  if (!o.compiler.empty()) return {o.compiler};
  if (std::string e = env("BIPEDLQR_CXX"); !e.empty()) return {e};
  std::vector<std::string> cmd;
  if (const std::string launcher = BIPEDLQR_MODEL_CXX_LAUNCHER;
      o.use_launcher && !launcher.empty() && runnable(launcher))
    cmd.push_back(launcher);
  cmd.push_back(BIPEDLQR_MODEL_CXX);
  return cmd;
}

std::vector<std::string> compile_flags() {
  std::vector<std::string> f = split_words(BIPEDLQR_MODEL_CXX_FLAGS);
  for (const char* x : {"-std=c++17", "-fPIC", "-fvisibility=hidden"}) f.push_back(x);
  return f;
}

// The manifest of a complete entry: what it was built from, and the library's size and hash.
struct Manifest {
  std::string key;
  std::uintmax_t size = 0;
  std::string hash;
};

std::string manifest_text(const Manifest& m) {
  return "bipedlqr model cache entry\nkey " + m.key + "\nlibrary model.so\nsize " + std::to_string(m.size) + "\nhash " +
         m.hash + "\n";
}

// Whether `entry` holds the complete build of `key`; `why` says what is wrong otherwise.
bool entry_valid(const fs::path& entry, const std::string& key, std::string& why) {
  std::error_code ec;
  if (!fs::exists(entry / "manifest", ec)) {
    why = "";
    return false;
  }
  std::ifstream in(entry / "manifest");
  std::map<std::string, std::string> fields;
  for (std::string line; std::getline(in, line);)
    if (const auto sp = line.find(' '); sp != std::string::npos) fields[line.substr(0, sp)] = line.substr(sp + 1);
  const fs::path lib = entry / "model.so";
  const std::uintmax_t size = fs::file_size(lib, ec);
  if (fields["key"] != key) {
    why = "its manifest is of another build";
  } else if (ec) {
    why = "its library is missing";
  } else if (std::to_string(size) != fields["size"]) {
    why = "its library has " + std::to_string(size) + " bytes, not the " + fields["size"] + " it was built with";
  } else {
    std::string bytes;
    try {
      bytes = read_library(lib);
    } catch (const InvalidArgument&) {
      why = "its library cannot be read";
      return false;
    }
    if (library_hash(bytes) != fields["hash"]) {
      why = "its library's bytes changed since it was built";
    } else {
      return true;
    }
  }
  return false;
}

// An exclusive lock on a file, held for the object's life; a process that ends drops it.
class FileLock {
 public:
  FileLock(const fs::path& path, const std::function<void(const std::string&)>& progress) {
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0)
      throw IoError("model cache: cannot create the lock file " + path.string() + ": " + std::strerror(errno));
    if (flock(fd_, LOCK_EX | LOCK_NB) == 0) return;
    if (progress) progress("waiting for another process building this model (lock " + path.string() + ")");
    while (flock(fd_, LOCK_EX) != 0)
      if (errno != EINTR) throw IoError("model cache: cannot lock " + path.string());
  }
  ~FileLock() { ::close(fd_); }
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  int fd_ = -1;
};

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

// The output of a failed program, for its error message: at most a few kilobytes.
std::string log_excerpt(const fs::path& log) {
  constexpr std::size_t kMax = 6000;
  std::string s = trimmed(read_head(log.string(), kMax + 1));
  if (s.size() > kMax) s = s.substr(0, kMax) + "\n[...]";
  return s.empty() ? "(no output)" : s;
}

// Builds the entry in `work` (empty); `result` gets the timings.
void build_into(const fs::path& work, const std::string& table, const std::string& table_bytes,
                const std::string& label, const std::string& key, const ModelBuildOptions& o,
                ModelLibraryBuild& result) {
  auto say = [&](const std::string& line) {
    if (o.progress) o.progress(line);
  };
  const fs::path src = work / "src", obj = work / "obj", logs = work / "logs", copy = work / "table" / label;
  fs::create_directories(obj);
  fs::create_directories(logs);
  fs::create_directories(copy.parent_path());
  // bipedgen reads the bytes the key was made of, not the file again (which may change meanwhile);
  // its messages name the user's file.
  {
    std::ofstream t(copy, std::ios::binary);
    t << table_bytes;
    t.close();
    if (!t) throw IoError("model cache: cannot write " + copy.string());
  }

  const std::string bipedgen = o.bipedgen.empty() ? default_bipedgen() : o.bipedgen;
  say("generating the kernels of " + table + " (" + bipedgen + ")");
  auto t0 = Clock::now();
  {
    const fs::path log = logs / "bipedgen.log";
    ChildProcess gen(
        {bipedgen, "--model", copy.string(), "--out", src.string(), "--library-entry", "--label", label, "--quiet"},
        log.string());
    if (const int status = gen.wait(); status != 0) {
      const std::string out = replace_all(log_excerpt(log), copy.string(), table);
      if (status == 2 || status == 3) throw InvalidArgument(trimmed(out));
      throw InvalidArgument("bipedgen (" + bipedgen + ") failed on " + table + " (" + ending(status) + "): " + out);
    }
  }
  result.generate_seconds = seconds_since(t0);
  // The kernels' registry layout is the program's only when they come from its own version.
  const std::string banner = read_head((src / "registry.h").string(), 200);
  const std::string want = "// Generated by bipedgen " + std::string(BIPEDLQR_VERSION) + " ";
  if (banner.rfind(want, 0) != 0)
    throw InvalidArgument("bipedgen " + bipedgen + " is not version " + BIPEDLQR_VERSION + " (its output begins '" +
                          banner.substr(0, banner.find('\n')) +
                          "'): give this version's bipedgen with BIPEDLQR_BIPEDGEN");

  std::vector<std::string> units;
  for (const auto& f : fs::directory_iterator(src))
    if (f.path().extension() == ".cpp") units.push_back(f.path().filename().string());
  std::sort(units.begin(), units.end());
  const std::vector<std::string> cxx = compiler_command(o);
  const std::vector<std::string> flags = compile_flags();
  const int jobs = std::max(1, o.jobs > 0 ? o.jobs : static_cast<int>(std::thread::hardware_concurrency()));
  say("compiling " + std::to_string(units.size()) + " translation units, " + std::to_string(jobs) + " at a time (" +
      cxx.back() + ")");

  struct Running {
    std::unique_ptr<ChildProcess> process;
    std::string unit;
    Clock::time_point start;
  };
  std::vector<Running> running;
  std::size_t next = 0, done = 0;
  std::string failure;
  t0 = Clock::now();
  while (next < units.size() || !running.empty()) {
    while (failure.empty() && next < units.size() && static_cast<int>(running.size()) < jobs) {
      const std::string& u = units[next++];
      std::vector<std::string> argv = cxx;
      argv.insert(argv.end(), flags.begin(), flags.end());
      for (const std::string& a :
           {std::string("-c"), (src / u).string(), std::string("-o"), (obj / (u + ".o")).string()})
        argv.push_back(a);
      running.push_back({std::make_unique<ChildProcess>(argv, (logs / (u + ".log")).string()), u, Clock::now()});
    }
    if (running.empty()) break;
    std::vector<ChildProcess*> processes;
    for (Running& r : running) processes.push_back(r.process.get());
    const std::size_t i = wait_any(processes);
    const int status = running[i].process->wait();
    const double secs = seconds_since(running[i].start);
    if (status != 0 && failure.empty())
      failure = "compiling " + running[i].unit + " of " + table + " failed (" + cxx.back() + ", " + ending(status) +
                "):\n" + log_excerpt(logs / (running[i].unit + ".log"));
    if (status == 0) {
      result.unit_seconds.push_back({running[i].unit, secs});
      say("compiled " + std::to_string(++done) + "/" + std::to_string(units.size()) + " " + running[i].unit + " in " +
          format_number(secs, 2) + " s");
    }
    running.erase(running.begin() + static_cast<std::ptrdiff_t>(i));
  }
  if (!failure.empty()) throw InvalidArgument(failure);
  result.compile_seconds = seconds_since(t0);

  t0 = Clock::now();
  {
    std::vector<std::string> argv = cxx;
    argv.insert(argv.end(), {"-shared", "-o", (work / "model.so").string()});
    for (const std::string& u : units) argv.push_back((obj / (u + ".o")).string());
    const fs::path log = logs / "link.log";
    ChildProcess link(argv, log.string());
    if (const int status = link.wait(); status != 0)
      throw InvalidArgument("linking the model library of " + table + " failed (" + cxx.back() + ", " + ending(status) +
                            "):\n" + log_excerpt(log));
  }
  // What the compiler made must load as a model library before it becomes an entry.
  try {
    load_model_library((work / "model.so").string());
  } catch (const InvalidArgument& e) {
    throw InvalidArgument("the library compiled from " + table + " (" + cxx.back() +
                          ") is not a model library: " + e.what());
  }
  result.link_seconds = seconds_since(t0);
  fs::remove_all(obj);
  const std::string bytes = read_library(work / "model.so");
  Manifest m{key, bytes.size(), library_hash(bytes)};
  std::ofstream out(work / "manifest", std::ios::binary);
  out << manifest_text(m);
  out.close();
  if (!out) throw IoError("model cache: cannot write " + (work / "manifest").string());
}

}  // namespace

std::string default_model_cache_dir() {
  if (std::string e = env("BIPEDLQR_CACHE_DIR"); !e.empty()) return e;
  if (std::string e = env("XDG_CACHE_HOME"); !e.empty()) return e + "/bipedlqr";
  if (std::string e = env("HOME"); !e.empty()) return e + "/.cache/bipedlqr";
  return "";
}

ModelLibraryBuild build_model_library(const std::string& link_table, const ModelBuildOptions& o) {
  const auto t0 = Clock::now();
  const std::string table_bytes = read_table(link_table);
  const std::string cache = o.cache_dir.empty() ? default_model_cache_dir() : o.cache_dir;
  if (cache.empty())
    throw InvalidArgument("model cache: no cache directory (set BIPEDLQR_CACHE_DIR, XDG_CACHE_HOME or HOME)");
  const fs::path table_path(link_table);
  const std::string label = table_path.filename().string();
  // The key: everything the library's bytes depend on.
  std::uint64_t h = fnv1a(kFnvBasis, "bipedlqr model cache 1\n" + std::string(BIPEDLQR_VERSION) + "\n");
  for (const std::string& w : compiler_command(o)) h = fnv1a(h, w + "\n");
  h = fnv1a(h, std::string(BIPEDLQR_MODEL_CXX_ID) + "\n");
  for (const std::string& w : compile_flags()) h = fnv1a(h, w + "\n");
  h = fnv1a(h, label + "\n");
  h = fnv1a(h, table_bytes);
  const std::string key = hex(h);
  std::string stem;
  for (char c : table_path.stem().string())
    stem += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' ? c : '_';
  if (stem.size() > 64) stem.resize(64);
  const fs::path models = fs::path(cache) / "models";
  const fs::path entry = models / (stem + "-" + key);

  ModelLibraryBuild result;
  result.entry = entry.string();
  result.library = (entry / "model.so").string();
  std::string why;
  if (!o.rebuild && entry_valid(entry, key, why)) {
    result.total_seconds = seconds_since(t0);
    return result;
  }
  if (o.rebuild) why = "its library does not load";
  std::error_code ec;
  fs::create_directories(models, ec);
  if (ec) throw IoError("model cache: cannot create " + models.string() + ": " + ec.message());
  const FileLock lock(models / (stem + "-" + key + ".lock"), o.progress);
  // Another process may have built it while this one waited.
  if (entry_valid(entry, key, why) && (!o.rebuild || fs::last_write_time(entry / "manifest", ec) > o.rebuild_since)) {
    result.total_seconds = seconds_since(t0);
    return result;
  }
  if (o.progress)
    o.progress("building the model library of " + link_table + " in " + entry.string() +
               (why.empty() ? " (first use)" : " (the cached one is rebuilt: " + why + ")"));
  // Built beside the entry and renamed into place whole, so that a reader never sees half of one.
  const fs::path work = models / (stem + "-" + key + ".building");
  fs::remove_all(work, ec);
  fs::create_directories(work, ec);
  if (ec) throw IoError("model cache: cannot create " + work.string() + ": " + ec.message());
  try {
    build_into(work, link_table, table_bytes, label, key, o, result);
    fs::remove_all(entry);
    fs::rename(work, entry);
  } catch (const fs::filesystem_error& e) {
    fs::remove_all(work, ec);
    throw IoError("model cache: " + std::string(e.what()));
  } catch (...) {
    fs::remove_all(work, ec);
    throw;
  }
  result.built = true;
  result.total_seconds = seconds_since(t0);
  if (o.progress)
    o.progress("built in " + format_number(result.total_seconds, 2) + " s (generate " +
               format_number(result.generate_seconds, 2) + " s, compile " + format_number(result.compile_seconds, 2) +
               " s, link " + format_number(result.link_seconds, 2) + " s)");
  return result;
}

}  // namespace bipedlqr
