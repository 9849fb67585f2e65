#include <algorithm>
#include <cassert>
#include <cstdint>
#include <stdexcept>

#include "render/renderer.hpp"
#include "render/true_motion.hpp"

namespace efference::render {
namespace {

// Exact box-filter footprints in integer units: along an axis of n input pixels reduced to
// m, input pixel i spans [i*m, (i+1)*m) and output pixel o spans [o*n, (o+1)*n), so every
// overlap is an integer and the weights of one output pixel sum to exactly n.
struct Span {
  int first;
  std::vector<std::int64_t> w;
};

std::vector<Span> footprints(int n, int m) {
  std::vector<Span> out(m);
  for (int o = 0; o < m; ++o) {
    const std::int64_t lo = static_cast<std::int64_t>(o) * n, hi = lo + n;
    const int first = static_cast<int>(lo / m);
    const int last = static_cast<int>((hi - 1) / m);
    out[o].first = first;
    for (int i = first; i <= last; ++i) {
      const std::int64_t a = std::max<std::int64_t>(lo, static_cast<std::int64_t>(i) * m);
      const std::int64_t b = std::min<std::int64_t>(hi, static_cast<std::int64_t>(i + 1) * m);
      out[o].w.push_back(b - a);
    }
  }
  return out;
}

void check_sizes(const Frame& in, int w, int h, const char* who) {
  if (w < 1 || h < 1 || w > in.width || h > in.height)
    throw std::invalid_argument(std::string(who) + ": output " + std::to_string(w) + "x" +
                                std::to_string(h) + " must be within 1x1 and the input " +
                                std::to_string(in.width) + "x" + std::to_string(in.height));
}

}  // namespace

void area_downsample(const Frame& in, int w, int h, std::vector<std::uint8_t>& out) {
  check_sizes(in, w, h, "area_downsample");
  assert(in.gray.size() == static_cast<std::size_t>(in.width) * in.height);
  const auto fx = footprints(in.width, w), fy = footprints(in.height, h);
  const std::int64_t denom = static_cast<std::int64_t>(in.width) * in.height;
  out.resize(static_cast<std::size_t>(w) * h);
  for (int oy = 0; oy < h; ++oy) {
    for (int ox = 0; ox < w; ++ox) {
      std::int64_t sum = 0;
      for (std::size_t j = 0; j < fy[oy].w.size(); ++j) {
        const std::uint8_t* row =
            in.gray.data() + static_cast<std::size_t>(fy[oy].first + j) * in.width;
        std::int64_t rs = 0;
        for (std::size_t i = 0; i < fx[ox].w.size(); ++i) rs += fx[ox].w[i] * row[fx[ox].first + i];
        sum += rs * fy[oy].w[j];
      }
      // Round half up, exactly.
      out[static_cast<std::size_t>(oy) * w + ox] =
          static_cast<std::uint8_t>((2 * sum + denom) / (2 * denom));
    }
  }
}

void source_downsample(const Frame& in, int w, int h, std::vector<std::uint8_t>& out) {
  check_sizes(in, w, h, "source_downsample");
  assert(in.ids.size() == static_cast<std::size_t>(in.width) * in.height);
  const auto fx = footprints(in.width, w), fy = footprints(in.height, h);
  out.resize(static_cast<std::size_t>(w) * h);
  for (int oy = 0; oy < h; ++oy) {
    for (int ox = 0; ox < w; ++ox) {
      std::int64_t area[3] = {0, 0, 0};
      for (std::size_t j = 0; j < fy[oy].w.size(); ++j) {
        const std::uint16_t* row =
            in.ids.data() + static_cast<std::size_t>(fy[oy].first + j) * in.width;
        for (std::size_t i = 0; i < fx[ox].w.size(); ++i)
          area[static_cast<int>(scene::source_of(row[fx[ox].first + i]))] +=
              fx[ox].w[i] * fy[oy].w[j];
      }
      int best = 2;
      for (int c = 1; c >= 0; --c)
        if (area[c] > area[best]) best = c;
      out[static_cast<std::size_t>(oy) * w + ox] = static_cast<std::uint8_t>(best);
    }
  }
}

void motion_downsample(const MotionField& in, int w, int h, MotionField& out) {
  if (w < 1 || h < 1 || w > in.width || h > in.height)
    throw std::invalid_argument("motion_downsample: output " + std::to_string(w) + "x" +
                                std::to_string(h) + " must be within 1x1 and the input " +
                                std::to_string(in.width) + "x" + std::to_string(in.height));
  const auto fx = footprints(in.width, w), fy = footprints(in.height, h);
  const std::int64_t cell_area = static_cast<std::int64_t>(in.width) * in.height;
  const double su = static_cast<double>(w) / in.width, sv = static_cast<double>(h) / in.height;
  out.reset(w, h);
  for (int oy = 0; oy < h; ++oy)
    for (int ox = 0; ox < w; ++ox) {
      double u = 0, v = 0;
      std::int64_t area = 0;  // of the valid pixels, in footprint units
      for (std::size_t j = 0; j < fy[oy].w.size(); ++j)
        for (std::size_t i = 0; i < fx[ox].w.size(); ++i) {
          const std::size_t p =
              static_cast<std::size_t>(fy[oy].first + j) * in.width + fx[ox].first + i;
          if (!in.valid[p]) continue;
          const std::int64_t wt = fx[ox].w[i] * fy[oy].w[j];
          area += wt;
          u += static_cast<double>(wt) * in.u[p];
          v += static_cast<double>(wt) * in.v[p];
        }
      if (2 * area < cell_area) continue;
      const std::size_t c = static_cast<std::size_t>(oy) * w + ox;
      out.u[c] = static_cast<float>(u / static_cast<double>(area) * su);
      out.v[c] = static_cast<float>(v / static_cast<double>(area) * sv);
      out.valid[c] = 1;
    }
}

std::array<float, scene::kNumBoards> marker_visible_fraction(const Frame& frame,
                                                             const Frame& background) {
  if (frame.width != background.width || frame.height != background.height ||
      frame.ids.size() != background.ids.size())
    throw std::invalid_argument("marker_visible_fraction: frame and background sizes differ");
  std::array<std::int64_t, scene::kNumBoards> now{}, bg{};
  for (std::size_t i = 0; i < frame.ids.size(); ++i) {
    const int a = scene::board_of(frame.ids[i]);
    if (a >= 0) ++now[a];
    const int b = scene::board_of(background.ids[i]);
    if (b >= 0) ++bg[b];
  }
  std::array<float, scene::kNumBoards> out{};
  for (int k = 0; k < scene::kNumBoards; ++k)
    out[k] = bg[k] ? static_cast<float>(static_cast<double>(std::min(now[k], bg[k])) / bg[k]) : 0.f;
  return out;
}

}  // namespace efference::render
