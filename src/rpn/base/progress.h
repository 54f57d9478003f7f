#pragma once
// A progress bar on stderr for long jobs: "generate  1234/5000  24.7%  310/s  eta 12s".
// On a terminal it redraws one line; otherwise it prints a line every 10% so logs stay short.
// Thread-safe: workers call advance().

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace rpn {

class Progress {
 public:
  // `total` units of work; `quiet` prints nothing (tests, --quiet).
  Progress(std::string label, int64_t total, bool quiet = false);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void advance(int64_t n = 1);
  // Sets a short status suffix ("loss 0.231").
  void set_status(std::string status);
  // Prints the final line (also called by the destructor).
  void finish();
  int64_t done() const { return done_.load(); }

 private:
  void draw(bool final_line);

  std::string label_;
  int64_t total_;
  bool quiet_;
  bool tty_;
  std::atomic<int64_t> done_{0};
  std::mutex mu_;
  std::string status_;
  int last_decile_ = -1;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace rpn
