#include "render/raster.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <utility>

#include "render/renderer.hpp"

namespace efference::render::detail {

Triangle::Triangle(const double sx[3], const double sy[3], const double iz[3],
                   const double a[3][3]) {
  for (int k = 0; k < 3; ++k) {
    sx_[k] = sx[k];
    sy_[k] = sy[k];
    iz_[k] = iz[k];
    for (int j = 0; j < 3; ++j) a_[k][j] = a[k][j];
  }
  area_ = (sx_[1] - sx_[0]) * (sy_[2] - sy_[0]) - (sy_[1] - sy_[0]) * (sx_[2] - sx_[0]);
  if (area_ < 0.0) {  // one winding for all, so the tie rule below is consistent
    std::swap(sx_[1], sx_[2]);
    std::swap(sy_[1], sy_[2]);
    std::swap(iz_[1], iz_[2]);
    for (int j = 0; j < 3; ++j) std::swap(a_[1][j], a_[2][j]);
    area_ = -area_;
  }
}

// Edge k is opposite vertex k: from vertex k+1 to vertex k+2. It is always evaluated from
// its lexicographically smaller end point, so the neighbour sharing the edge (which runs
// it the other way) computes exactly the negated value: no pixel on a shared edge is
// dropped by both triangles or drawn by both.
double Triangle::edge(int k, double px, double py) const {
  int i = (k + 1) % 3, j = (k + 2) % 3;
  const bool flip = sx_[i] > sx_[j] || (sx_[i] == sx_[j] && sy_[i] > sy_[j]);
  if (flip) std::swap(i, j);
  const double e = (sx_[j] - sx_[i]) * (py - sy_[i]) - (sy_[j] - sy_[i]) * (px - sx_[i]);
  return flip ? -e : e;
}

bool Triangle::covers(double px, double py) const {
  for (int k = 0; k < 3; ++k) {
    const double e = edge(k, px, py);
    if (e > 0.0) continue;
    if (e < 0.0) return false;
    // Exactly on the edge: a shared edge runs the other way in the neighbour, so this
    // antisymmetric rule gives the pixel to exactly one of the two triangles.
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    const double dx = sx_[j] - sx_[i], dy = sy_[j] - sy_[i];
    if (!(dy > 0.0 || (dy == 0.0 && dx < 0.0))) return false;
  }
  return true;
}

void Triangle::bounds(int width, int height, int& x0, int& x1, int& y0, int& y1) const {
  const double minx = std::min({sx_[0], sx_[1], sx_[2]});
  const double maxx = std::max({sx_[0], sx_[1], sx_[2]});
  const double miny = std::min({sy_[0], sy_[1], sy_[2]});
  const double maxy = std::max({sy_[0], sy_[1], sy_[2]});
  // Pixel i has its centre at i + 0.5.
  x0 = std::max(0, static_cast<int>(std::ceil(std::max(minx - 0.5, -1.0))));
  x1 = std::min(width - 1, static_cast<int>(std::floor(std::min(maxx - 0.5, 1e9))));
  y0 = std::max(0, static_cast<int>(std::ceil(std::max(miny - 0.5, -1.0))));
  y1 = std::min(height - 1, static_cast<int>(std::floor(std::min(maxy - 0.5, 1e9))));
}

void Triangle::slopes(double ax[3], double ay[3]) const {
  for (int k = 0; k < 3; ++k) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    ax[k] = -(sy_[j] - sy_[i]);
    ay[k] = sx_[j] - sx_[i];
  }
}

void Triangle::edges_at(double px, double py, double e[3]) const {
  for (int k = 0; k < 3; ++k) e[k] = edge(k, px, py);
}

double Triangle::inv_z(const double e[3]) const {
  return (e[0] * iz_[0] + e[1] * iz_[1] + e[2] * iz_[2]) / area_;
}

void Triangle::attributes(const double e[3], double out[3]) const {
  const double w0 = e[0] * iz_[0], w1 = e[1] * iz_[1], w2 = e[2] * iz_[2];
  const double inv = 1.0 / (w0 + w1 + w2);
  for (int j = 0; j < 3; ++j) out[j] = (w0 * a_[0][j] + w1 * a_[1][j] + w2 * a_[2][j]) * inv;
}

