// `bench detect`'s output: one JSON line, or a few lines of text.
#include <algorithm>
#include <cstdio>
#include <string>

#include "attenuate/bench.hpp"

namespace efference::attenuate {
namespace {

std::string format(const char* fmt, auto... args) {
  const int n = std::snprintf(nullptr, 0, fmt, args...);
  std::string s(static_cast<std::size_t>(n) + 1, '\0');
  std::snprintf(s.data(), s.size(), fmt, args...);
  s.pop_back();
  return s;
}

std::string means(const EpochDetection& d) {
  std::string s;
  for (std::size_t c = 0; c < d.mean_markers.size(); ++c)
    s += format("%s%.4f", c ? "," : "", d.mean_markers[c]);
  return s;
}

long long ll(std::int64_t v) { return static_cast<long long>(v); }

double per_s(const DetectBench& b, const PathTiming& t) { return double(b.attenuated) / t.seconds; }

double max_residual(const DetectBench& b) {
  return std::max(b.whole.detection.soft.max_residual, b.crops.detection.soft.max_residual);
}

}  // namespace

std::string bench_warnings(const DetectBench& b, const DetectBenchOptions& o) {
  std::string s;
  if (!o.model && (b.main_active < o.alive_lo || b.main_active > o.alive_hi))
    s += format(
        "warning: after %d epochs the output is above zero on %.1f%% of the test "
        "pixels, outside --alive %g:%g\n",
        b.epochs, 100 * b.main_active, o.alive_lo, o.alive_hi);
  if (b.whole.detection.changed == 0)
    s += "warning: the model's masks change no pixel of any image; both paths only predict "
         "(train longer, or give --model a live run's checkpoint)\n";
  return s;
}

std::string to_json(const DetectBench& b) {
  const EpochDetection &w = b.whole.detection, &f = b.crops.detection;
  std::string names;
  for (std::size_t c = 0; c < b.conditions.size(); ++c)
    names += (c ? ",\"" : "\"") + b.conditions[c] + "\"";
  // soft_poisson's solves: every mask region on the whole-image path, those reaching a crop
  // on the board-crop one.
  std::string soft;
  if (b.soft)
    soft = format(
        ",\"soft\":{\"regions_whole\":%lld,\"unknowns_whole\":%lld,"
        "\"regions_board_crops\":%lld,\"unknowns_board_crops\":%lld,"
        "\"max_relative_residual\":%.3g}",
        ll(w.soft.regions), ll(w.soft.unknowns), ll(f.soft.regions), ll(f.soft.unknowns),
        max_residual(b));
  return format(
             "{\"bench\":\"detect\",\"threads\":%d,\"images\":%lld,\"width\":%d,\"height\":%d,"
             "\"model\":{\"source\":\"%s\",\"variant\":\"%s\",\"scaling\":\"%s\",\"epochs\":%d,"
             "\"main_active\":%.4f,\"train_seconds\":%.2f},"
             "\"conditions\":[%s],\"edited_share\":%.4f,\"changed_share\":%.4f,",
             b.threads, ll(b.images), b.width, b.height, b.model_source.c_str(), b.variant.c_str(),
             b.scaling.c_str(), b.epochs, b.main_active, b.train_seconds, names.c_str(),
             b.edited_share, b.changed_share) +
         format(
             "\"whole\":{\"setup_seconds\":%.3f,\"seconds\":%.4f,\"images_per_s\":%.1f,"
             "\"detector_calls\":%lld,\"mean_markers\":[%s]},",
             b.whole.setup_seconds, b.whole.seconds, per_s(b, b.whole), ll(w.detector_calls),
             means(w).c_str()) +
         format(
             "\"board_crops\":{\"path\":\"%s\",\"fallback\":\"%s\",\"boards\":%zu,"
             "\"raw_crop_agreement\":%.6f,\"predicted_images\":%lld,\"setup_seconds\":%.3f,"
             "\"seconds\":%.4f,\"images_per_s\":%.1f,\"changed_crops\":%lld,"
             "\"detector_calls\":%lld,\"exact_masks\":%lld,\"mean_markers\":[%s]},",
             b.fell_back ? "whole-image" : "board-crops", b.fallback_reason.c_str(), b.boards,
             b.raw_crop_agreement, ll(b.predicted_images), b.crops.setup_seconds, b.crops.seconds,
             per_s(b, b.crops), ll(f.changed), ll(f.detector_calls), ll(f.exact_masks),
             means(f).c_str()) +
         format("\"speedup\":%.3f,\"agreement\":%.6f,\"agreement_attenuated\":%.6f%s}\n", b.speedup,
                b.agreement, b.agreement_attenuated, soft.c_str());
}

std::string to_text(const DetectBench& b) {
  const EpochDetection &w = b.whole.detection, &f = b.crops.detection;
  std::string s = format(
      "bench detect: %lld test images (%dx%d), %lld attenuated image-conditions, %d "
      "thread(s)\n",
      ll(b.images), b.width, b.height, ll(b.attenuated), b.threads);
  s += format("  model        %s (%s, %d epochs, output active on %.1f%% of test pixels)\n",
              b.model_source.c_str(), b.variant.c_str(), b.epochs, 100 * b.main_active);
  s += format("  masks        non-empty on %.1f%%, change pixels on %.1f%% of image-conditions\n",
              100 * b.edited_share, 100 * b.changed_share);
  s += format("  whole        %.3f s (%.1f images/s, %lld detections)\n", b.whole.seconds,
              per_s(b, b.whole), ll(w.detector_calls));
  if (b.fell_back) s += format("  board crops  whole images: %s\n", b.fallback_reason.c_str());
  s += format(
      "  board crops  %.3f s (%.1f images/s; %zu boards, %lld images predicted, %lld "
      "changed crops, %lld detected)\n",
      b.crops.seconds, per_s(b, b.crops), b.boards, ll(b.predicted_images), ll(f.changed),
      ll(f.detector_calls));
  s += format("  speedup      %.2fx; per-image counts agree on %.4f%% (attenuated %.4f%%)\n",
              b.speedup, 100 * b.agreement, 100 * b.agreement_attenuated);
  if (b.soft)
    s += format(
        "  poisson      whole: %lld regions, %lld unknowns; board crops: %lld regions, "
        "%lld unknowns; largest relative residual %.3g\n",
        ll(w.soft.regions), ll(w.soft.unknowns), ll(f.soft.regions), ll(f.soft.unknowns),
        max_residual(b));
  return s;
}

}  // namespace efference::attenuate
