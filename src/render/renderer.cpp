#include "render/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "render/raster.hpp"

namespace efference::render {
namespace {

using detail::CamVertex;
using Eigen::Matrix3d;
using Eigen::Vector3d;

// Unit capsule template: vertices on a unit sphere split at the equator into two caps that
// the capsule's half length pushes apart along z (a sphere is the capsule with half length
// 0; its degenerate band triangles have zero area and are culled). Triangles are wound so
// that their normals point outward.
struct RoundMesh {
  std::vector<Vector3d> dir;  // unit normal of each vertex
  std::vector<double> cap;    // +1 top cap, -1 bottom cap
  std::vector<std::array<int, 3>> tris;
};

constexpr int kAround = 16;  // segments around the axis
constexpr int kRings = 4;    // latitude bands per cap (pole excluded)

const RoundMesh& round_mesh() {
  static const RoundMesh mesh = [] {
    RoundMesh m;
    // Rings from the top pole down: top pole, kRings rings of the top cap (the last one on
    // the equator), kRings rings of the bottom cap (the first on the equator), bottom pole.
    auto add = [&](const Vector3d& d, double c) {
      m.dir.push_back(d);
      m.cap.push_back(c);
      return static_cast<int>(m.dir.size()) - 1;
    };
    const int top = add(Vector3d(0, 0, 1), 1.0);
    std::vector<std::vector<int>> rings;
    for (int half = 0; half < 2; ++half) {
      for (int r = 0; r < kRings; ++r) {
        const int k = half == 0 ? r + 1 : kRings - r;  // 1..kRings, then kRings..1
        const double elev = M_PI / 2 * (1.0 - static_cast<double>(k) / kRings);
        const double z = (half == 0 ? 1.0 : -1.0) * std::sin(elev), rho = std::cos(elev);
        std::vector<int> ring;
        for (int i = 0; i < kAround; ++i) {
          const double phi = 2 * M_PI * i / kAround;
          ring.push_back(
              add(Vector3d(rho * std::cos(phi), rho * std::sin(phi), z), half == 0 ? 1.0 : -1.0));
        }
        rings.push_back(ring);
      }
    }
    const int bottom = add(Vector3d(0, 0, -1), -1.0);
    auto tri = [&](int a, int b, int c) {
      // Orient outward, judged on the capsule with half length 1 (convex, origin inside).
      auto pos = [&](int v) { return Vector3d(m.dir[v] + Vector3d(0, 0, m.cap[v])); };
      const Vector3d n = (pos(b) - pos(a)).cross(pos(c) - pos(a));
      if (n.dot(pos(a) + pos(b) + pos(c)) < 0) std::swap(b, c);
      m.tris.push_back({a, b, c});
    };
    for (int i = 0; i < kAround; ++i) {
      const int j = (i + 1) % kAround;
      tri(top, rings.front()[i], rings.front()[j]);
      tri(bottom, rings.back()[j], rings.back()[i]);
      for (std::size_t r = 0; r + 1 < rings.size(); ++r) {
        tri(rings[r][i], rings[r + 1][i], rings[r + 1][j]);
        tri(rings[r][i], rings[r + 1][j], rings[r][j]);
      }
    }
    return m;
  }();
  return mesh;
}

struct View {
  Matrix3d Rt;  // world -> camera rotation
  Vector3d t;   // camera position (world)
  Vector3d light;
  double ambient;
  CamVertex to_cam(const Vector3d& p) const {
    const Vector3d c = Rt * (p - t);
    return CamVertex{c.x(), c.y(), c.z(), {0, 0, 0}};
  }
  double lambert(const Vector3d& n_world) const {
    return ambient + (1.0 - ambient) * std::max(0.0, n_world.dot(light));
  }
};

void draw_box(const detail::Target& tg, const View& v, const scene::Box& b) {
  const Vector3d& h = b.half_extents;
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign = -1; sign <= 1; sign += 2) {
      const Vector3d n_local = Vector3d::Unit(axis) * sign;
      const Vector3d n = b.pose.R * n_local;
      const Vector3d centre = b.pose.p + b.pose.R * (n_local.cwiseProduct(h));
      if (n.dot(v.t - centre) <= 0) continue;  // back face
      const int u = (axis + 1) % 3, w = (axis + 2) % 3;
      Vector3d corner[4];
      const double su[4] = {-1, 1, 1, -1}, sw[4] = {-1, -1, 1, 1};
      for (int k = 0; k < 4; ++k) {
        Vector3d l = n_local.cwiseProduct(h);
        l[u] = su[k] * h[u];
        l[w] = sw[k] * h[w];
        corner[k] = b.pose.p + b.pose.R * l;
      }
      const double g = b.gray * v.lambert(n);
      CamVertex q[4];
      for (int k = 0; k < 4; ++k) {
        q[k] = v.to_cam(corner[k]);
        q[k].a[0] = g;
      }
      const CamVertex t0[3] = {q[0], q[1], q[2]}, t1[3] = {q[0], q[2], q[3]};
      detail::draw_shaded(tg, t0, b.id);
      detail::draw_shaded(tg, t1, b.id);
    }
  }
}

