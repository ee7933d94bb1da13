// A sweep's progress on stderr: runs done, failed and running, elapsed time and ETA.
#pragma once

#include <cstddef>
#include <string>

#include <chrono>

namespace counterpoise::detail {

class Progress {
 public:
  Progress(std::size_t total, std::size_t skipped, int jobs, bool enabled);

  void Finished(bool ok) { ok ? ++complete_ : ++failed_; }

  void Message(const std::string& text);

  // On a terminal the line is redrawn in place; in a log it is written once per finished run.
  void Show(std::size_t running, bool force);

  void End();

 private:
  std::size_t total_, skipped_;
  int jobs_;
  bool enabled_, tty_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point start_, last_{};
  std::size_t complete_ = 0, failed_ = 0;
};

}  // namespace counterpoise::detail
