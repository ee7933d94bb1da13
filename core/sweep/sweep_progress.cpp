#include "core/sweep/sweep_progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>

namespace counterpoise::detail {
namespace {

std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds)) return "?";
  const long s = std::lround(std::max(0.0, seconds));
  std::ostringstream out;
  if (s >= 3600) out << s / 3600 << "h" << (s % 3600) / 60 << "m";
  else if (s >= 60) out << s / 60 << "m" << s % 60 << "s";
  else out << s << "s";
  return out.str();
}

}  // namespace

using Clock = std::chrono::steady_clock;

Progress::Progress(std::size_t total, std::size_t skipped, int jobs, bool enabled)
    : total_(total), skipped_(skipped), jobs_(jobs), enabled_(enabled), tty_(isatty(STDERR_FILENO) == 1),
      start_(Clock::now()) {}

void Progress::Message(const std::string& text) {
  if (!enabled_) return;
  if (tty_ && shown_) std::cerr << "\r\033[K";
  std::cerr << text << "\n";
  shown_ = false;
}

// On a terminal the line is redrawn in place; in a log it is written once per finished run.
void Progress::Show(std::size_t running, bool force) {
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

void Progress::End() {
  if (enabled_ && tty_ && shown_) std::cerr << "\n";
  shown_ = false;
}

}  // namespace counterpoise::detail
