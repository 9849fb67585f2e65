#include "generate/episode.hpp"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cstring>

#include "core/rng.hpp"
#include "sim/world.hpp"
#include "vision/farneback.hpp"

namespace efference::generate {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

constexpr int kS = data::kImage;

}  // namespace

void StageTimes::add(const StageTimes& o) {
  sim_s += o.sim_s;
  render_s += o.render_s;
  flow_s += o.flow_s;
  label_s += o.label_s;
  write_s += o.write_s;
  samples += o.samples;
}

BackgroundRender render_background(const Scenario& job) {
  const int w = job.world.image_width, h = job.world.image_height;
  render::Renderer r(w, h);
  render::Frame f;
  r.render(sim::World::background_scene(job.world), sim::World::camera(job.world), f);
  BackgroundRender b;
  b.images.hi_width = w;
  b.images.hi_height = h;
  b.images.image_hi = f.gray;
  render::area_downsample(f, kS, kS, b.images.image);
  for (std::uint16_t id : f.ids)
    if (const int k = scene::board_of(id); k >= 0) ++b.board_pixels[static_cast<std::size_t>(k)];
  return b;
}

void source_mask(const std::vector<std::uint16_t>& ids_a, const std::vector<std::uint16_t>& ids_b,
                 int w, int h, std::vector<std::uint8_t>& moved, std::uint8_t* out32) {
  assert(ids_a.size() == static_cast<std::size_t>(w) * h && ids_b.size() == ids_a.size());
  // moved[id] holds the class of `id` if it moved, else 0 (static objects have class 0
  // anyway, so only arm and balls can mark a cell).
  moved.assign(65536, 0);
  for (std::size_t p = 0; p < ids_a.size(); ++p)
    if (ids_a[p] != ids_b[p]) {
      moved[ids_a[p]] = static_cast<std::uint8_t>(scene::source_of(ids_a[p]));
      moved[ids_b[p]] = static_cast<std::uint8_t>(scene::source_of(ids_b[p]));
    }
  for (int cy = 0; cy < kS; ++cy) {
    // Pixels whose extent overlaps the cell [cy*h/32, (cy+1)*h/32).
    const int y0 = cy * h / kS, y1 = ((cy + 1) * h + kS - 1) / kS;
    for (int cx = 0; cx < kS; ++cx) {
      const int x0 = cx * w / kS, x1 = ((cx + 1) * w + kS - 1) / kS;
      std::uint8_t c = 0;
      for (int y = y0; y < y1 && c < 2; ++y)
        for (int x = x0; x < x1; ++x) {
          const std::size_t p = static_cast<std::size_t>(y) * w + x;
          c = std::max({c, moved[ids_a[p]], moved[ids_b[p]]});
        }
      out32[cy * kS + cx] = c;
    }
  }
}

void marker_visibility(const std::vector<std::uint16_t>& ids,
                       const std::array<std::int64_t, data::kMarkers>& board_pixels, float* out) {
  std::array<std::int64_t, data::kMarkers> n{};
  for (std::uint16_t id : ids)
    if (const int k = scene::board_of(id); k >= 0) ++n[static_cast<std::size_t>(k)];
  for (std::size_t k = 0; k < n.size(); ++k)
    out[k] = board_pixels[k] > 0
                 ? std::min(1.0f, static_cast<float>(static_cast<double>(n[k]) /
                                                     static_cast<double>(board_pixels[k])))
                 : 0.0f;
}

EpisodeGenerator::EpisodeGenerator(const Scenario& job, const BackgroundRender& background)
    : job_(job),
      background_(background),
      renderer_(job.world.image_width, job.world.image_height),
      camera_(sim::World::camera(job.world)),
      variational_(job.variational) {}