void draw_round(const detail::Target& tg, const View& v, const scene::Pose& pose, double radius,
                double half_length, float gray, std::uint16_t id, std::vector<double>& scratch) {
  const RoundMesh& m = round_mesh();
  // Camera-space position and shaded gray per vertex: 4 doubles each.
  scratch.resize(m.dir.size() * 4);
  for (std::size_t i = 0; i < m.dir.size(); ++i) {
    const Vector3d local = radius * m.dir[i] + Vector3d(0, 0, m.cap[i] * half_length);
    const Vector3d c = v.Rt * (pose.p + pose.R * local - v.t);
    scratch[4 * i + 0] = c.x();
    scratch[4 * i + 1] = c.y();
    scratch[4 * i + 2] = c.z();
    scratch[4 * i + 3] = gray * v.lambert(pose.R * m.dir[i]);
  }
  for (const auto& t : m.tris) {
    CamVertex tri[3];
    for (int k = 0; k < 3; ++k) {
      const double* s = &scratch[4 * t[k]];
      tri[k] = CamVertex{s[0], s[1], s[2], {s[3], 0, 0}};
    }
    const Vector3d p0(tri[0].x, tri[0].y, tri[0].z);
    const Vector3d e1 = Vector3d(tri[1].x, tri[1].y, tri[1].z) - p0;
    const Vector3d e2 = Vector3d(tri[2].x, tri[2].y, tri[2].z) - p0;
    if (e1.cross(e2).dot(p0) >= 0) continue;  // back face or degenerate
    detail::draw_shaded(tg, tri, id);
  }
}

void draw_board_quad(const detail::Target& tg, const View& v, const scene::MarkerBoard& b,
                     const std::vector<std::uint8_t>& tex) {
  const Vector3d n = b.pose.R.col(2);
  const bool front = n.dot(v.t - b.pose.p) > 0;
  const double h = 0.5 * b.size;
  // Corners in (s, t) texture order: s left->right along local x, t top->bottom along -y.
  const double st[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  CamVertex q[4];
  for (int k = 0; k < 4; ++k) {
    const Vector3d l((st[k][0] - 0.5) * 2 * h, (0.5 - st[k][1]) * 2 * h, 0);
    q[k] = v.to_cam(b.pose.p + b.pose.R * l);
    q[k].a[0] = front ? st[k][0] : 0.5;
    q[k].a[1] = st[k][1];
  }
  const CamVertex t0[3] = {q[0], q[1], q[2]}, t1[3] = {q[0], q[2], q[3]};
  if (front) {
    const double lo = 0.5 * (1.0 - b.tag_fraction), hi = 1.0 - lo;
    const double shade = v.lambert(n);
    detail::draw_board(tg, t0, b.id, tex.data(), lo, hi, shade);
    detail::draw_board(tg, t1, b.id, tex.data(), lo, hi, shade);
  } else {
    const double g = 0.5 * v.lambert(-n);
    for (auto& c : q) c.a[0] = g;
    const CamVertex b0[3] = {q[0], q[1], q[2]}, b1[3] = {q[0], q[2], q[3]};
    detail::draw_shaded(tg, b0, b.id);
    detail::draw_shaded(tg, b1, b.id);
  }
}

bool same(const scene::Pose& a, const scene::Pose& b) { return a.R == b.R && a.p == b.p; }
bool same(const scene::Box& a, const scene::Box& b) {
  return same(a.pose, b.pose) && a.half_extents == b.half_extents && a.gray == b.gray &&
         a.id == b.id;
}
bool same(const scene::MarkerBoard& a, const scene::MarkerBoard& b) {
  return same(a.pose, b.pose) && a.size == b.size && a.tag_fraction == b.tag_fraction &&
         a.tag_id == b.tag_id && a.id == b.id;
}
bool same(const scene::Camera& a, const scene::Camera& b) {
  return same(a.pose, b.pose) && a.fov_y_deg == b.fov_y_deg && a.light_dir == b.light_dir &&
         a.ambient == b.ambient;
}
template <class T>
bool same(const std::vector<T>& a, const std::vector<T>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!same(a[i], b[i])) return false;
  return true;
}

}  // namespace

