// Not a test: a tool for the world module's own checks. Writes preview PNGs, measures the
// hand-in-view and marker-occlusion shares over babbling frames, and times sim and render.
//   world_tool preview DIR
//   world_tool stats FRAMES [DS1|DS3]
//   world_tool detect FRAMES [DS1|DS3]
//   world_tool bench SAMPLES [DS1|DS3]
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
