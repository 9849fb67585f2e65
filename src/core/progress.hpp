#pragma once
// Progress with ETA: a redrawn line on a terminal, one line per few percent in a batch log.
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace efference {

class Progress {
 public:
  // total: units of work; unit: what is counted ("samples"); quiet: print nothing.
  Progress(std::string label, std::uint64_t total, std::string unit = "items", bool quiet = false);
  ~Progress();
  // Thread-safe; `done` is the absolute count so far.
  void update(std::uint64_t done);
  void add(std::uint64_t n);
  void finish();
  double elapsed_s() const;

 private:
  void print(std::uint64_t done, bool final_line);
  std::string label_, unit_;
  std::uint64_t total_, done_ = 0;
  bool quiet_, tty_, finished_ = false;
  int last_percent_ = -1;
  std::chrono::steady_clock::time_point start_, last_draw_;
  std::mutex mu_;
};

std::string format_duration(double seconds);

}  // namespace efference
