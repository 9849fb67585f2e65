#pragma once
// Triangle scan conversion shared by the renderer's primitive loops: camera-space
// triangles are clipped at the near plane, projected, and every pixel whose centre lies
// inside (top-left rule on exact ties) and passes the 1/z depth test is handed to a shader
// with perspective-correct barycentrics. Doubles throughout: the cost is in the fill, not
// in the arithmetic, and doubles keep thin slivers from cracking.
#include <cstdint>

namespace efference::render::detail {

inline constexpr double kNearPlane = 0.01;  // metres in front of the camera

// A camera-space vertex (OpenCV frame: z forward) with three attributes to interpolate.
struct CamVertex {
  double x, y, z;
  double a[3];
};

struct Target {
  int width, height;
  double f, cx, cy;
  float* depth;        // 1/z per pixel, 0 = empty
  std::uint8_t* gray;  // height x width
  std::uint16_t* ids;  // height x width
};

// Interpolated attributes at one pixel (or sub-sample) of a triangle.
struct Fragment {
  int x, y;
  double a[3];
};

// Per-triangle setup handed to shaders that need attributes at sub-pixel positions.
class Triangle {
 public:
  // Screen vertices (pixel units), 1/z and attributes.
  Triangle(const double sx[3], const double sy[3], const double iz[3], const double a[3][3]);
  bool empty() const { return area_ == 0.0; }
  // Perspective-correct attributes at screen point (px, py); may lie outside the triangle.
  void attributes_at(double px, double py, double out[3]) const;
  double inv_z_at(double px, double py) const;
  // Covered pixel bounds and inside test for pixel centres.
  void bounds(int width, int height, int& x0, int& x1, int& y0, int& y1) const;
  bool covers(double px, double py) const;
  // Edge values at a point, their slopes per pixel in x and y, and the depth and
  // attributes from edge values (for incremental scanning).
  void edges_at(double px, double py, double e[3]) const;
  void slopes(double ax[3], double ay[3]) const;
  double inv_z(const double e[3]) const;
  void attributes(const double e[3], double out[3]) const;

 private:
  double edge(int k, double px, double py) const;
  double sx_[3], sy_[3], iz_[3], a_[3][3];
  double area_;
};

// Flat or Gouraud-shaded triangle: attribute 0 is the gray level in [0, 1].
void draw_shaded(const Target& t, const CamVertex tri[3], std::uint16_t id);

// Board triangle: attributes 0 and 1 are the board's (s, t) texture coordinates in [0, 1],
// `texture` is kTagCells x kTagCells, `tag_lo/hi` the (s, t) range the tag occupies (white
// outside), `shade` the Lambert factor of the board face. 2x2 sub-samples per pixel.
void draw_board(const Target& t, const CamVertex tri[3], std::uint16_t id,
                const std::uint8_t* texture, double tag_lo, double tag_hi, double shade);

}  // namespace efference::render::detail