double Triangle::inv_z_at(double px, double py) const {
  double s = 0.0;
  for (int k = 0; k < 3; ++k) s += edge(k, px, py) * iz_[k];
  return s / area_;
}

void Triangle::attributes_at(double px, double py, double out[3]) const {
  double w[3], iz = 0.0;
  for (int k = 0; k < 3; ++k) {
    w[k] = edge(k, px, py) / area_ * iz_[k];
    iz += w[k];
  }
  for (int j = 0; j < 3; ++j) {
    double s = 0.0;
    for (int k = 0; k < 3; ++k) s += w[k] * a_[k][j];
    out[j] = s / iz;
  }
}

namespace {

// Sutherland-Hodgman against z = near: a triangle becomes 0, 3 or 4 vertices.
int clip_near(const CamVertex in[3], CamVertex out[4]) {
  int n = 0;
  for (int k = 0; k < 3; ++k) {
    const CamVertex& p = in[k];
    const CamVertex& q = in[(k + 1) % 3];
    const bool pin = p.z >= kNearPlane, qin = q.z >= kNearPlane;
    if (pin) out[n++] = p;
    if (pin != qin) {
      const double t = (kNearPlane - p.z) / (q.z - p.z);
      CamVertex c;
      c.x = p.x + t * (q.x - p.x);
      c.y = p.y + t * (q.y - p.y);
      c.z = kNearPlane;
      for (int j = 0; j < 3; ++j) c.a[j] = p.a[j] + t * (q.a[j] - p.a[j]);
      out[n++] = c;
    }
  }
  return n;
}

// Clips, projects and fans the polygon into screen triangles; calls fn(Triangle).
template <class Fn>
void for_each_screen_triangle(const Target& t, const CamVertex tri[3], Fn&& fn) {
  CamVertex poly[4];
  const int n = clip_near(tri, poly);
  if (n < 3) return;
  double sx[4], sy[4], iz[4], a[4][3];
  for (int k = 0; k < n; ++k) {
    iz[k] = 1.0 / poly[k].z;
    sx[k] = t.cx + t.f * poly[k].x * iz[k];
    sy[k] = t.cy + t.f * poly[k].y * iz[k];
    for (int j = 0; j < 3; ++j) a[k][j] = poly[k].a[j];
  }
  for (int k = 1; k + 1 < n; ++k) {
    const int idx[3] = {0, k, k + 1};
    double tx[3], ty[3], tz[3], ta[3][3];
    for (int m = 0; m < 3; ++m) {
      tx[m] = sx[idx[m]];
      ty[m] = sy[idx[m]];
      tz[m] = iz[idx[m]];
      for (int j = 0; j < 3; ++j) ta[m][j] = a[idx[m]][j];
    }
    const Triangle s(tx, ty, tz, ta);
    if (!s.empty()) fn(s);
  }
}

inline std::uint8_t to_byte(double v) {
  v = std::clamp(v, 0.0, 1.0);
  // v is in [0, 1], where truncating v * 255 + 0.5 rounds half up; lround could differ at
  // the last bit and change the rendered bytes.
  return static_cast<std::uint8_t>(v * 255.0 + 0.5);  // NOLINT(bugprone-incorrect-roundings)
}

}  // namespace

