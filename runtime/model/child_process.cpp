#include "runtime/model/child_process.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <thread>

#include "runtime/common/error.h"

extern char** environ;

namespace bipedlqr {

namespace {
int status_of(int raw) { return WIFEXITED(raw) ? WEXITSTATUS(raw) : WIFSIGNALED(raw) ? 128 + WTERMSIG(raw) : 1; }
}  // namespace

ChildProcess::ChildProcess(const std::vector<std::string>& argv, const std::string& log_path) {
  if (argv.empty()) throw InvalidArgument("ChildProcess: no program");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const int rc = posix_spawnp(&pid_, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    pid_ = -1;
    throw InvalidArgument("cannot run " + argv[0] + ": " + std::strerror(rc));
  }
}

ChildProcess::ChildProcess(ChildProcess&& other) noexcept
    : pid_(other.pid_), waited_(other.waited_), status_(other.status_) {
  other.pid_ = -1;
}

ChildProcess::~ChildProcess() {
  if (pid_ > 0 && !waited_) wait();
}

int ChildProcess::wait() {
  if (waited_ || pid_ <= 0) return status_;
  int raw = 0;
  pid_t got = 0;
  while ((got = waitpid(pid_, &raw, 0)) < 0 && errno == EINTR) {}
  waited_ = true;
  status_ = got < 0 ? 1 : status_of(raw);
  return status_;
}

bool ChildProcess::ended() {
  if (waited_ || pid_ <= 0) return true;
  int raw = 0;
  pid_t got = 0;
  while ((got = waitpid(pid_, &raw, WNOHANG)) < 0 && errno == EINTR) {}
  if (got == 0) return false;
  waited_ = true;
  status_ = got < 0 ? 1 : status_of(raw);
  return true;
}

std::size_t wait_any(const std::vector<ChildProcess*>& running) {
  for (;;) {
    for (std::size_t i = 0; i < running.size(); ++i)
      if (running[i]->ended()) return i;
    // Compiles take seconds: a few milliseconds of latency cost nothing.
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

std::string read_head(const std::string& path, std::size_t max_bytes) {
  std::ifstream in(path, std::ios::binary);
  std::string s(max_bytes, '\0');
  in.read(s.data(), static_cast<std::streamsize>(max_bytes));
  s.resize(static_cast<std::size_t>(in.gcount()));
  return s;
}

}  // namespace bipedlqr
