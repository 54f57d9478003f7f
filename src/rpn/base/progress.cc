#include "rpn/base/progress.h"

#include <unistd.h>

#include <cstdio>

#include <fmt/format.h>

namespace rpn {

Progress::Progress(std::string label, int64_t total, bool quiet)
    : label_(std::move(label)),
      total_(total),
      quiet_(quiet),
      tty_(isatty(fileno(stderr)) != 0),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

Progress::~Progress() { finish(); }

void Progress::advance(int64_t n) {
  done_ += n;
  if (quiet_) return;
  std::lock_guard lock(mu_);
  const auto now = std::chrono::steady_clock::now();
  if (tty_) {
    if (now - last_draw_ > std::chrono::milliseconds(100)) {
      last_draw_ = now;
      draw(false);
    }
  } else if (total_ > 0) {
    const int decile = static_cast<int>(10 * done_.load() / total_);
    if (decile != last_decile_ && decile < 10) {
      last_decile_ = decile;
      draw(false);
    }
  }
}

void Progress::set_status(std::string status) {
  std::lock_guard lock(mu_);
  status_ = std::move(status);
}

void Progress::finish() {
  if (quiet_) return;
  std::lock_guard lock(mu_);
  if (finished_) return;
  finished_ = true;
  draw(true);
}

void Progress::draw(bool final_line) {
  const double secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const int64_t d = done_.load();
  const double rate = secs > 0 ? static_cast<double>(d) / secs : 0.0;
  std::string line = fmt::format("{:<10} {}/{}", label_, d, total_);
  if (total_ > 0) line += fmt::format("  {:5.1f}%", 100.0 * static_cast<double>(d) / total_);
  line += fmt::format("  {:.1f}/s", rate);
  if (!final_line && rate > 0 && total_ > d) {
    line += fmt::format("  eta {:.0f}s", static_cast<double>(total_ - d) / rate);
  }
  if (final_line) line += fmt::format("  {:.1f}s", secs);
  if (!status_.empty()) line += "  " + status_;
  if (tty_) {
    std::fprintf(stderr, "\r\033[K%s%s", line.c_str(), final_line ? "\n" : "");
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  std::fflush(stderr);
}

}  // namespace rpn
