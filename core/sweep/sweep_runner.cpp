#include "core/sweep/sweep_runner.h"

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <deque>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/framework/config.h"
#include "core/framework/errors.h"
#include "core/experiment/result_folder.h"

namespace counterpoise {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr int kIndexFormat = 1;

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::optional<nlohmann::json> ReadJson(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return std::nullopt;
  try {
    return nlohmann::json::parse(ReadText(path));
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

std::string IsoTime() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof(buffer), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buffer;
}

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

std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds)) return "?";
  const long s = std::lround(std::max(0.0, seconds));
  std::ostringstream out;
  if (s >= 3600) out << s / 3600 << "h" << (s % 3600) / 60 << "m";
  else if (s >= 60) out << s / 60 << "m" << s % 60 << "s";
  else out << s << "s";
  return out.str();
}

std::string LastLine(const fs::path& log) {
  std::string text = ReadText(log);
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  const auto nl = text.rfind('\n');
  std::string line = nl == std::string::npos ? text : text.substr(nl + 1);
  if (line.size() > 500) line = line.substr(0, 500) + "…";
  return line;
}

// --- sweep.json ----------------------------------------------------------------------------------

nlohmann::json IndexOf(const Sweep& sweep) {
  nlohmann::json index;
  index["format"] = kIndexFormat;
  index["sweep_file"] = sweep.file;
  index["base"] = sweep.base_file;
  index["overrides"] = sweep.overrides;
  index["columns"] = sweep.columns;
  nlohmann::json runs = nlohmann::json::array();
  for (const auto& run : sweep.runs) runs.push_back({{"id", run.id}, {"values", run.labels}});
  index["runs"] = runs;
  return index;
}

nlohmann::json ReadIndex(const fs::path& dir) {
  const fs::path path = dir / "sweep.json";
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    throw InputError(dir.string() + ": no sweep.json; expected a sweep folder written by `counterpoise sweep`");
  }
  const auto index = ReadJson(path);
  if (!index || !index->is_object() || !index->contains("runs") || !(*index)["runs"].is_array() ||
      !index->contains("columns") || index->value("format", 0) != kIndexFormat) {
    throw InputError(path.string() + ": expected a sweep index (format " + std::to_string(kIndexFormat) +
                     ") with columns and runs, found something else");
  }
  return *index;
}

// The runs of a folder's sweep must be the runs of this sweep: two sweeps in one folder would mix
// their summaries.
void WriteIndex(const fs::path& dir, const Sweep& sweep) {
  const nlohmann::json index = IndexOf(sweep);
  const fs::path path = dir / "sweep.json";
  std::error_code ec;
  if (fs::exists(path, ec)) {
    const nlohmann::json existing = ReadIndex(dir);
    if (existing["columns"] != index["columns"] || existing["runs"] != index["runs"]) {
      throw InputError(dir.string() + ": holds another sweep (its sweep.json, from " +
                       existing.value("sweep_file", std::string("?")) +
                       ", lists other runs); choose another --out, or run the same sweep file with the "
                       "same --set arguments");
    }
    return;
  }
  WriteFileAtomically(path, index.dump(2) + "\n");
}

// --- summary.csv ---------------------------------------------------------------------------------

