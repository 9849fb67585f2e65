// The simulated world: joint limits and servo tracking, babbling, ball schedules per
// scenario, config loading, and determinism (same seed, same bytes; threads do not matter;
// ODE's process-wide RNG is not consumed).
#include <gtest/gtest.h>
#include <ode/ode.h>
#include <omp.h>

#include <cmath>
#include <cstdio>

#include "config/config.hpp"
#include "core/error.hpp"
#include "render/renderer.hpp"
#include "sim/arm.hpp"
#include "sim/layout.hpp"
#include "sim/world.hpp"

using namespace efference;
using robot::kJoints;

TEST(World, StartsAtTheReferencePoseWithMatchingKinematics) {
  sim::WorldConfig cfg;
  sim::World w(cfg, 1);
  const auto q = w.joints_deg();
  for (int j = 0; j < kJoints; ++j)
    EXPECT_NEAR(q[j], robot::kStartPoseDeg[j], 1e-3) << "joint " << j;
  // The scene's capsules sit where forward kinematics puts them.
  const auto T = sim::arm::forward_kinematics(robot::kStartPoseDeg);
  const auto s = w.scene();
  const auto& L = sim::arm::links();
  int c = 0;
  for (int j = 0; j < kJoints; ++j) {
    if (L[j].shape != sim::arm::Shape::Capsule) continue;
    const Eigen::Vector3d want = T[j] * (0.5 * (L[j].a + L[j].b));
    EXPECT_LT((s.capsules[c++].pose.p - want).norm(), 1e-9) << L[j].name;
  }
}

TEST(World, BabblingStaysWithinLimitsAndHoldsTheWrist) {
  sim::WorldConfig cfg;
  sim::World w(cfg, 42);
  std::printf("seed 42\n");
  int changes = 0, steps_outside = 0;
  double worst = 0;
  sim::JointVector last = w.command_deg();
  for (int i = 1; i <= 6000; ++i) {  // 60 s, every physics step
    w.advance_to(0.01 * i);
    const auto q = w.joints_deg(), cmd = w.command_deg();
    bool outside = false;
    for (int j = 0; j < kJoints; ++j) {
      // ODE's stops sit 1.5 deg outside the limits; an impact (on the session-3 table: 4.3
      // deg at worst) can push a joint a few degrees past its stop for a step or two.
      worst = std::max(worst, static_cast<double>(std::max(robot::kJointMinDeg[j] - q[j],
                                                           q[j] - robot::kJointMaxDeg[j])));
      ASSERT_GE(q[j], robot::kJointMinDeg[j] - 5.0) << "joint " << j << " t " << w.time();
      ASSERT_LE(q[j], robot::kJointMaxDeg[j] + 5.0) << "joint " << j << " t " << w.time();
      outside |= q[j] < robot::kJointMinDeg[j] - 1.6 || q[j] > robot::kJointMaxDeg[j] + 1.6;
      ASSERT_GE(cmd[j], robot::kJointMinDeg[j]);
      ASSERT_LE(cmd[j], robot::kJointMaxDeg[j]);
    }
    steps_outside += outside;
    EXPECT_EQ(cmd[4], -5.f);
    EXPECT_EQ(cmd[5], 0.f);
    EXPECT_EQ(cmd[6], 0.f);
    if (cmd != last) {
      ++changes;
      // New targets come exactly at the babbling period, and a sample taken at that instant
      // already reads the new one: it is the command that drives the next steps.
      const double r = std::fmod(w.time() + 1e-9, 6.0);
      EXPECT_LT(r, 1e-6) << "t " << w.time();
    }
    last = cmd;
  }
  EXPECT_EQ(changes, 10);
  std::printf("steps with a joint past its stop: %d of 6000, worst %.2f deg past a limit\n",
              steps_outside, worst);
  // The first target is set when the world is built; the ten changes come at t = 6, ..., 60.
  // Measured 0: nothing in the authors' scene is within the arm's reach (94 steps, all
  // impacts, on the session-3 table).
  EXPECT_LE(steps_outside, 120);
}

