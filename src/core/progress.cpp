#include "core/progress.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>

namespace efference {

std::string format_duration(double s) {
  if (s < 0 || s != s) return "?";
  char buf[32];
  const long t = std::lround(s);
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else if (t >= 60)
    std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%.1fs", s);
  return buf;
}

double progress_rate(std::uint64_t done, std::uint64_t skipped, double elapsed_s) {
  const std::uint64_t ran = done > skipped ? done - skipped : 0;
  return elapsed_s > 0 ? static_cast<double>(ran) / elapsed_s : 0.0;
}

double progress_eta(std::uint64_t done, std::uint64_t skipped, std::uint64_t total,
                    double elapsed_s) {
  const double rate = progress_rate(done, skipped, elapsed_s);
  if (done >= total) return 0.0;
  return rate > 0 ? static_cast<double>(total - done) / rate : -1.0;
}

Progress::Progress(std::string label, std::uint64_t total, std::string unit, bool quiet)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      quiet_(quiet),
      tty_(::isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

Progress::~Progress() {
  if (!finished_ && !quiet_ && tty_ && done_ > 0) std::fputc('\n', stderr);
}

double Progress::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::add(std::uint64_t n) {
  std::lock_guard lock(mu_);
  done_ += n;
  print(done_, false);
}

void Progress::skip(std::uint64_t n) {
  std::lock_guard lock(mu_);
  done_ += n;
  skipped_ += n;
  print(done_, false);
}

void Progress::update(std::uint64_t done) {
  std::lock_guard lock(mu_);
  done_ = done;
  print(done_, false);
}

void Progress::finish() {
  std::lock_guard lock(mu_);
  if (finished_) return;
  // A batch log already has the 100% line when the last update reached the total.
  if (tty_ || last_percent_ != 100) print(done_, true);
  finished_ = true;
}

void Progress::print(std::uint64_t done, bool final_line) {
  if (quiet_ || total_ == 0) return;
  const auto now = std::chrono::steady_clock::now();
  const int percent = static_cast<int>(100.0 * static_cast<double>(done) / total_);
  if (!final_line) {
    if (tty_) {
      if (now - last_draw_ < std::chrono::milliseconds(200)) return;
    } else if (percent / 5 == last_percent_ / 5) {
      return;
    }
  }
  last_draw_ = now;
  last_percent_ = percent;
  const double el = std::chrono::duration<double>(now - start_).count();
  const double rate = progress_rate(done, skipped_, el);
  const double eta = progress_eta(done, skipped_, total_, el);
  std::fprintf(stderr, "%s%s: %llu/%llu %s (%d%%), %.1f %s/s, elapsed %s, ETA %s%s",
               tty_ ? "\r" : "", label_.c_str(), static_cast<unsigned long long>(done),
               static_cast<unsigned long long>(total_), unit_.c_str(), percent, rate, unit_.c_str(),
               format_duration(el).c_str(), final_line ? "0s" : format_duration(eta).c_str(),
               tty_ && !final_line ? "\x1b[K" : "\n");
  std::fflush(stderr);
}

}  // namespace efference
