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
  // Work found already done (a resumed run's epochs): counted as done, but not in the rate,
  // so the ETA is the remaining work at the pace of this call.
  void skip(std::uint64_t n);
  void finish();
  double elapsed_s() const;

 private:
  void print(std::uint64_t done, bool final_line);
  std::string label_, unit_;
  std::uint64_t total_, done_ = 0, skipped_ = 0;
  bool quiet_, tty_, finished_ = false;
  int last_percent_ = -1;
  std::chrono::steady_clock::time_point start_, last_draw_;
  std::mutex mu_;
};

std::string format_duration(double seconds);

// Units per second over this call's work (done - skipped), and the seconds the rest takes at
// that pace (-1: no pace yet).
double progress_rate(std::uint64_t done, std::uint64_t skipped, double elapsed_s);
double progress_eta(std::uint64_t done, std::uint64_t skipped, std::uint64_t total,
                    double elapsed_s);

}  // namespace efference