namespace {

// Scans the rows of a screen triangle. For each row the covered pixel range is solved from
// the three edge equations; only the three pixels at either end of that range are tested
// exactly (covers()); interior pixels lie at least half a pixel inside every edge. fn gets the
// pixel, its edge values and the edges' x and y slopes.
template <class Fn>
void scan(const Target& t, const Triangle& s, Fn&& fn) {
  int x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  s.bounds(t.width, t.height, x0, x1, y0, y1);
  double ax[3], ay[3];
  s.slopes(ax, ay);
  for (int y = y0; y <= y1; ++y) {
    const double py = y + 0.5;
    double lo = x0 + 0.5, hi = x1 + 0.5;
    bool empty = false, tie = false;
    double e_at_lo[3];
    s.edges_at(0.0, py, e_at_lo);  // at px = 0: E(px) = e + ax * px
    for (int k = 0; k < 3; ++k) {
      if (ax[k] > 0)
        lo = std::max(lo, -e_at_lo[k] / ax[k]);
      else if (ax[k] < 0)
        hi = std::min(hi, -e_at_lo[k] / ax[k]);
      else if (e_at_lo[k] < 0)
        empty = true;
      else if (e_at_lo[k] == 0)
        tie = true;  // a horizontal edge through the pixel centres: test every pixel
    }
    if (empty || lo > hi + 1.0) continue;
    const int xa = std::max(x0, static_cast<int>(std::floor(lo - 0.5)) - 1);
    const int xb = std::min(x1, static_cast<int>(std::ceil(hi - 0.5)) + 1);
    double e[3];
    s.edges_at(xa + 0.5, py, e);
    for (int x = xa; x <= xb; ++x, e[0] += ax[0], e[1] += ax[1], e[2] += ax[2]) {
      // Centres from xa + 3 on lie at least half a pixel inside the solved range.
      if ((tie || x <= xa + 2 || x >= xb - 2) && !s.covers(x + 0.5, py)) continue;
      fn(x, y, e, ax, ay);
    }
  }
}

}  // namespace

void draw_shaded(const Target& t, const CamVertex tri[3], std::uint16_t id) {
  for_each_screen_triangle(t, tri, [&](const Triangle& s) {
    scan(t, s, [&](int x, int y, const double* e, const double*, const double*) {
      const std::size_t i = static_cast<std::size_t>(y) * t.width + x;
      const float iz = static_cast<float>(s.inv_z(e));
      if (!(iz > t.depth[i])) return;
      double a[3];
      s.attributes(e, a);
      t.depth[i] = iz;
      t.gray[i] = to_byte(a[0]);
      t.ids[i] = id;
    });
  });
}

void draw_board(const Target& t, const CamVertex tri[3], std::uint16_t id,
                const std::uint8_t* texture, double tag_lo, double tag_hi, double shade) {
  const double tag_span = tag_hi - tag_lo;
  auto texel = [&](double s, double u) -> double {
    if (s < tag_lo || s >= tag_hi || u < tag_lo || u >= tag_hi) return 1.0;
    const int cx =
        std::clamp(static_cast<int>((s - tag_lo) / tag_span * kTagCells), 0, kTagCells - 1);
    const int cy =
        std::clamp(static_cast<int>((u - tag_lo) / tag_span * kTagCells), 0, kTagCells - 1);
    return texture[cy * kTagCells + cx] * (1.0 / 255.0);
  };
  for_each_screen_triangle(t, tri, [&](const Triangle& s) {
    scan(t, s, [&](int x, int y, const double* e, const double* ax, const double* ay) {
      const std::size_t i = static_cast<std::size_t>(y) * t.width + x;
      const float iz = static_cast<float>(s.inv_z(e));
      if (!(iz > t.depth[i])) return;
      // 2x2 ordered sub-samples smooth the cell edges, which AprilTag's edge refinement
      // likes; sub-samples just outside the triangle extrapolate the same board plane.
      double sum = 0.0;
      for (int sy = 0; sy < 2; ++sy)
        for (int sx = 0; sx < 2; ++sx) {
          const double dx = -0.25 + 0.5 * sx, dy = -0.25 + 0.5 * sy;
          const double es[3] = {e[0] + ax[0] * dx + ay[0] * dy, e[1] + ax[1] * dx + ay[1] * dy,
                                e[2] + ax[2] * dx + ay[2] * dy};
          double a[3];
          s.attributes(es, a);
          sum += texel(a[0], a[1]);
        }
      t.depth[i] = iz;
      t.gray[i] = to_byte(0.25 * sum * shade);
      t.ids[i] = id;
    });
  });
}

}  // namespace efference::render::detail
