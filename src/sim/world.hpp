#pragma once
// CONTRACT (written before the implementation; the world module implements it and may add
// to it, but other modules code against exactly this).
//
// One World is one episode: its own ODE world, space and contact group, seeded from
// (job seed, episode index). Worlds share nothing, so episodes run on different OpenMP
// threads give the same bytes as on one thread.
#include <array>
#include <cstdint>
#include <string>

#include "config/config.hpp"
#include "scene/scene.hpp"

namespace efference::sim {

inline constexpr int kNumJoints = 16;
using JointVector = std::array<float, kNumJoints>;  // degrees, joint order of the reference

enum class Scenario { DS1, DS2, DS3 };
Scenario parse_scenario(const std::string& name);  // "DS1" | "DS2" | "DS3"
std::string to_string(Scenario s);

struct WorldConfig {
  Scenario scenario = Scenario::DS1;
  double physics_hz = 100.0;       // dWorldStep rate
  double babble_period_s = 6.0;    // a new random target every 6 s
  double ball_period_s = 0.0;      // 0 = no balls (DS1); DS2 20 s; DS3 1 s
  int max_balls = 0;               // DS2 10, DS3 30
  double ball_radius_m = 0.03;
  double ball_drop_height_m = 1.0;
  double max_joint_speed_deg_s = 60.0;  // servo speed bound
  int image_width = 320;           // detection image ([camera] width/height)
  int image_height = 240;
  // ... implementation may add fields with defaults
};

// Reads the [world] and [camera] tables (keys documented in datasets/SCHEMA.md); scenario defaults
// (ball period, max balls) follow from `scenario`. Marks keys as used on `cfg`.
WorldConfig load_world_config(const config::Config& cfg);

// Joint limits and start pose from the reference (degrees).
const JointVector& joint_min_deg();
const JointVector& joint_max_deg();
const JointVector& start_pose_deg();

// ODE needs dInitODE2 once per process and dAllocateODEDataForThread in every thread that
// steps a world; call this at the start of each OpenMP thread's work (idempotent).
void ensure_ode_thread();

class World {
 public:
  World(const WorldConfig& cfg, std::uint64_t episode_seed);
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

  scene::Scene scene() const;             // everything, current poses
  static scene::Scene background_scene(const WorldConfig& cfg);  // table, torso, boards only
  static scene::Camera camera(const WorldConfig& cfg);           // fixed head camera

 private:
  struct Impl;
  Impl* impl_;
};

}  // namespace efference::sim