TEST(World, ServosTrackTargetsAtBoundedSpeed) {
  sim::WorldConfig cfg;
  cfg.babble_period_s = 3600;  // the target set below stays
  cfg.max_joint_speed_deg_s = 40;
  sim::World w(cfg, 1);
  const sim::JointVector target = {-60, 30, 10, 50, -5, 0, 0, 30, 50, 40, 90, 45, 90, 45, 90, 135};
  w.advance_to(0.01);
  w.set_command_deg(target);
  auto prev = w.joints_deg();
  double max_speed = 0;
  int worst = -1;
  for (int i = 2; i <= 400; ++i) {
    w.advance_to(0.01 * i);
    const auto q = w.joints_deg();
    for (int j = 0; j < kJoints; ++j) {
      const double v = std::abs(q[j] - prev[j]) / 0.01;
      if (v > max_speed) max_speed = v, worst = j;
      if (v > 100) std::printf("t %.2f joint %d %.2f -> %.2f\n", w.time(), j, prev[j], q[j]);
    }
    prev = q;
  }
  std::printf("max speed %.2f deg/s (joint %d)\n", max_speed, worst);
  EXPECT_LE(max_speed, 40 * 1.05);
  EXPECT_GE(max_speed, 40 * 0.9);  // big moves run at the bound
  const auto q = w.joints_deg();
  for (int j = 0; j < kJoints; ++j) EXPECT_NEAR(q[j], target[j], 0.5) << "joint " << j;
  // Out-of-range commands are clamped to the limits.
  sim::JointVector wild = target;
  wild[0] = 500;
  w.set_command_deg(wild);
  EXPECT_EQ(w.command_deg()[0], robot::kJointMaxDeg[0]);
}

static sim::WorldConfig scenario(sim::Scenario s, const char* balls = "in-view") {
  auto cfg = config::Config::parse(
      "[world]\nscenario = \"" + sim::to_string(s) + "\"\nballs = \"" + balls + "\"\n", "t.toml");
  return sim::load_world_config(cfg);
}

// Pixels of ball slot `slot` in the camera's view.
static int ball_pixels(const sim::World& w, const sim::WorldConfig& cfg, int slot) {
  render::Renderer r(cfg.image_width, cfg.image_height);
  render::Frame f;
  r.render(w.scene(), sim::World::camera(cfg), f);
  int px = 0;
  for (auto id : f.ids) px += id == scene::kIdBallFirst + slot;
  return px;
}

// The authors' drops: beside the base, close to the eye. A ball crosses the view while it
// falls, then rests where it landed (mostly out of view) until it is re-dropped at the cap.
TEST(World, AuthorsBallsCrossTheViewAndRestWhereTheyLand) {
  const sim::WorldConfig cfg = scenario(sim::Scenario::DS3, "authors");
  EXPECT_EQ(cfg.drop_frame, sim::DropFrame::Base);
  EXPECT_EQ(cfg.landed, sim::Landing::Rest);
  EXPECT_EQ(cfg.drop_along_m, sim::layout::kAuthorsDrop);
  // The calibrated place lies within both of the authors' footprints.
  for (const auto& f : {sim::layout::kAuthorsFootprintDs2, sim::layout::kAuthorsFootprintDs3}) {
    EXPECT_GE(sim::layout::kAuthorsDrop[0], f[0]);
    EXPECT_LE(sim::layout::kAuthorsDrop[1], f[1]);
  }
  sim::World w(cfg, 7);
  // Each of the first 20 drops, 0.05-0.5 s after it: seen at some instant while it falls.
  int crossed = 0;
  for (int k = 0; k < 20; ++k) {
    bool seen = false;
    for (double t = 0.05; t < 0.5; t += 0.05) {
      w.advance_to(k + t);
      seen = seen || ball_pixels(w, cfg, k) > 0;
    }
    crossed += seen;
    w.advance_to(k + 0.99);
  }
  EXPECT_GE(crossed, 10);
  // Landed balls do not move: the scene's spheres 0.5 s apart, between two drops.
  w.advance_to(25.6);
  const auto a = w.scene().spheres;
  w.advance_to(25.95);
  const auto b = w.scene().spheres;
  ASSERT_EQ(a.size(), b.size());
  int resting = 0;
  for (std::size_t i = 0; i + 1 < a.size(); ++i)  // the last one is the one still falling
    resting += (a[i].center - b[i].center).norm() < 1e-9 &&
               std::abs(a[i].center.z() - cfg.ball_radius_m) < 1e-9;
  EXPECT_GE(resting, 20);
  EXPECT_GE(w.balls_landed(), 20);
  EXPECT_EQ(w.balls_recycled(), 0);  // only the schedule drops: one ball per second
}

