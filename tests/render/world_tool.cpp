// Not a test: a tool for the world module's own checks. Writes preview PNGs, measures the
// hand-in-view and marker-occlusion shares over babbling frames, and times sim and render.
//   world_tool preview DIR
//   world_tool stats FRAMES [DS1|DS3]
//   world_tool detect FRAMES [DS1|DS3]
//   world_tool bench SAMPLES [DS1|DS3]
//   world_tool boards 1                          board pixels, sizes, heights, margins
//   world_tool handpos FRAMES                    the palm's world position per frame
//   world_tool aim FRAMES DS1 LX LY LZ FOV       hand in view for another camera aim
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "markers/detector.hpp"
#include "render/renderer.hpp"
#include "sim/world.hpp"

using namespace efference;

static void save(const std::string& path, const render::Frame& f) {
  cv::Mat m(f.height, f.width, CV_8UC1, const_cast<std::uint8_t*>(f.gray.data()));
  cv::imwrite(path, m);
}

int main(int argc, char** argv) {
  if (argc < 3) return 2;
  const std::string mode = argv[1];
  sim::WorldConfig cfg;
  if (argc > 3 && std::string(argv[3]) == "DS3") {
    cfg.scenario = sim::Scenario::DS3;
    cfg.ball_period_s = 1.0;
    cfg.max_balls = 30;
  }
  render::Renderer r(cfg.image_width, cfg.image_height);
  const auto cam = sim::World::camera(cfg);
  render::Frame bg, f;
  r.render(sim::World::background_scene(cfg), cam, bg);
  markers::MarkerDetector det;
  if (mode == "preview") {
    const std::string dir = argv[2];
    save(dir + "/background.png", bg);
    std::printf("background detects %d\n",
                det.count(bg.gray.data(), bg.width, bg.height, bg.width));
    sim::WorldConfig c3 = cfg;
    c3.scenario = sim::Scenario::DS3;
    c3.ball_period_s = 1.0;
    c3.max_balls = 30;
    sim::World w(cfg, 7), w3(c3, 7);
    for (int i = 0; i < 12; ++i) {
      const double t = 0.2 + 2.0 * i;
      w.advance_to(t);
      r.render(w.scene(), cam, f);
      save(dir + "/babble_" + std::to_string(i) + ".png", f);
      const auto vis = render::marker_visible_fraction(f, bg);
      std::printf("t=%.1f detect %d vis", t, det.count(f.gray.data(), f.width, f.height, f.width));
      for (float v : vis) std::printf(" %.2f", v);
      std::printf("\n");
    }
    w3.advance_to(25.0);
    r.render(w3.scene(), cam, f);
    save(dir + "/ds3_25s.png", f);
    render::Renderer small(160, 120);
    small.render(sim::World::background_scene(cfg), cam, f);
    save(dir + "/background_160.png", f);
    return 0;
  }
  if (mode == "boards") {
    // boards: each board's centre pixel, black-square width (px), depth and lowest edge (m).
    const auto in = render::intrinsics(cam, cfg.image_width, cfg.image_height);
    const auto dets = det.detect(bg.gray.data(), bg.width, bg.height, bg.width);
    for (const auto& b : sim::World::background_scene(cfg).boards) {
      const Eigen::Matrix3d Rt = cam.pose.R.transpose();
      auto px = [&](const Eigen::Vector3d& w) {
        const Eigen::Vector3d c = Rt * (w - cam.pose.p);
        return Eigen::Vector2d(in.cx + in.f * c.x() / c.z(), in.cy + in.f * c.y() / c.z());
      };
      const double h = 0.4 * b.size;  // black square half side
      const Eigen::Vector3d x = b.pose.R.col(0), y = b.pose.R.col(1);
      const double wpx = (px(b.pose.p + h * x) - px(b.pose.p - h * x)).norm();
      const double low =
          b.pose.p.z() - 0.5 * b.size * std::abs(y.z()) - 0.5 * b.size * std::abs(x.z());
      const auto c = px(b.pose.p);
      double margin = -1;
      for (const auto& d : dets)
        if (d.id == b.tag_id) margin = d.decision_margin;
      std::printf(
          "board %d at (%.0f, %.0f) black %.1f px, depth %.2f m, lowest %.3f m, margin %.0f\n",
          b.tag_id, c.x(), c.y(), wpx, (Rt * (b.pose.p - cam.pose.p)).z(), low, margin);
    }
    return 0;
  }
  if (mode == "handpos") {
    // handpos N: the palm centre (world, metres) at each of N babbling frames.
    const int n = std::atoi(argv[2]);
    sim::World w(cfg, 11);
    for (int i = 0; i < n; ++i) {
      w.advance_to(0.2 * (i + 1));
      const auto s = w.scene();
      for (const auto& b : s.boxes)
        if (b.id == scene::kIdArmFirst + 6)
          std::printf("%.4f %.4f %.4f\n", b.pose.p.x(), b.pose.p.y(), b.pose.p.z());
    }
    return 0;
  }
  if (mode == "aim") {
    // aim N LX LY LZ FOV: hand-in-view share and arm coverage over N babbling frames for a
    // camera at the eye looking at (LX, LY, LZ), and where the start pose's hand appears.
    const int n = std::atoi(argv[2]);
    const Eigen::Vector3d look(std::atof(argv[4]), std::atof(argv[5]), std::atof(argv[6]));
    scene::Camera c = cam;
    const Eigen::Vector3d z = (look - c.pose.p).normalized();
    const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
    c.pose.R.col(0) = x;
    c.pose.R.col(1) = z.cross(x);
    c.pose.R.col(2) = z;
    c.fov_y_deg = std::atof(argv[7]);
    sim::World w(cfg, 11);
    auto stats = [&](double& hand, double& arm_px, double& cu, double& cv) {
      r.render(w.scene(), c, f);
      long a = 0, hn = 0;
      double su = 0, sv = 0;
      for (int i = 0; i < f.width * f.height; ++i) {
        const auto id = f.ids[i];
        if (id >= scene::kIdArmFirst && id <= scene::kIdArmLast) ++a;
        if (id >= scene::kIdArmFirst + 6 && id <= scene::kIdArmLast) {
          ++hn;
          su += i % f.width;
          sv += i / f.width;
        }
      }
      hand = hn > 0;
      arm_px = double(a) / (f.width * f.height);
      cu = hn ? su / hn : -1;
      cv = hn ? sv / hn : -1;
    };
    double h, ap, cu, cv;
    stats(h, ap, cu, cv);
    std::printf("start: hand %s at (%.0f, %.0f), arm covers %.3f\n", h ? "in view" : "out", cu, cv,
                ap);
    double hs = 0, as = 0;
    for (int i = 0; i < n; ++i) {
      w.advance_to(0.2 * (i + 1));
      stats(h, ap, cu, cv);
      hs += h;
      as += ap;
    }
    std::printf("babbling: hand in view %.3f, arm covers %.3f of the image\n", hs / n, as / n);
    return 0;
  }
  const int n = std::atoi(argv[2]);
  if (mode == "stats") {
    sim::World w(cfg, 11);
    int hand = 0, occl = 0;
    for (int i = 0; i < n; ++i) {
      w.advance_to(0.2 * (i + 1));
      r.render(w.scene(), cam, f);
      bool h = false;
      for (auto id : f.ids)
        if (id >= scene::kIdArmFirst + 6 && id <= scene::kIdArmLast) h = true;
      const auto vis = render::marker_visible_fraction(f, bg);
      bool o = false;
      for (float v : vis) o |= v < 0.999f;
      hand += h;
      occl += o;
    }
    std::printf("frames %d hand-in-view %.3f some-marker-occluded %.3f\n", n, double(hand) / n,
                double(occl) / n);
    return 0;
  }
  if (mode == "detect") {
    // Markers the detector finds per babbling frame, boards less than 80% visible, and
    // frames with any part of the arm in view.
    sim::World w(cfg, 11);
    const int in_background = det.count(bg.gray.data(), bg.width, bg.height, bg.width);
    double found = 0, covered = 0;
    int arm = 0;
    for (int i = 0; i < n; ++i) {
      w.advance_to(0.2 * (i + 1));
      r.render(w.scene(), cam, f);
      found += det.count(f.gray.data(), f.width, f.height, f.width);
      for (float v : render::marker_visible_fraction(f, bg)) covered += v < 0.8f;
      bool a = false;
      for (auto id : f.ids) a |= id >= scene::kIdArmFirst && id <= scene::kIdArmLast;
      arm += a;
    }
    std::printf(
        "background %d markers; per frame: %.3f detected, %.3f boards < 80%% visible; "
        "arm in view %.3f\n",
        in_background, found / n, covered / n, static_cast<double>(arm) / n);
    return 0;
  }
  if (mode == "occl") {
    sim::World w(cfg, 11);
    int bins[10][2] = {};
    for (int i = 0; i < n; ++i) {
      w.advance_to(0.2 * (i + 1));
      r.render(w.scene(), cam, f);
      const auto vis = render::marker_visible_fraction(f, bg);
      const auto ids = det.detect_ids(f.gray.data(), f.width, f.height, f.width);
      for (int k = 0; k < 9; ++k) {
        if (vis[k] >= 0.999f) continue;
        const int b = std::min(9, static_cast<int>(vis[k] * 10));
        bins[b][0]++;
        bins[b][1] += std::find(ids.begin(), ids.end(), k) != ids.end();
      }
    }
    for (int b = 0; b < 10; ++b)
      std::printf("vis [%.1f,%.1f): %d boards, %d detected\n", b / 10.0, (b + 1) / 10.0, bins[b][0],
                  bins[b][1]);
    return 0;
  }
  if (mode == "bench") {
    sim::World w(cfg, 3);
    w.advance_to(40.0);  // DS3: 30+ balls alive by now
    // Thread CPU time: the machine is shared, wall time would count other people's work.
    struct clk {
      static double now() {
        timespec ts;
        clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
        return ts.tv_sec + 1e-9 * ts.tv_nsec;
      }
    };
    double ts = 0, tr = 0;
    std::vector<std::uint8_t> small;
    for (int i = 0; i < n; ++i) {
      auto a = clk::now();
      w.advance_to(40.0 + 0.2 * (i + 1));
      auto b = clk::now();
      r.render(w.scene(), cam, f);
      render::area_downsample(f, 32, 32, small);
      auto c = clk::now();
      ts += b - a;
      tr += c - b;
    }
    std::printf("%s balls %d: sim %.3f ms/sample, render+downsample %.3f ms/frame\n",
                sim::to_string(cfg.scenario).c_str(), w.balls_alive(), 1e3 * ts / n, 1e3 * tr / n);
    return 0;
  }
  return 2;
}
