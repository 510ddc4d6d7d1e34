#pragma once
// Progress on stderr for the long-running commands: on a terminal one line per phase, rewritten
// in place; otherwise (logs, CI) a plain line at every 10%.
#include <unistd.h>

#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <string>

namespace focustune::cli {

class ProgressLine {
 public:
  explicit ProgressLine(bool enabled) : enabled_(enabled), tty_(::isatty(STDERR_FILENO) != 0) {}
  ~ProgressLine() { finish(); }

  // `phase` names the line ("fill", "train", "eval"); a new phase ends the previous line.
  void update(const char* phase, uint64_t done, uint64_t total, const std::string& detail) {
    if (!enabled_) return;
    if (phase_ != phase) {
      finish();
      phase_ = phase;
      last_ = uint64_t(-1);
    }
    uint64_t pct = total ? done * 100 / total : 100;
    if (!tty_) pct = pct / 10 * 10;
    if (pct == last_ && done != total) return;
    last_ = pct;
    std::fprintf(stderr, "%s%-6s %3" PRIu64 "%% (%s)%s", tty_ ? "\r" : "", phase, pct, detail.c_str(),
                 tty_ ? "\033[K" : "\n");
    open_ = tty_ && done != total;
    if (tty_ && !open_) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

  // Ends an open terminal line (a phase that stopped short of 100%).
  void finish() {
    if (open_) std::fprintf(stderr, "\n");
    open_ = false;
  }

 private:
  bool enabled_, tty_;
  bool open_ = false;
  std::string phase_;
  uint64_t last_ = uint64_t(-1);
};

}  // namespace focustune::cli
