// The processes of a sweep's runs: each run in a process of its own (fork and exec of
// `counterpoise sweep-run`), its config on stdin, its output into its log. RunSweep keeps `jobs`
// of them running, and stops them at a time limit or a signal.
#pragma once

#include <signal.h>
#include <sys/types.h>

#include <chrono>
#include <cstddef>
#include <string>

#include "core/sweep/sweep.h"
#include "core/sweep/sweep_runner.h"

namespace counterpoise::detail {

using Clock = std::chrono::steady_clock;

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
  Child Start(std::size_t r);

 private:
  const Sweep& sweep_;
  const SweepOptions& options_;
  sigset_t parent_mask_;
};

// "SIGTERM: Terminated".
std::string SignalName(int sig);

}  // namespace counterpoise::detail