TEST(World, BallsFollowTheScenarioSchedule) {
  {
    sim::World w(scenario(sim::Scenario::DS1), 1);
    w.advance_to(30);
    EXPECT_EQ(w.balls_dropped(), 0);
    EXPECT_TRUE(w.scene().spheres.empty());
  }
  {
    sim::World w(scenario(sim::Scenario::DS2), 1);
    w.advance_to(100);  // drops at 0, 20, 40, 60, 80
    EXPECT_EQ(w.balls_dropped(), 5);
    EXPECT_EQ(w.balls_alive(), 5);
    w.advance_to(100.01);
    EXPECT_EQ(w.balls_dropped(), 6);
  }
  {
    sim::World w(scenario(sim::Scenario::DS3), 1);
    w.advance_to(35);  // drops at 0..34; at most 30 alive, the oldest re-dropped
    EXPECT_EQ(w.balls_dropped(), 35);
    EXPECT_EQ(w.balls_alive(), 30);
    const auto s = w.scene();
    ASSERT_EQ(s.spheres.size(), 30u);
    // Balls stay in the scene: on the floor or the arm, none fell through.
    for (const auto& b : s.spheres) EXPECT_GT(b.center.z(), 0.0);
    // They are seen: a fresh drop appears in the camera's view while it falls.
    render::Renderer r(320, 240);
    render::Frame f;
    int ball_px = 0;
    r.render(s, sim::World::camera(scenario(sim::Scenario::DS3)), f);
    for (auto id : f.ids) ball_px += scene::source_of(id) == scene::Source::Ball;
    EXPECT_GT(ball_px, 200);
  }
}

// The picture of the authors' left camera (shared/reference/authors-scene.md): the nine
// boards on a 3x3 grid over the whole image, the nearer right-hand column larger, all above
// the floor, and the babbling hand in view most of the time.
TEST(Layout, TheAuthorsPicture) {
  const sim::WorldConfig cfg;
  const scene::Camera cam = sim::World::camera(cfg);
  const auto in = render::intrinsics(cam, cfg.image_width, cfg.image_height);
  const Eigen::Matrix3d Rt = cam.pose.R.transpose();
  auto pixel = [&](const Eigen::Vector3d& w) {
    const Eigen::Vector3d c = Rt * (w - cam.pose.p);
    return Eigen::Vector2d(in.cx + in.f * c.x() / c.z(), in.cy + in.f * c.y() / c.z());
  };
  const auto& boards = sim::layout::board_poses();
  const double cols[3] = {60, 155, 260}, rows[3] = {190, 105, 40};  // ids 0-2 bottom row
  std::array<double, 9> width{};
  for (int k = 0; k < scene::kNumBoards; ++k) {
    const auto c = pixel(boards[k].p);
    EXPECT_NEAR(c.x(), cols[k % 3], 12) << "board " << k;
    EXPECT_NEAR(c.y(), rows[k / 3], 12) << "board " << k;
    const double h = 0.5 * sim::layout::kBoardSize;
    const Eigen::Vector3d x = boards[k].p + h * boards[k].R.col(0);
    width[k] = (pixel(x) - pixel(boards[k].p - h * boards[k].R.col(0))).norm();
    for (int sx = -1; sx <= 1; sx += 2)
      for (int sy = -1; sy <= 1; sy += 2) {
        const Eigen::Vector3d corner =
            boards[k].p + h * (sx * boards[k].R.col(0) + sy * boards[k].R.col(1));
        EXPECT_GT(corner.z(), 0.02) << "board " << k << " reaches the floor";
      }
  }
  for (int r = 0; r < 3; ++r) EXPECT_GT(width[3 * r + 2], width[3 * r]) << "row " << r;

  sim::World w(cfg, 11);
  render::Renderer ren(cfg.image_width, cfg.image_height);
  render::Frame f;
  int hand = 0;
  const int frames = 300;
  for (int i = 0; i < frames; ++i) {
    w.advance_to(0.2 * (i + 1));
    ren.render(w.scene(), cam, f);
    bool h = false;
    for (auto id : f.ids) h |= id >= scene::kIdArmFirst + 6 && id <= scene::kIdArmLast;
    hand += h;
  }
  EXPECT_GE(hand, 0.7 * frames);  // measured 0.81 over 1,000 frames
}

