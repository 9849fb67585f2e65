#include "floweval/flow_eval.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "config/config.hpp"
#include "core/error.hpp"
#include "data/dataset.hpp"
#include "data/split.hpp"
#include "flow/flow_field.hpp"
#include "flow/variational_flow.hpp"
#include "generate/scenario.hpp"
#include "nn/model.hpp"
#include "render/renderer.hpp"
#include "vision/farneback.hpp"

namespace efference::floweval {
namespace {

constexpr std::size_t kPx = kCells;
// Samples read at a time: image_hi dominates (76.8 kB each at 320x240).
constexpr std::int64_t kBlock = 64;

bool is_moving(double magnitude_px, float flow_scale, float threshold) {
  return magnitude_px / flow_scale > threshold;
}

double ratio(double num, std::int64_t den) { return den ? num / static_cast<double>(den) : 0.0; }

// |(u, v)| / scale in float, the expression vision::farneback_magnitude and flow::magnitude
// evaluate, so the recomputed target can be compared with the stored one bit for bit.
void target_of(const std::vector<float>& u, const std::vector<float>& v, float scale,
               std::vector<float>& out) {
  const float inv = 1.0f / scale;
  out.resize(u.size());
  for (std::size_t i = 0; i < u.size(); ++i) out[i] = std::sqrt(u[i] * u[i] + v[i] * v[i]) * inv;
}

struct Estimator {
  std::vector<float> u, v, target;
};

}  // namespace

const char* group_name(int g) {
  static constexpr const char* names[kGroups] = {"static", "arm", "ball", "all"};
  return g >= 0 && g < kGroups ? names[g] : "?";
}

std::optional<double> GroupStats::iou() const {
  const std::int64_t uni = est_moving + true_moving - both_moving;
  if (uni == 0) return std::nullopt;
  return static_cast<double>(both_moving) / static_cast<double>(uni);
}

void accumulate(const Truth& t, const Estimate& e, float flow_scale, float threshold,
                EstimatorStats& out) {
  const bool vectors = e.u && e.v;
  for (int y = 0; y < kSide; ++y)
    for (int x = 0; x < kSide; ++x) {
      const std::size_t c = static_cast<std::size_t>(y) * kSide + x;
      if (!t.valid[c]) continue;
      const double tu = t.uv[2 * c], tv = t.uv[2 * c + 1];
      const double truth = std::hypot(tu, tv);
      const double mag = static_cast<double>(e.target[c]) * flow_scale;
      const bool est_moving = e.target[c] > threshold;
      const bool true_moving = is_moving(truth, flow_scale, threshold);
      for (int g : {static_cast<int>(t.source[c]), kGroups - 1}) {
        if (g < 0 || g >= kGroups) continue;  // the reader refuses sources above 2
        GroupStats& s = out.groups[static_cast<std::size_t>(g)];
        ++s.cells;
        if (vectors) s.epe_sum += std::hypot(e.u[c] - tu, e.v[c] - tv);
        s.mag_err_sum += std::abs(mag - truth);
        s.magnitude_sum += mag;
        s.true_magnitude_sum += truth;
        s.est_moving += est_moving;
        s.true_moving += true_moving;
        s.both_moving += est_moving && true_moving;
      }
      if (t.source[c] == 0) {
        StaticEdges& se = out.static_edges;
        auto add = [&](int part) {
          ++se.cells[part];
          se.moving[part] += est_moving;
          se.magnitude_sum[part] += mag;
        };
        if (x == kSide - 1) add(StaticEdges::kRight);
        if (y == kSide - 1) add(StaticEdges::kBottom);
        if (x > 0 && y > 0 && x < kSide - 1 && y < kSide - 1) add(StaticEdges::kInterior);
      }
    }
}

double BorderStats::column_mean(int x) const {
  return ratio(column_sum[static_cast<std::size_t>(x)], frames * kSide);
}
double BorderStats::row_mean(int y) const {
  return ratio(row_sum[static_cast<std::size_t>(y)], frames * kSide);
}
double BorderStats::interior_mean() const {
  return ratio(interior_sum, frames * (kSide - 2) * (kSide - 2));
}
double BorderStats::column_moving_fraction(int x) const {
  return ratio(static_cast<double>(column_moving[static_cast<std::size_t>(x)]), frames * kSide);
}
double BorderStats::row_moving_fraction(int y) const {
  return ratio(static_cast<double>(row_moving[static_cast<std::size_t>(y)]), frames * kSide);
}
double BorderStats::interior_moving_fraction() const {
  return ratio(static_cast<double>(interior_moving), frames * (kSide - 2) * (kSide - 2));
}

void accumulate_border(const float* target, float flow_scale, float threshold, BorderStats& out) {
  bool nonzero = false;
  for (int y = 0; y < kSide; ++y)
    for (int x = 0; x < kSide; ++x) {
      const float t = target[y * kSide + x];
      const double mag = static_cast<double>(t) * flow_scale;
      const bool moving = t > threshold;
      nonzero = nonzero || t != 0.0f;
      out.column_sum[static_cast<std::size_t>(x)] += mag;
      out.row_sum[static_cast<std::size_t>(y)] += mag;
      out.column_moving[static_cast<std::size_t>(x)] += moving;
      out.row_moving[static_cast<std::size_t>(y)] += moving;
      if (x > 0 && y > 0 && x < kSide - 1 && y < kSide - 1) {
        out.interior_sum += mag;
        out.interior_moving += moving;
      }
      out.max = std::max(out.max, mag);
    }
  ++out.frames;
  out.frames_nonzero += nonzero;
}

Report evaluate(const std::filesystem::path& path, const Options& options) {
  const std::string file = path.string();
  const data::DatasetInfo info = data::read_info(path);
  if (!info.flow_true)
    throw InputError(file +
                     ": /samples/flow_true: missing; flow-eval compares the estimators with the "
                     "true motion, stored only by generation with [dataset] flow_true = true "
                     "(efference generate ... --set dataset.flow_true=true)");
  auto [begin, end] = data::part_range(info, data::Part::Test);
  if (options.max_samples >= 0) end = std::min(end, begin + options.max_samples);
  if (end <= begin)
    throw InputError(file + ": no test samples to evaluate (" + std::to_string(info.samples) +
                     " samples in the file)");
  // The file's own [flow] settings: the ones its target was computed with.
  const generate::Scenario job =
      generate::load_scenario(config::Config::parse(info.config, file + " (attribute config)"));
  if (info.hi_width != job.world.image_width || info.hi_height != job.world.image_height)
    throw InputError(file + ": attribute config: camera " + std::to_string(job.world.image_width) +
                     "x" + std::to_string(job.world.image_height) +
                     " does not match /samples/image_hi (" + std::to_string(info.hi_width) + "x" +
                     std::to_string(info.hi_height) + ")");
  vision::pin_opencv_threads();

  Report r;
  r.file = file;
  r.scenario = info.scenario;
  r.stored_method = generate::flow_method_name(job.flow_method);
  r.test_only = info.test_only;
  r.first = begin;
  r.samples = end - begin;
  r.file_samples = info.samples;
  r.flow_scale = info.flow_scale;
  r.threshold = options.threshold;
  r.estimators.resize(3);
  r.estimators[0].name = "stored:" + r.stored_method;
  r.estimators[0].has_vectors = false;
  r.estimators[1].name = "farneback";
  r.estimators[2].name = "variational";

  flow::VariationalFlow variational(job.variational);
  Estimator fb, var, fb_self;
  std::vector<std::uint8_t> next;
  render::Frame hi;
  hi.width = info.hi_width;
  hi.height = info.hi_height;
  // The previous sample's frame i+1, to check against this sample's frame i.
  std::vector<std::uint8_t> last_next;
  std::int32_t last_episode = -1;
  const float scale = info.flow_scale, thr = r.threshold;

  for (std::int64_t b = begin; b < end; b += kBlock) {
    const std::int64_t n = std::min(kBlock, end - b);
    const data::Samples s = data::read_samples(path, b, n, true);
    const std::size_t hpx = static_cast<std::size_t>(info.hi_width) * info.hi_height;
    for (std::int64_t k = 0; k < n; ++k) {
      const auto i = static_cast<std::size_t>(k);
      const std::uint8_t* prev = &s.image[i * kPx];
      hi.gray.assign(s.image_hi.begin() + static_cast<long>(i * hpx),
                     s.image_hi.begin() + static_cast<long>((i + 1) * hpx));
      render::area_downsample(hi, kSide, kSide, next);
      if (s.episode[i] == last_episode) {
        ++r.next_frame_checked;
        r.next_frame_mismatch += std::memcmp(last_next.data(), prev, kPx) != 0;
      }
      last_next = next;
      last_episode = s.episode[i];

      const Truth truth{&s.flow_true[2 * i * kPx], &s.flow_true_valid[i * kPx], &s.source[i * kPx]};
      const float* stored = &s.flow[i * kPx];
      accumulate(truth, {stored, nullptr, nullptr}, scale, thr, r.estimators[0]);

      fb.u.resize(kPx);
      fb.v.resize(kPx);
      vision::farneback_flow(prev, next.data(), kSide, kSide, job.farneback, fb.u.data(),
                             fb.v.data());
      target_of(fb.u, fb.v, scale, fb.target);
      accumulate(truth, {fb.target.data(), fb.u.data(), fb.v.data()}, scale, thr, r.estimators[1]);

      flow::FlowField f = variational.estimate(prev, next.data(), kSide, kSide);
      r.variational_solves += variational.last_stats().solves;
      r.variational_max_residual =
          std::max(r.variational_max_residual, variational.last_stats().max_relative_residual);
      var.u = std::move(f.u);
      var.v = std::move(f.v);
      target_of(var.u, var.v, scale, var.target);
      accumulate(truth, {var.target.data(), var.u.data(), var.v.data()}, scale, thr,
                 r.estimators[2]);

      const std::vector<float>& mine =
          job.flow_method == generate::FlowMethod::Farneback ? fb.target : var.target;
      // Equal values are equal bits here: the reader refuses NaN, and a magnitude is never -0.
      r.stored_reproduced += std::equal(mine.begin(), mine.end(), stored);

      // The same frame twice: the true flow is 0 everywhere.
      fb_self.u.resize(kPx);
      fb_self.v.resize(kPx);
      vision::farneback_flow(prev, prev, kSide, kSide, job.farneback, fb_self.u.data(),
                             fb_self.v.data());
      target_of(fb_self.u, fb_self.v, scale, fb_self.target);
      accumulate_border(fb_self.target.data(), scale, thr, r.farneback_border);
      flow::FlowField z = variational.estimate(prev, prev, kSide, kSide);
      target_of(z.u, z.v, scale, fb_self.target);
      accumulate_border(fb_self.target.data(), scale, thr, r.variational_border);
    }
  }
  return r;
}

}  // namespace efference::floweval