Intrinsics intrinsics(const scene::Camera& camera, int width, int height) {
  const double f = 0.5 * height / std::tan(0.5 * camera.fov_y_deg * M_PI / 180.0);
  return Intrinsics{f, 0.5 * width, 0.5 * height};
}

Renderer::Renderer(int width, int height) : width_(width), height_(height) {
  if (width < 1 || height < 1 || width > 8192 || height > 8192)
    throw std::invalid_argument("Renderer: image size " + std::to_string(width) + "x" +
                                std::to_string(height) + " outside 1..8192");
  depth_.resize(static_cast<std::size_t>(width) * height);
}

int Renderer::width() const { return width_; }
int Renderer::height() const { return height_; }

const std::vector<std::uint8_t>& Renderer::tag_texture(int tag_id) {
  auto it = tags_.find(tag_id);
  if (it == tags_.end()) it = tags_.emplace(tag_id, tag36h11_image(tag_id)).first;
  return it->second;
}

void Renderer::render(const scene::Scene& scene, const scene::Camera& camera, Frame& out) {
  const std::size_t n = static_cast<std::size_t>(width_) * height_;
  out.width = width_;
  out.height = height_;
  out.gray.resize(n);
  out.ids.resize(n);

  const Intrinsics in = intrinsics(camera, width_, height_);
  const detail::Target tg{width_,        height_,         in.f,          in.cx, in.cy,
                          depth_.data(), out.gray.data(), out.ids.data()};
  View v{camera.pose.R.transpose(), camera.pose.p, camera.light_dir.normalized(), camera.ambient};

  static_boxes_.clear();
  for (const auto& b : scene.boxes)
    if (scene::source_of(b.id) == scene::Source::Static) static_boxes_.push_back(b);
  if (cache_valid_ && same(cache_camera_, camera) && same(cache_boxes_, static_boxes_) &&
      same(cache_boards_, scene.boards)) {
    std::copy(cache_gray_.begin(), cache_gray_.end(), out.gray.begin());
    std::copy(cache_ids_.begin(), cache_ids_.end(), out.ids.begin());
    std::copy(cache_depth_.begin(), cache_depth_.end(), depth_.begin());
  } else {
    std::fill(out.gray.begin(), out.gray.end(), kSkyGray);
    std::fill(out.ids.begin(), out.ids.end(), scene::kIdNone);
    std::fill(depth_.begin(), depth_.end(), 0.f);
    for (const auto& b : static_boxes_) draw_box(tg, v, b);
    for (const auto& b : scene.boards) draw_board_quad(tg, v, b, tag_texture(b.tag_id));
    cache_valid_ = true;
    cache_boxes_ = static_boxes_;
    cache_boards_ = scene.boards;
    cache_camera_ = camera;
    cache_gray_ = out.gray;
    cache_ids_ = out.ids;
    cache_depth_ = depth_;
  }
  for (const auto& b : scene.boxes)
    if (scene::source_of(b.id) != scene::Source::Static) draw_box(tg, v, b);

  for (const auto& c : scene.capsules)
    draw_round(tg, v, c.pose, c.radius, c.half_length, c.gray, c.id, scratch_);
  for (const auto& s : scene.spheres) {
    scene::Pose p;
    p.p = s.center;
    draw_round(tg, v, p, s.radius, 0.0, s.gray, s.id, scratch_);
  }
  out.inv_depth.assign(depth_.begin(), depth_.end());
}

}  // namespace efference::render
