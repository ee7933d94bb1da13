#include "core/sweep/sweep_runner.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <deque>
#include <map>
#include <set>
#include <sstream>

#include "core/framework/errors.h"
#include "core/sweep/run_processes.h"
#include "core/sweep/sweep_folder.h"
#include "core/sweep/sweep_progress.h"

namespace counterpoise {
namespace {

namespace fs = std::filesystem;
using detail::Child;
using detail::ChildProcesses;
using detail::Clock;
using detail::Progress;
using detail::RunState;

}  // namespace

int SweepOutcome::exit_code() const {
  if (stop_signal != 0) return 128 + stop_signal;
  return failed == 0 ? 0 : 1;
}

SweepOutcome RunSweep(const Sweep& sweep, const SweepOptions& options) {
  if (options.jobs < 1) throw InputError("--jobs " + std::to_string(options.jobs) + ": expected at least 1");
  if (options.executable.empty()) throw InputError("internal: no executable to run the sweep's runs with");
  const fs::path& dir = options.out_dir;
  detail::CreateSweepFolder(dir);

  std::set<std::string> only(options.only.begin(), options.only.end());
  for (const auto& id : only) {
    const bool known = std::any_of(sweep.runs.begin(), sweep.runs.end(), [&](const SweepRun& r) { return r.id == id; });
    if (!known) throw InputError("--only " + id + ": expected the id of a run of " + sweep.file + ", found none");
  }

  detail::WriteIndex(dir, sweep);
  detail::SliceLock lock(dir, options.shard);

  SweepOutcome outcome;
  std::deque<std::size_t> pending =
      detail::SelectRuns(dir, sweep, options, only, &outcome.selected, &outcome.skipped);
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
    const RunState state = detail::ReadRunState(run_dir, run.id);
    bool ok = state.status == "complete";
    std::string reason;
    if (!ok) {
      if (child.timed_out) {
        std::ostringstream text;
        text << "exceeded the time limit of " << time_limit << " s (killed)";
        reason = text.str();
      } else if (outcome.stop_signal != 0 && WIFSIGNALED(wait_status)) {
        reason = "interrupted: the sweep was stopped by " + detail::SignalName(outcome.stop_signal);
      } else if (WIFSIGNALED(wait_status)) {
        reason = "killed by signal " + std::to_string(WTERMSIG(wait_status)) + " (" + detail::SignalName(WTERMSIG(wait_status)) + ")";
      } else if (state.status == "failed" && !state.error.empty()) {
        reason = state.error;  // the run recorded its own failure
      } else {
        const int code = WIFEXITED(wait_status) ? WEXITSTATUS(wait_status) : -1;
        const std::string last = detail::LastLine(dir / "logs" / (run.id + ".log"));
        reason = "exit code " + std::to_string(code) + (last.empty() ? "" : ": " + last);
      }
      if (state.status != "failed" || state.error != reason) detail::MarkFailed(run_dir, run.id, reason);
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
      progress.Message("sweep: " + detail::SignalName(sig) + ": stopping " + std::to_string(active.size()) +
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
