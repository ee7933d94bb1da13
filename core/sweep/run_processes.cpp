#include "core/sweep/run_processes.h"

#include <fcntl.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <vector>

#include "core/framework/errors.h"

namespace counterpoise::detail {

namespace fs = std::filesystem;

std::string SignalName(int sig) {
  static const std::map<int, const char*> kNames = {
      {SIGHUP, "SIGHUP"},   {SIGINT, "SIGINT"},   {SIGQUIT, "SIGQUIT"}, {SIGILL, "SIGILL"},
      {SIGTRAP, "SIGTRAP"}, {SIGABRT, "SIGABRT"}, {SIGBUS, "SIGBUS"},   {SIGFPE, "SIGFPE"},
      {SIGKILL, "SIGKILL"}, {SIGSEGV, "SIGSEGV"}, {SIGPIPE, "SIGPIPE"}, {SIGALRM, "SIGALRM"},
      {SIGTERM, "SIGTERM"}, {SIGXCPU, "SIGXCPU"}, {SIGSYS, "SIGSYS"}};
  const auto it = kNames.find(sig);
  std::string text = it != kNames.end() ? it->second : "signal " + std::to_string(sig);
  const char* description = strsignal(sig);
  if (description != nullptr) text += std::string(": ") + description;
  return text;
}

Child ChildProcesses::Start(std::size_t r) {
  const SweepRun& run = sweep_.runs[r];
  const fs::path run_dir = options_.out_dir / "runs" / run.id;
  const fs::path log = options_.out_dir / "logs" / (run.id + ".log");
  const int input = memfd_create(("counterpoise-run-" + run.id).c_str(), MFD_CLOEXEC);
  if (input < 0) throw RunError(std::string("memfd_create failed: ") + std::strerror(errno));
  std::size_t written = 0;
  while (written < run.resolved_yaml.size()) {
    const ssize_t n = ::write(input, run.resolved_yaml.data() + written, run.resolved_yaml.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      ::close(input);
      throw RunError(std::string("cannot write a run's config: ") + std::strerror(errno));
    }
    written += static_cast<std::size_t>(n);
  }
  ::lseek(input, 0, SEEK_SET);
  const int output = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (output < 0) {
    ::close(input);
    throw RunError(log.string() + ": cannot be written: " + std::strerror(errno));
  }
  const std::string command_line = options_.command_line + " --only " + run.id;
  std::vector<std::string> args = {options_.executable, "sweep-run",       "--out",      run_dir.string(),
                                   "--config-file",     sweep_.base_file, "--command-line", command_line};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t parent = getpid();

  const pid_t pid = fork();
  if (pid < 0) {
    ::close(input);
    ::close(output);
    throw RunError(std::string("fork failed: ") + std::strerror(errno));
  }
  if (pid == 0) {
    // Only async-signal-safe calls from here to exec.
    setpgid(0, 0);                      // the sweep, not the terminal, decides when a run stops
    prctl(PR_SET_PDEATHSIG, SIGKILL);   // a killed sweep leaves no run behind
    if (getppid() != parent) _exit(127);
    signal(SIGPIPE, SIG_DFL);
    sigprocmask(SIG_SETMASK, &parent_mask_, nullptr);
    dup2(input, STDIN_FILENO);
    dup2(output, STDOUT_FILENO);
    dup2(output, STDERR_FILENO);
    execv(argv[0], argv.data());
    _exit(127);
  }
  setpgid(pid, pid);  // also here, so that a signal sent right after fork reaches the group
  ::close(input);
  ::close(output);
  Child child;
  child.pid = pid;
  child.run = r;
  child.start = Clock::now();
  return child;
}

}  // namespace counterpoise::detail

namespace counterpoise {

int DefaultJobs() {
  if (const char* cpus = std::getenv("SLURM_CPUS_PER_TASK"); cpus != nullptr && *cpus != '\0') {
    const int n = std::atoi(cpus);
    if (n > 0) return n;
  }
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0) return std::max(1, CPU_COUNT(&set));
  return static_cast<int>(std::max(1L, sysconf(_SC_NPROCESSORS_ONLN)));
}

}  // namespace counterpoise