void flow_target(const Scenario& job, flow::VariationalFlow& variational, const std::uint8_t* prev,
                 const std::uint8_t* next, std::vector<float>& u, std::vector<float>& v, float* mag,
                 float* dir) {
  constexpr std::size_t px = kS * kS;
  if (job.flow_method == FlowMethod::Farneback && !dir) {
    // The default path, unchanged: the files of the shipped scenarios keep their bytes.
    vision::farneback_magnitude(prev, next, kS, kS, job.farneback, job.flow_scale, mag);
    return;
  }
  flow::FlowField f;
  if (job.flow_method == FlowMethod::Farneback) {
    u.resize(px);
    v.resize(px);
    vision::farneback_flow(prev, next, kS, kS, job.farneback, u.data(), v.data());
    f.width = f.height = kS;
    f.u = u;
    f.v = v;
  } else {
    f = variational.estimate(prev, next, kS, kS);
  }
  const std::vector<float> m = flow::magnitude(f, job.flow_scale);
  std::copy(m.begin(), m.end(), mag);
  if (dir) {
    const std::vector<float> d = flow::direction(f);
    // A flow too small for its square to be a float has magnitude 0 but an angle; no
    // magnitude, no direction, so the pair stays consistent.
    for (std::size_t c = 0; c < px; ++c) dir[c] = mag[c] == 0.0f ? 0.0f : d[c];
  }
}

void EpisodeGenerator::run(const Episode& ep, data::Samples& out, StageTimes& times) {
  const int w = job_.world.image_width, h = job_.world.image_height;
  const std::size_t hpx = static_cast<std::size_t>(w) * h, px = kS * kS;
  out.resize(ep.count, w, h, true, job_.dataset.flow_true, job_.flow_direction);
  const auto index = static_cast<std::uint64_t>(ep.index);
  sim::World world(job_.world, derive_seed(job_.dataset.seed, "episode", {index}),
                   derive_seed(job_.dataset.motion_seed, "episode", {index}));
  sim::JointVector joints{}, command{};
  double t_frame = 0;
  for (std::int64_t k = 0; k <= ep.count; ++k) {
    const int cur = static_cast<int>(k & 1), prev = cur ^ 1;
    auto t0 = Clock::now();
    world.advance_to(job_.dataset.warmup_s + static_cast<double>(k) * job_.dataset.sample_period_s);
    // The previous frame's state belongs to sample k-1; keep it before overwriting.
    const sim::JointVector joints_prev = joints, command_prev = command;
    const double time_prev = t_frame;
    joints = world.joints_deg();
    command = world.command_deg();
    t_frame = world.time();
    scene_[cur] = world.scene();
    times.sim_s += since(t0);

    t0 = Clock::now();
    renderer_.render(scene_[cur], camera_, frame_[cur]);
    render::area_downsample(frame_[cur], kS, kS, small_[cur]);
    times.render_s += since(t0);
    if (k == 0) continue;

    const auto i = static_cast<std::size_t>(k - 1);
    t0 = Clock::now();
    flow_target(job_, variational_, small_[prev].data(), small_[cur].data(), flow_u_, flow_v_,
                &out.flow[i * px], job_.flow_direction ? &out.flow_direction[i * px] : nullptr);
    times.flow_s += since(t0);

    t0 = Clock::now();
    std::memcpy(&out.image[i * px], small_[prev].data(), px);
    std::memcpy(&out.image_hi[i * hpx], frame_[cur].gray.data(), hpx);
    std::copy(joints_prev.begin(), joints_prev.end(), &out.joints[i * data::kJoints]);
    std::copy(command_prev.begin(), command_prev.end(), &out.commands[i * data::kJoints]);
    out.time[i] = time_prev;
    out.episode[i] = static_cast<std::int32_t>(ep.index);
    marker_visibility(frame_[cur].ids, background_.board_pixels,
                      &out.marker_visible[i * data::kMarkers]);
    source_mask(frame_[prev].ids, frame_[cur].ids, w, h, moved_, &out.source[i * px]);
    if (job_.dataset.flow_true) {
      render::true_motion(frame_[prev], frame_[cur], scene_[prev], scene_[cur], camera_, motion_);
      render::motion_downsample(motion_, kS, kS, motion_small_);
      for (std::size_t c = 0; c < px; ++c) {
        out.flow_true[2 * (i * px + c)] = motion_small_.u[c];
        out.flow_true[2 * (i * px + c) + 1] = motion_small_.v[c];
      }
      std::memcpy(&out.flow_true_valid[i * px], motion_small_.valid.data(), px);
    }
    times.label_s += since(t0);
  }
  times.samples += ep.count;
}

}  // namespace efference::generate
