// A progress bar on stderr, drawn only when stderr is a terminal (scripts get clean output).
// Thread-safe.
#pragma once

#include <unistd.h>

#include <cstdio>
#include <mutex>
#include <string>

namespace conelab::cli {

class ProgressBar {
 public:
  // With `lines` a non-terminal stderr gets a plain line every 10 % instead of nothing.
  explicit ProgressBar(std::string label, bool lines = false)
      : label_(std::move(label)), tty_(isatty(2) == 1), lines_(lines) {}
  ~ProgressBar() {
    if (tty_ && drawn_) std::fputs("\n", stderr);
  }
  void Update(int done, int total) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!tty_) {
      const int tenth = total > 0 ? 10 * done / total : 10;
      if (lines_ && tenth > last_tenth_) {
        std::fprintf(stderr, "%s: %d/%d runs\n", label_.c_str(), done, total);
        last_tenth_ = tenth;
      }
      return;
    }
    const int width = 40;
    const int filled = total > 0 ? width * done / total : width;
    std::fprintf(stderr, "\r%s [%.*s%*s] %d/%d runs", label_.c_str(), filled,
                 "########################################", width - filled, "", done, total);
    std::fflush(stderr);
    drawn_ = true;
  }

 private:
  std::string label_;
  bool tty_;
  bool lines_;
  int last_tenth_ = -1;
  bool drawn_ = false;
  std::mutex mutex_;
};

}  // namespace conelab::cli
