#pragma once
// The progress line of long commands (a sequence, a video): on a terminal one line redrawn in
// place ("label [####....] 120/211, 31.2 frames/s, 0:03 left"), otherwise a plain line every
// `plain_every` items and at the end ("label: 100/211 frames, retrained 4"), without rate or time
// left, so that logs stay readable and the same for the same run.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

namespace terramap::app {

class ProgressLine {
 public:
  ProgressLine(std::string label, size_t total, const char* unit = "frames", size_t plain_every = 50)
      : label_(std::move(label)), unit_(unit), total_(total), plain_every_(plain_every ? plain_every : 1),
        tty_(::isatty(2) == 1), t0_(std::chrono::steady_clock::now()) {}
  ~ProgressLine() { finish(); }

  /// `done` items of `total` finished; `extra` is appended (e.g. "motion model 0").
  void update(size_t done, const std::string& extra = "") {
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    const double rate = el > 0 ? double(done) / el : 0;
    const double left = rate > 0 ? double(total_ - done) / rate : 0;
    char line[512];
    if (tty_) {
      const int width = 24;
      const int filled = total_ ? int(double(width) * double(done) / double(total_)) : width;
      const std::string bar = std::string(size_t(filled), '#') + std::string(size_t(width - filled), '.');
      std::snprintf(line, sizeof line, "\r%s [%s] %zu/%zu, %.1f %s/s, %d:%02d left%s%s   ", label_.c_str(), bar.c_str(),
                    done, total_, rate, unit_, int(left) / 60, int(left) % 60, extra.empty() ? "" : ", ", extra.c_str());
      drawn_ = true;
    } else {
      // A plain line: how far, no rate and no time left (those are the terminal's bar; a log
      // gets the command's own timing line at the end).
      if (done % plain_every_ != 0 && done != total_) return;
      std::snprintf(line, sizeof line, "%s: %zu/%zu %s%s%s\n", label_.c_str(), done, total_, unit_,
                    extra.empty() ? "" : ", ", extra.c_str());
    }
    std::fputs(line, stderr);
    std::fflush(stderr);
  }

  /// A message of its own line (e.g. a skipped step), not overwritten by the next update.
  void note(const std::string& text) {
    finish();
    std::fprintf(stderr, "%s: %s\n", label_.c_str(), text.c_str());
    std::fflush(stderr);
  }

  /// Ends the redrawn line (a newline on a terminal); called by the destructor too.
  void finish() {
    if (tty_ && drawn_) std::fputs("\n", stderr);
    drawn_ = false;
  }

 private:
  std::string label_;
  const char* unit_;
  size_t total_, plain_every_;
  bool tty_, drawn_ = false;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace terramap::app
