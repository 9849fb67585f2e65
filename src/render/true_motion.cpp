#include "render/true_motion.hpp"

#include <cmath>
#include <map>
#include <stdexcept>

namespace efference::render {
namespace {

// Rigid motion of one object from scene a to scene b (world coordinates).
struct Motion {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  // The pose did not change (an arm at rest): exactly zero motion, not a pose times its
  // inverse rounded to a few ulps.
  bool identity;
};

// Static objects are left out: they never move.
std::map<std::uint16_t, Motion> motions(const scene::Scene& a, const scene::Scene& b) {
  std::map<std::uint16_t, scene::Pose> pa, pb;
  auto collect = [](const scene::Scene& s, std::map<std::uint16_t, scene::Pose>& m) {
    for (const auto& x : s.boxes) m.emplace(x.id, x.pose);
    for (const auto& x : s.capsules) m.emplace(x.id, x.pose);
    for (const auto& x : s.boards) m.emplace(x.id, x.pose);
    for (const auto& x : s.spheres) {
      scene::Pose p;
      p.p = x.center;
      m.emplace(x.id, p);
    }
  };
  collect(a, pa);
  collect(b, pb);
  std::map<std::uint16_t, Motion> out;
  for (const auto& [id, p] : pa) {
    if (scene::source_of(id) == scene::Source::Static) continue;
    const auto it = pb.find(id);
    if (it == pb.end()) continue;  // gone in b: no motion, the pixels become invalid
    const scene::Pose& q = it->second;
    // x_b = Rq Rp^T (x_a - p_p) + p_q
    const bool same = q.R == p.R && q.p == p.p;
    const Eigen::Matrix3d R = q.R * p.R.transpose();
    out.emplace(id, Motion{R, q.p - R * p.p, same});
  }
  return out;
}

constexpr double kDepthTolerance = 0.015;

// Motion of every pixel of `from` into `to`; valid where the point is visible in `to`.
void forward(const Frame& from, const Frame& to, const std::map<std::uint16_t, Motion>& moving,
             const scene::Camera& camera, MotionField& out) {
  const int w = from.width, h = from.height;
  const Intrinsics in = intrinsics(camera, w, h);
  const Eigen::Matrix3d& Rc = camera.pose.R;
  const Eigen::Vector3d& pc = camera.pose.p;
  out.reset(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t p = static_cast<std::size_t>(y) * w + x;
      const std::uint16_t id = from.ids[p];
      if (id == scene::kIdNone || scene::source_of(id) == scene::Source::Static) {
        out.valid[p] = to.ids[p] == id;  // the sky and static objects stay on their pixel
        continue;
      }
      const auto it = moving.find(id);
      if (it == moving.end()) continue;  // gone from the other scene
      if (it->second.identity) {
        out.valid[p] = to.ids[p] == id && std::abs(to.inv_depth[p] - from.inv_depth[p]) <=
                                              kDepthTolerance * from.inv_depth[p];
        continue;
      }
      const double z = 1.0 / from.inv_depth[p];
      const double px = x + 0.5, py = y + 0.5;
      const Eigen::Vector3d cam((px - in.cx) / in.f * z, (py - in.cy) / in.f * z, z);
      const Eigen::Vector3d world = Rc * cam + pc;
      const Eigen::Vector3d moved = it->second.R * world + it->second.t;
      const Eigen::Vector3d c2 = Rc.transpose() * (moved - pc);
      if (!(c2.z() > 0)) continue;
      const double u2 = in.cx + in.f * c2.x() / c2.z(), v2 = in.cy + in.f * c2.y() / c2.z();
      const double qx = std::floor(u2), qy = std::floor(v2);
      if (qx < 0 || qy < 0 || qx >= w || qy >= h) continue;  // left the view
      const std::size_t q = static_cast<std::size_t>(qy) * w + static_cast<std::size_t>(qx);
      if (to.ids[q] != id || !(to.inv_depth[q] > 0)) continue;
      if (std::abs(1.0 / to.inv_depth[q] - c2.z()) > kDepthTolerance * c2.z()) continue;
      out.u[p] = static_cast<float>(u2 - px);
      out.v[p] = static_cast<float>(v2 - py);
      out.valid[p] = 1;
    }
}

}  // namespace

void true_motion(const Frame& a, const Frame& b, const scene::Scene& scene_a,
                 const scene::Scene& scene_b, const scene::Camera& camera, MotionField& out) {
  const std::size_t n = static_cast<std::size_t>(a.width) * a.height;
  if (a.width != b.width || a.height != b.height || a.ids.size() != n || b.ids.size() != n ||
      a.inv_depth.size() != n || b.inv_depth.size() != n)
    throw std::invalid_argument("true_motion: frames of different sizes or without depth");
  forward(a, b, motions(scene_a, scene_b), camera, out);
  // Disocclusion: where b shows a point that was not visible in a.
  MotionField back;
  forward(b, a, motions(scene_b, scene_a), camera, back);
  for (std::size_t p = 0; p < n; ++p)
    if (!back.valid[p]) {
      out.valid[p] = 0;
      out.u[p] = out.v[p] = 0.0f;
    }
}

}  // namespace efference::render
