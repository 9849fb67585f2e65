#pragma once
// Configuration keys read by load_world_config (defaults; ranges; all optional):
//   [world]
//   scenario               "DS1"  "DS1" | "DS2" | "DS3"
//   physics_hz             100    [50, 1000]   dWorldStep rate
//   babble_period_s        6      [0.1, 3600]  a new random joint target this often
//   ball_period_s          DS1 0, DS2 20, DS3 1   [0, 3600]; 0 = no balls
//   max_balls              DS1 0, DS2 10, DS3 30  [0, 100]; at the cap the oldest ball
//                                                 is re-dropped instead of a new one
//   ball_radius_m          0.03   [0.005, 0.1]
//   ball_drop_height_m     1.0    [0.1, 3]     above the floor
//   balls                  "authors"  "authors" | "in-view": the defaults of the three keys
//                                     below (BallsForm)
//   drop_frame             authors "base", in-view "head": the frame of the drop region
//   drop_along_m           authors [0.1, 0.2]; in-view DS2 [0.1, 0.3], DS3 [0.2, 0.6]
//                          [0, 1.5]   U(a, b): forward from the robot's base ("base") or
//                                     from the eye along the head's heading ("head")
//   drop_across_m          authors [0.1, 0.2]; in-view DS2 [-0.1, 0.1], DS3 [-0.25, 0.25]
//                          [-1, 1]    U(a, b): to the left of the base, or across the heading
//   landed                 authors "rest", in-view "roll": a ball that reaches the floor
//                                     stays there ("rest"), or bounces and rolls ("roll")
//   rest_after_s           0      [0, 60]   "rest" only: a ball bounces and rolls this long
//                                     after its first floor contact, then rests on the floor
//                                     below where it is (0: at the contact, no bounce)
//   max_joint_speed_deg_s  60     [1, 1000]    servo speed bound (joint units)
//   [camera]
//   width                  320    [160, 1920]  detection image
//   height                 240    [120, 1440]  (width/height must be 4:3 within 1%)
//   fov_y_deg              50     [20, 90]     the original's simulator camera
//
// One World is one episode: its own ODE world, space and contact group, seeded from
// (job seed, episode index). Worlds share nothing, so episodes run on different OpenMP
// threads give the same bytes as on one thread.
#include <array>
#include <cstdint>
#include <string>

#include "config/config.hpp"
#include "robot/robot.hpp"
#include "scene/scene.hpp"
#include "sim/layout.hpp"

namespace efference::sim {

using robot::JointVector;  // degrees, joint order of the reference
using robot::kJoints;

enum class Scenario { DS1, DS2, DS3 };

// The two forms of the balls. "authors": the original's drops (shared/reference/
// authors-scene.md, analysis/SCENE.md): above a region beside the robot's base, close to the
// eye, so a ball crosses the view large and briefly and lands on the floor, mostly out of
// view, where it rests. "in-view": a region spanning the view in front of the bottom boards,
// where balls land, bounce and roll in view (re-dropped when they roll away).
enum class BallsForm { Authors, InView };
enum class DropFrame { Base, Head };
enum class Landing { Rest, Roll };
Scenario parse_scenario(const std::string& name);  // "DS1" | "DS2" | "DS3"
std::string to_string(Scenario s);

struct WorldConfig {
  Scenario scenario = Scenario::DS1;
  double physics_hz = 100.0;     // dWorldStep rate
  double babble_period_s = 6.0;  // a new random target every 6 s
  double ball_period_s = 0.0;    // 0 = no balls (DS1); DS2 20 s; DS3 1 s
  int max_balls = 0;             // DS2 10, DS3 30
  double ball_radius_m = 0.03;
  double ball_drop_height_m = 1.0;
  BallsForm balls = BallsForm::InView;
  DropFrame drop_frame = DropFrame::Head;
  std::array<double, 2> drop_along_m{layout::kDropAlong0, layout::kDropAlong1};
  std::array<double, 2> drop_across_m{layout::kDropAcross0, layout::kDropAcross1};
  Landing landed = Landing::Roll;
  double rest_after_s = 0.0;  // Landing::Rest: seconds from the first floor contact to rest
  double max_joint_speed_deg_s = 60.0;  // servo speed bound
  int image_width = 320;                // detection image ([camera] width/height)
  int image_height = 240;
  double fov_y_deg = 50.0;  // [camera] fov_y_deg (the boards are placed for 50)
};

BallsForm parse_balls_form(const std::string& name);  // "authors" | "in-view"
// Sets the balls' form and the defaults it gives drop_frame, the drop region (by scenario)
// and landed.
void apply_balls_form(WorldConfig& w, BallsForm form);

// Reads the [world] and [camera] tables (keys documented in datasets/SCHEMA.md); scenario defaults
// (ball period, max balls, drop region) follow from `scenario` and `balls`. Marks keys as used
// on `cfg`. A WorldConfig built in code keeps the in-view form unless it sets the fields.
WorldConfig load_world_config(const config::Config& cfg);

// ODE needs dInitODE2 once per process and dAllocateODEDataForThread in every thread that
// steps a world; call this at the start of each OpenMP thread's work (idempotent).
void ensure_ode_thread();

// ODE's non-fatal messages since the process started (installed by ensure_ode_thread).
struct OdeMessages {
  std::uint64_t count = 0;
  std::string first;  // the first one, formatted
};
OdeMessages ode_messages();

class World {
 public:
  World(const WorldConfig& cfg, std::uint64_t episode_seed);
  // The arm's babbling drawn from its own seed: scenarios given the same babble seed move
  // the arm alike, and differ by their balls (generate's [dataset] motion_seed).
  World(const WorldConfig& cfg, std::uint64_t episode_seed, std::uint64_t babble_seed);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Advance physics until time() >= t (seconds since the episode start).
  void advance_to(double t);
  double time() const;

  JointVector joints_deg() const;   // measured joint angles
  JointVector command_deg() const;  // current babbling target (the motor command)
  int balls_alive() const;
  int balls_dropped() const;

  // Tests and previews: replace the current motor command (clamped
  // to the joint limits) until the next babbling period starts.
  void set_command_deg(const JointVector& target);
  std::uint64_t steps() const;  // dWorldStep calls so far
  // Scheduled drops happen at t = 0, ball_period_s, 2 ball_period_s, ... (balls_dropped()
  // counts them, including re-drops of the oldest ball at the max_balls cap). A ball that
  // rolls away out of view is dropped again at once from a new point: balls_recycled().
  // With Landing::Rest a ball stays where it reached the floor until it is re-dropped.
  int balls_recycled() const;
  int balls_landed() const;  // balls resting on the floor now (Landing::Rest)

  scene::Scene scene() const;                                    // everything, current poses
  static scene::Scene background_scene(const WorldConfig& cfg);  // floor, torso, boards only
  static scene::Camera camera(const WorldConfig& cfg);           // fixed head camera

 private:
  struct Impl;
  Impl* impl_;
};

}  // namespace efference::sim