std::string CsvCell(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

std::string JsonCell(const nlohmann::json& value) {
  if (value.is_null()) return "";
  if (value.is_string()) return value.get<std::string>();
  if (value.is_boolean()) return value.get<bool>() ? "true" : "false";
  if (value.is_number_integer()) return std::to_string(value.get<long long>());
  if (value.is_number_unsigned()) return std::to_string(value.get<unsigned long long>());
  if (value.is_number_float()) {
    const double v = value.get<double>();
    if (std::isnan(v)) return "nan";
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    char buffer[64];
    const auto result = std::to_chars(buffer, buffer + sizeof(buffer), v);
    return std::string(buffer, result.ptr);
  }
  return value.dump();
}

// Metrics as flat columns: {"a": {"b": 1}, "c": [2, 3]} gives a.b, c[0], c[1].
void Flatten(const nlohmann::json& value, const std::string& prefix, std::map<std::string, std::string>* out) {
  if (value.is_object()) {
    for (const auto& [key, item] : value.items()) Flatten(item, prefix.empty() ? key : prefix + "." + key, out);
  } else if (value.is_array()) {
    for (std::size_t i = 0; i < value.size(); ++i) Flatten(value[i], prefix + "[" + std::to_string(i) + "]", out);
  } else {
    (*out)[prefix] = JsonCell(value);
  }
}

struct RunState {
  std::string status;
  std::string error;
};

RunState ReadRunState(const fs::path& run_dir, const std::string& id) {
  std::error_code ec;
  if (!fs::is_directory(run_dir, ec)) return {"missing", ""};
  const auto manifest = ReadJson(run_dir / "manifest.json");
  if (!manifest || !manifest->is_object() || !(*manifest).contains("status") || !(*manifest)["status"].is_string()) {
    return {"running", ""};
  }
  RunState state{(*manifest)["status"].get<std::string>(), manifest->value("error", std::string())};
  if (state.status == "complete") {
    // A complete folder must hold the run it is named after.
    std::string actual;
    try {
      actual = RunIdOf(YAML::LoadFile((run_dir / "config.resolved.yaml").string()));
    } catch (const YAML::Exception&) {
    }
    if (actual != id) {
      return {"failed", "config.resolved.yaml does not belong to run " + id + (actual.empty() ? "" : " (it is run " + actual + ")")};
    }
    if (!fs::is_regular_file(run_dir / "metrics.json", ec)) return {"failed", "complete, but metrics.json is missing"};
  }
  return state;
}

std::string SummaryText(const fs::path& dir, const nlohmann::json& index, SweepCounts* counts) {
  std::vector<std::string> columns;
  for (const auto& c : index["columns"]) columns.push_back(c.get<std::string>());
  struct Row {
    std::string id;
    std::vector<std::string> labels;
    RunState state;
    std::map<std::string, std::string> metrics;
  };
  std::vector<Row> rows;
  std::set<std::string> metric_names;
  *counts = SweepCounts{};
  for (const auto& run : index["runs"]) {
    Row row;
    row.id = run.at("id").get<std::string>();
    for (const auto& label : run.at("values")) row.labels.push_back(label.get<std::string>());
    const fs::path run_dir = dir / "runs" / row.id;
    row.state = ReadRunState(run_dir, row.id);
    if (row.state.status == "complete") {
      if (const auto metrics = ReadJson(run_dir / "metrics.json")) Flatten(*metrics, "", &row.metrics);
      for (const auto& [name, value] : row.metrics) metric_names.insert(name);
    }
    ++counts->total;
    if (row.state.status == "complete") ++counts->complete;
    else if (row.state.status == "failed") ++counts->failed;
    else if (row.state.status == "running") ++counts->running;
    else ++counts->missing;
    rows.push_back(std::move(row));
  }
  // The outcome first, then the metrics by name.
  std::vector<std::string> metrics;
  if (metric_names.erase("outcome")) metrics.push_back("outcome");
  metrics.insert(metrics.end(), metric_names.begin(), metric_names.end());

  std::ostringstream out;
  out << "run_id";
  for (const auto& c : columns) out << ',' << CsvCell(c);
  out << ",status,error";
  for (const auto& m : metrics) out << ',' << CsvCell(m);
  out << '\n';
  for (const auto& row : rows) {
    out << row.id;
    for (const auto& label : row.labels) out << ',' << CsvCell(label);
    out << ',' << row.state.status << ',' << CsvCell(row.state.error);
    for (const auto& m : metrics) {
      const auto it = row.metrics.find(m);
      out << ',' << (it == row.metrics.end() ? "" : CsvCell(it->second));
    }
    out << '\n';
  }
  return out.str();
}

// --- one run's process ---------------------------------------------------------------------------

// Records why a run did not complete in its manifest (keeping what the run wrote there), and
// removes half-written files, so that the folder says what happened.
void MarkFailed(const fs::path& run_dir, const std::string& id, const std::string& reason) {
  std::error_code ec;
  fs::create_directories(run_dir, ec);
  if (ec) throw RunError(run_dir.string() + ": cannot be created: " + ec.message());
  for (const auto& item : fs::directory_iterator(run_dir, ec)) {
    if (item.path().extension() == ".tmp") fs::remove(item.path(), ec);
  }
  nlohmann::json manifest = nlohmann::json::object();
  if (const auto existing = ReadJson(run_dir / "manifest.json"); existing && existing->is_object()) {
    manifest = *existing;
  }
  manifest["run_id"] = id;
  manifest["status"] = "failed";
  manifest["error"] = reason;
  manifest["end_time"] = IsoTime();
  WriteFileAtomically(run_dir / "manifest.json", manifest.dump(2) + "\n");
}

struct Child {
  pid_t pid = -1;
  std::size_t run = 0;
  Clock::time_point start;
  bool timed_out = false;
};

class ChildProcesses {
 public:
  ChildProcesses(const Sweep& sweep, const SweepOptions& options, const sigset_t& parent_mask)
      : sweep_(sweep), options_(options), parent_mask_(parent_mask) {}

  // Starts run `r`: its config goes through an in-memory file on stdin, its output into the log.
  Child Start(std::size_t r) {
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

 private:
  const Sweep& sweep_;
  const SweepOptions& options_;
  sigset_t parent_mask_;
};

class Progress {
 public:
  Progress(std::size_t total, std::size_t skipped, int jobs, bool enabled)
      : total_(total), skipped_(skipped), jobs_(jobs), enabled_(enabled), tty_(isatty(STDERR_FILENO) == 1),
        start_(Clock::now()) {}

  void Finished(bool ok) { ok ? ++complete_ : ++failed_; }

  void Message(const std::string& text) {
    if (!enabled_) return;
    if (tty_ && shown_) std::cerr << "\r\033[K";
    std::cerr << text << "\n";
    shown_ = false;
  }

  // On a terminal the line is redrawn in place; in a log it is written once per finished run.
  void Show(std::size_t running, bool force) {
    if (!enabled_) return;
    const auto now = Clock::now();
    if (!force && now - last_ < std::chrono::milliseconds(tty_ ? 500 : 1000000000)) return;
    last_ = now;
    const std::size_t finished = complete_ + failed_;
    const std::size_t remaining = total_ - skipped_ - finished;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    std::ostringstream line;
    line << "sweep: " << skipped_ + finished << "/" << total_ << " done, " << failed_ << " failed, " << running
         << " running";
    if (skipped_) line << " (" << skipped_ << " already complete)";
    line << ", elapsed " << FormatDuration(elapsed) << ", ETA ";
    if (remaining == 0) line << "0s";
    else if (finished == 0) line << "unknown";
    else line << FormatDuration(elapsed / static_cast<double>(finished) * static_cast<double>(remaining));
    (void)jobs_;
    if (tty_) {
      std::cerr << "\r\033[K" << line.str() << std::flush;
      shown_ = true;
    } else {
      std::cerr << line.str() << "\n";
    }
  }

  void End() {
    if (enabled_ && tty_ && shown_) std::cerr << "\n";
    shown_ = false;
  }

 private:
  std::size_t total_, skipped_;
  int jobs_;
  bool enabled_, tty_;
  bool shown_ = false;
  Clock::time_point start_, last_{};
  std::size_t complete_ = 0, failed_ = 0;
};

// A lock per slice: two processes running the same runs into one folder would overwrite each
// other's run folders.
class SliceLock {
 public:
  SliceLock(const fs::path& dir, const Shard& shard) {
    path_ = dir / (".lock-" + std::to_string(shard.index) + "-of-" + std::to_string(shard.count));
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw InputError(path_.string() + ": cannot be created: " + std::strerror(errno));
    if (flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const std::string holder = ReadText(path_);
      ::close(fd_);
      throw InputError(dir.string() + ": another sweep is running slice " + std::to_string(shard.index) + "/" +
                       std::to_string(shard.count) + " into it" + (holder.empty() ? "" : " (" + holder + ")") +
                       "; wait for it to end, or choose another --out");
    }
    const std::string holder = "pid " + std::to_string(getpid()) + " on " + HostName();
    if (ftruncate(fd_, 0) == 0) {
      const ssize_t n = ::write(fd_, holder.data(), holder.size());
      (void)n;
    }
  }
  ~SliceLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  SliceLock(const SliceLock&) = delete;
  SliceLock& operator=(const SliceLock&) = delete;

 private:
  fs::path path_;
  int fd_ = -1;
};

}  // namespace

int SweepOutcome::exit_code() const {
  if (stop_signal != 0) return 128 + stop_signal;
  return failed == 0 ? 0 : 1;
}

std::string RunFolderStatus(const fs::path& run_dir, const std::string& id) { return ReadRunState(run_dir, id).status; }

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

SweepCounts RebuildSummary(const fs::path& dir) {
  const nlohmann::json index = ReadIndex(dir);
  SweepCounts counts;
  const std::string text = SummaryText(dir, index, &counts);
  // Several shards may rebuild one folder's summary at once: WriteFileAtomically's temporary
  // names are unique per host and process, and the last rename wins with a whole file.
  WriteFileAtomically(dir / "summary.csv", text);
  return counts;
}

SweepOutcome RunSweep(const Sweep& sweep, const SweepOptions& options) {
  if (options.jobs < 1) throw InputError("--jobs " + std::to_string(options.jobs) + ": expected at least 1");
  if (options.executable.empty()) throw InputError("internal: no executable to run the sweep's runs with");
  const fs::path& dir = options.out_dir;
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) throw InputError(dir.string() + ": expected a sweep folder, found a file");
  if (fs::exists(dir, ec) && !fs::is_empty(dir, ec) && !fs::exists(dir / "sweep.json", ec)) {
    throw InputError(dir.string() + ": exists and is no sweep folder (no sweep.json); choose another --out");
  }
  fs::create_directories(dir / "runs", ec);
  if (!ec) fs::create_directories(dir / "logs", ec);
  if (ec) throw InputError(dir.string() + ": cannot be created: " + ec.message());
  if (::access(dir.c_str(), W_OK) != 0) throw InputError(dir.string() + ": the sweep folder is not writable");

  std::set<std::string> only(options.only.begin(), options.only.end());
  for (const auto& id : only) {
    const bool known = std::any_of(sweep.runs.begin(), sweep.runs.end(), [&](const SweepRun& r) { return r.id == id; });
    if (!known) throw InputError("--only " + id + ": expected the id of a run of " + sweep.file + ", found none");
  }

  WriteIndex(dir, sweep);
  SliceLock lock(dir, options.shard);

  // What this process runs: its slice, minus what is complete (with --resume). Without --resume
  // an existing run folder is an error, found before anything runs.
  SweepOutcome outcome;
  std::deque<std::size_t> pending;
  std::vector<std::string> existing;
  for (const auto& run : sweep.runs) {
    if (!options.shard.Contains(run.index)) continue;
    if (!only.empty() && !only.count(run.id)) continue;
    ++outcome.selected;
    const fs::path run_dir = dir / "runs" / run.id;
    const std::string status = RunFolderStatus(run_dir, run.id);
    if (status == "missing") {
      pending.push_back(run.index);
    } else if (!options.resume) {
      existing.push_back(run.id + " (" + status + ")");
    } else if (status == "complete") {
      ++outcome.skipped;
    } else {
      pending.push_back(run.index);
    }
  }
  if (!existing.empty()) {
    throw InputError(dir.string() + ": " + std::to_string(existing.size()) + " of the runs to run already have a folder, e.g. runs/" +
                     existing.front() + "; pass --resume to keep the complete ones and rerun the rest, or choose another --out");
  }
  for (const std::size_t r : pending) {
    fs::remove_all(dir / "runs" / sweep.runs[r].id, ec);  // a run left "running" or "failed" starts afresh
    if (ec) throw RunError((dir / "runs" / sweep.runs[r].id).string() + ": cannot be removed: " + ec.message());
  }
  RebuildSummary(dir);

  const double time_limit = options.time_limit_s.value_or(sweep.time_limit_s);
  sigset_t handled, parent_mask;
  sigemptyset(&handled);
  for (int sig : {SIGCHLD, SIGINT, SIGTERM, SIGHUP}) sigaddset(&handled, sig);
  // Signals are taken synchronously in the loop below, so that stopping can kill the runs and
  // record why before the sweep exits.
  sigprocmask(SIG_BLOCK, &handled, &parent_mask);
  struct sigaction ignore_pipe {}, old_pipe {};
  ignore_pipe.sa_handler = SIG_IGN;
  sigaction(SIGPIPE, &ignore_pipe, &old_pipe);

  ChildProcesses processes(sweep, options, parent_mask);
  Progress progress(outcome.selected, outcome.skipped, options.jobs, options.progress);
  std::map<pid_t, Child> active;
  Clock::time_point kill_deadline;
  auto last_summary = Clock::now();
  bool summary_stale = false;

  auto finish = [&](const Child& child, int wait_status) {
    const SweepRun& run = sweep.runs[child.run];
    const fs::path run_dir = dir / "runs" / run.id;
    const RunState state = ReadRunState(run_dir, run.id);
    bool ok = state.status == "complete";
    std::string reason;
    if (!ok) {
      if (child.timed_out) {
        std::ostringstream text;
        text << "exceeded the time limit of " << time_limit << " s (killed)";
        reason = text.str();
      } else if (outcome.stop_signal != 0 && WIFSIGNALED(wait_status)) {
        reason = "interrupted: the sweep was stopped by " + SignalName(outcome.stop_signal);
      } else if (WIFSIGNALED(wait_status)) {
        reason = "killed by signal " + std::to_string(WTERMSIG(wait_status)) + " (" + SignalName(WTERMSIG(wait_status)) + ")";
      } else if (state.status == "failed" && !state.error.empty()) {
        reason = state.error;  // the run recorded its own failure
      } else {
        const int code = WIFEXITED(wait_status) ? WEXITSTATUS(wait_status) : -1;
        const std::string last = LastLine(dir / "logs" / (run.id + ".log"));
        reason = "exit code " + std::to_string(code) + (last.empty() ? "" : ": " + last);
      }
      if (state.status != "failed" || state.error != reason) MarkFailed(run_dir, run.id, reason);
      progress.Message("sweep: run " + run.id + " (" + sweep.Describe(run) + ") failed: " + reason);
    }
    ok ? ++outcome.complete : ++outcome.failed;
    progress.Finished(ok);
    summary_stale = true;
  };

  bool reaped = true;  // shows the first line once the first runs have started
  while (!pending.empty() || !active.empty()) {
    while (outcome.stop_signal == 0 && !pending.empty() && static_cast<int>(active.size()) < options.jobs) {
      Child child = processes.Start(pending.front());
      pending.pop_front();
      active.emplace(child.pid, child);
    }
    // After the next runs have started, so that the line counts them.
    progress.Show(active.size(), reaped);
    reaped = false;

    timespec timeout{0, 200 * 1000 * 1000};
    siginfo_t info;
    const int sig = sigtimedwait(&handled, &info, &timeout);
    if ((sig == SIGINT || sig == SIGTERM || sig == SIGHUP) && outcome.stop_signal == 0) {
      outcome.stop_signal = sig;
      pending.clear();
      progress.Message("sweep: " + SignalName(sig) + ": stopping " + std::to_string(active.size()) +
                       " running run(s); --resume continues the sweep");
      for (const auto& [pid, child] : active) kill(-pid, SIGTERM);
      kill_deadline = Clock::now() + std::chrono::seconds(3);
    }

    int wait_status = 0;
    pid_t pid;
    while ((pid = waitpid(-1, &wait_status, WNOHANG)) > 0) {
      const auto it = active.find(pid);
      if (it == active.end()) continue;
      const Child child = it->second;
      active.erase(it);
      finish(child, wait_status);
      reaped = true;
    }

    const auto now = Clock::now();
    for (auto& [child_pid, child] : active) {
      if (time_limit > 0 && !child.timed_out && now - child.start > std::chrono::duration<double>(time_limit)) {
        child.timed_out = true;
        kill(-child_pid, SIGKILL);
      }
      if (outcome.stop_signal != 0 && now > kill_deadline) kill(-child_pid, SIGKILL);
    }
    if (summary_stale && now - last_summary > std::chrono::seconds(2)) {
      RebuildSummary(dir);
      summary_stale = false;
      last_summary = now;
    }
  }
  if (reaped) progress.Show(0, true);
  progress.End();

  sigaction(SIGPIPE, &old_pipe, nullptr);
  // Drop a signal that arrived after the last run ended, then restore the mask.
  timespec zero{0, 0};
  while (sigtimedwait(&handled, nullptr, &zero) > 0) {
  }
  sigprocmask(SIG_SETMASK, &parent_mask, nullptr);
  RebuildSummary(dir);
  return outcome;
}

}  // namespace counterpoise