TEST(WorldConfig, ScenarioDefaultsOverridesAndErrors) {
  auto cfg = config::Config::parse(
      "[world]\nscenario = \"DS2\"\nmax_balls = 4\n[camera]\nwidth = 640\nheight = 480\n",
      "job.toml");
  const auto w = sim::load_world_config(cfg);
  EXPECT_EQ(w.scenario, sim::Scenario::DS2);
  EXPECT_EQ(w.ball_period_s, 20.0);
  EXPECT_EQ(w.max_balls, 4);
  EXPECT_EQ(w.image_width, 640);
  EXPECT_NO_THROW(cfg.finish());
  EXPECT_THROW(sim::load_world_config(config::Config::parse("[world]\nscenario = \"DS4\"\n", "x")),
               ConfigError);
  EXPECT_THROW(sim::load_world_config(config::Config::parse("[camera]\nwidth = 100\n", "x")),
               ConfigError);
  EXPECT_THROW(
      sim::load_world_config(config::Config::parse("[camera]\nwidth = 320\nheight = 320\n", "x")),
      ConfigError);
  EXPECT_THROW(sim::load_world_config(config::Config::parse("[world]\nphysics_hz = 5\n", "x")),
               ConfigError);
  // The balls' form sets the drop frame, region and landing; each key still overrides it.
  const auto authors = sim::load_world_config(
      config::Config::parse("[world]\nscenario = \"DS2\"\nlanded = \"roll\"\n", "x"));
  EXPECT_EQ(authors.balls, sim::BallsForm::Authors);
  EXPECT_EQ(authors.drop_frame, sim::DropFrame::Base);
  EXPECT_EQ(authors.drop_across_m, sim::layout::kAuthorsDrop);
  EXPECT_EQ(authors.landed, sim::Landing::Roll);
  const auto in_view = sim::load_world_config(
      config::Config::parse("[world]\nscenario = \"DS3\"\nballs = \"in-view\"\n", "x"));
  EXPECT_EQ(in_view.drop_frame, sim::DropFrame::Head);
  EXPECT_EQ(in_view.drop_along_m[0], sim::layout::kDropAlong0);
  EXPECT_EQ(in_view.landed, sim::Landing::Roll);
  const auto in_view2 = sim::load_world_config(
      config::Config::parse("[world]\nscenario = \"DS2\"\nballs = \"in-view\"\n", "x"));
  EXPECT_EQ(in_view2.drop_across_m[1], sim::layout::kInViewDs2Across);
  for (const char* bad_key : {"balls = \"thrown\"", "drop_frame = \"eye\"", "landed = \"sink\""})
    EXPECT_THROW(sim::load_world_config(
                     config::Config::parse(std::string("[world]\n") + bad_key + "\n", "x")),
                 ConfigError);
  sim::WorldConfig bad;
  bad.physics_hz = 0;
  EXPECT_THROW(sim::World(bad, 1), ConfigError);
}

namespace {

struct Episode {
  std::vector<sim::JointVector> joints;
  std::vector<std::uint8_t> bytes;
};

Episode run_episode(std::uint64_t seed, int frames) {
  sim::ensure_ode_thread();
  sim::WorldConfig cfg = scenario(sim::Scenario::DS3);
  sim::World w(cfg, seed);
  render::Renderer r(cfg.image_width, cfg.image_height);
  render::Frame f;
  Episode e;
  for (int i = 1; i <= frames; ++i) {
    w.advance_to(0.2 * i);
    e.joints.push_back(w.joints_deg());
    r.render(w.scene(), sim::World::camera(cfg), f);
    e.bytes.insert(e.bytes.end(), f.gray.begin(), f.gray.end());
  }
  return e;
}

}  // namespace

TEST(Determinism, SameSeedSameBytesOtherSeedDiffers) {
  const auto a = run_episode(9, 60), b = run_episode(9, 60), c = run_episode(10, 60);
  EXPECT_EQ(a.joints, b.joints);
  EXPECT_EQ(a.bytes, b.bytes);
  EXPECT_NE(a.joints, c.joints);
  EXPECT_NE(a.bytes, c.bytes);
}

TEST(Determinism, TwoThreadsGiveTheSameBytesAsOne) {
  std::vector<Episode> seq(4), par(4);
  for (int i = 0; i < 4; ++i) seq[i] = run_episode(100 + i, 40);
#pragma omp parallel for num_threads(2) schedule(static, 1)
  for (int i = 0; i < 4; ++i) par[i] = run_episode(100 + i, 40);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(seq[i].joints, par[i].joints) << "episode " << i;
    EXPECT_EQ(seq[i].bytes, par[i].bytes) << "episode " << i;
  }
}

// ODE keeps one process-wide RNG (dRandSetSeed). If stepping or collision drew from it,
// worlds on different threads would race on it. With hinge joints, dWorldStep (not
// QuickStep, which may reorder constraints randomly) and box/sphere/capsule/plane geoms in
// a simple space, nothing draws from it: its seed is untouched by a whole episode.
TEST(Determinism, OdeGlobalRngIsNotConsumed) {
  sim::ensure_ode_thread();
  dRandSetSeed(12345);
  (void)run_episode(5, 25);
  EXPECT_EQ(dRandGetSeed(), 12345ul);
  // And the episode does not depend on it.
  dRandSetSeed(999);
  const auto a = run_episode(5, 10);
  dRandSetSeed(1);
  const auto b = run_episode(5, 10);
  EXPECT_EQ(a.bytes, b.bytes);
}
