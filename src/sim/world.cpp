#include "sim/world.hpp"

#include <ode/ode.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "sim/arm.hpp"
#include "sim/layout.hpp"

namespace efference::sim {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

constexpr double kDeg = M_PI / 180.0;
constexpr double kServoGain = 8.0;  // 1/s: commanded joint speed per degree of error
constexpr double kBallMass = 0.05;  // kg
constexpr int kMaxContacts = 4;
constexpr double kStopMarginDeg = 1.5;

// Collision classes: the arm does not collide with itself or the torso (adjacent links
// overlap at the joints by design); balls collide with everything.
enum : unsigned long {
  kCatStatic = 1,  // boards, floor
  kCatTorso = 2,
  kCatArm = 4,
  kCatBall = 8,
};
constexpr unsigned long kBallCollides = kCatStatic | kCatTorso | kCatArm | kCatBall;

struct WorldDeleter {
  void operator()(dxWorld* w) const { dWorldDestroy(w); }
};
struct SpaceDeleter {
  void operator()(dxSpace* s) const { dSpaceDestroy(s); }  // destroys its geoms too
};
struct ThreadingDeleter {
  void operator()(dxThreadingImplementation* t) const { dThreadingFreeImplementation(t); }
};
struct GroupDeleter {
  void operator()(dxJointGroup* g) const { dJointGroupDestroy(g); }
};

void to_ode(const Matrix3d& R, dMatrix3 out) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out[4 * r + c] = R(r, c);
    out[4 * r + 3] = 0;
  }
}
Matrix3d from_ode(const dReal* m) {
  Matrix3d R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = m[4 * r + c];
  return R;
}
scene::Pose geom_pose(dGeomID g) {
  scene::Pose p;
  const dReal* pos = dGeomGetPosition(g);
  p.p = Vector3d(pos[0], pos[1], pos[2]);
  p.R = from_ode(dGeomGetRotation(g));
  return p;
}

// Rotation taking local z onto unit vector d.
Matrix3d z_onto(const Vector3d& d) {
  const Vector3d z = Vector3d::UnitZ();
  const Vector3d axis = z.cross(d);
  const double s = axis.norm(), c = z.dot(d);
  if (s < 1e-12)
    return c > 0 ? Matrix3d::Identity() : Matrix3d(Eigen::AngleAxisd(M_PI, Vector3d::UnitX()));
  return Matrix3d(Eigen::AngleAxisd(std::atan2(s, c), axis / s));
}

struct Ball {
  dBodyID body;
  dGeomID geom;
  float gray;
  bool landed;     // resting on the floor (Landing::Rest): disabled, colliding with nothing
  double touched;  // Landing::Rest: time of its first floor contact since its drop, or -1
};

const Vector3d kTorsoCentre(-0.07, 0.0, 0.54);
const Vector3d kTorsoHalf(0.07, 0.095, 0.2);
constexpr float kFloorGray = 0.30f, kTorsoGray = 0.75f, kArmGray = 0.85f, kHandGray = 0.70f;

void add_static_scene(scene::Scene& s) {
  scene::Box floor{{}, Vector3d(4, 4, 0.05), kFloorGray, scene::kIdFloor};
  floor.pose.p = Vector3d(0, 0, -0.05);
  scene::Box torso{{}, kTorsoHalf, kTorsoGray, scene::kIdTorso};
  torso.pose.p = kTorsoCentre;
  s.boxes.insert(s.boxes.end(), {floor, torso});
  const auto& bp = layout::board_poses();
  for (int k = 0; k < scene::kNumBoards; ++k)
    s.boards.push_back(scene::MarkerBoard{bp[k], layout::kBoardSize, layout::kTagFraction, k,
                                          static_cast<std::uint16_t>(scene::kIdBoardFirst + k)});
}

}  // namespace

Scenario parse_scenario(const std::string& name) {
  if (name == "DS1") return Scenario::DS1;
  if (name == "DS2") return Scenario::DS2;
  if (name == "DS3") return Scenario::DS3;
  throw ConfigError("scenario: expected \"DS1\", \"DS2\" or \"DS3\", got \"" + name + "\"");
}

std::string to_string(Scenario s) {
  switch (s) {
    case Scenario::DS1:
      return "DS1";
    case Scenario::DS2:
      return "DS2";
    case Scenario::DS3:
      return "DS3";
  }
  return "?";
}

BallsForm parse_balls_form(const std::string& name) {
  if (name == "authors") return BallsForm::Authors;
  if (name == "in-view") return BallsForm::InView;
  throw ConfigError("balls: expected \"authors\" or \"in-view\", got \"" + name + "\"");
}

void apply_balls_form(WorldConfig& w, BallsForm form) {
  w.balls = form;
  if (form == BallsForm::InView) {
    w.drop_frame = DropFrame::Head;
    const bool ds2 = w.scenario == Scenario::DS2;
    w.drop_along_m = ds2 ? std::array{layout::kInViewDs2Along0, layout::kInViewDs2Along1}
                         : std::array{layout::kDropAlong0, layout::kDropAlong1};
    w.drop_across_m = ds2 ? std::array{-layout::kInViewDs2Across, layout::kInViewDs2Across}
                          : std::array{layout::kDropAcross0, layout::kDropAcross1};
    w.landed = Landing::Roll;
    return;
  }
  w.drop_frame = DropFrame::Base;
  w.drop_along_m = layout::kAuthorsDrop;
  w.drop_across_m = layout::kAuthorsDrop;
  w.landed = Landing::Rest;
}

WorldConfig load_world_config(const config::Config& cfg) {
  WorldConfig w;
  w.scenario = parse_scenario(cfg.get_string("world.scenario", "DS1", {"DS1", "DS2", "DS3"}));
  double period = 0.0;
  int balls = 0;
  if (w.scenario == Scenario::DS2) period = 20.0, balls = 10;
  if (w.scenario == Scenario::DS3) period = 1.0, balls = 30;
  w.physics_hz = cfg.get_double("world.physics_hz", 100.0, 50.0, 1000.0);
  w.babble_period_s = cfg.get_double("world.babble_period_s", 6.0, 0.1, 3600.0);
  w.ball_period_s = cfg.get_double("world.ball_period_s", period, 0.0, 3600.0);
  w.max_balls = static_cast<int>(cfg.get_int("world.max_balls", balls, 0, 100));
  w.ball_radius_m = cfg.get_double("world.ball_radius_m", 0.03, 0.005, 0.1);
  w.ball_drop_height_m = cfg.get_double("world.ball_drop_height_m", 1.0, 0.1, 3.0);
  apply_balls_form(
      w, parse_balls_form(cfg.get_string("world.balls", "authors", {"authors", "in-view"})));
  w.drop_frame =
      cfg.get_string("world.drop_frame", w.drop_frame == DropFrame::Base ? "base" : "head",
                     {"base", "head"}) == "base"
          ? DropFrame::Base
          : DropFrame::Head;
  w.landed = cfg.get_string("world.landed", w.landed == Landing::Rest ? "rest" : "roll",
                            {"rest", "roll"}) == "rest"
                 ? Landing::Rest
                 : Landing::Roll;
  const auto range = [&](const char* key, std::array<double, 2> def, double lo, double hi) {
    const std::vector<double> v = cfg.get_doubles(key, {def[0], def[1]}, 2);
    if (!(v[0] >= lo && v[0] <= v[1] && v[1] <= hi))
      throw ConfigError(cfg.where(key) + ": expected [a, b] with " + std::to_string(lo) +
                        " <= a <= b <= " + std::to_string(hi));
    return std::array<double, 2>{v[0], v[1]};
  };
  w.drop_along_m = range("world.drop_along_m", w.drop_along_m, 0.0, 1.5);
  w.drop_across_m = range("world.drop_across_m", w.drop_across_m, -1.0, 1.0);
  w.rest_after_s = cfg.get_double("world.rest_after_s", 0.0, 0.0, 60.0);
  if (cfg.has("world.rest_after_s") && w.landed != Landing::Rest)
    throw ConfigError(cfg.where("world.rest_after_s") +
                      ": key 'world.rest_after_s' applies to landed = \"rest\" only");
  w.max_joint_speed_deg_s = cfg.get_double("world.max_joint_speed_deg_s", 60.0, 1.0, 1000.0);
  w.image_width = static_cast<int>(cfg.get_int("camera.width", 320, 160, 1920));
  w.image_height = static_cast<int>(cfg.get_int("camera.height", 240, 120, 1440));
  w.fov_y_deg = cfg.get_double("camera.fov_y_deg", layout::kFovYDeg, 20.0, 90.0);
  const double aspect = static_cast<double>(w.image_width) / w.image_height;
  if (std::abs(aspect / (4.0 / 3.0) - 1.0) > 0.01)
    throw ConfigError(cfg.source_name() + ": camera.width/camera.height must be 4:3 (the boards " +
                      "are laid out for that field of view), got " + std::to_string(w.image_width) +
                      "x" + std::to_string(w.image_height));
  return w;
}

namespace {
constexpr const JointVector& kMin = robot::kJointMinDeg;
constexpr const JointVector& kMax = robot::kJointMaxDeg;
constexpr const JointVector& kStart = robot::kStartPoseDeg;
}  // namespace

namespace {
std::atomic<std::uint64_t> g_ode_messages{0};
std::mutex g_first_mu;
std::string g_first_message;

// dMessage reports conditions after which ODE carries on. The one seen here is the LCP
// solver's "s <= 0" on a degenerate contact set: it stops early and the constraints not yet
// resolved get no force for that step. Printed per occurrence they bury the progress
// output, so they are counted and summarised instead.
void on_ode_message(int errnum, const char* msg, va_list ap) {
  if (g_ode_messages.fetch_add(1) == 0) {
    char buf[256];
    std::vsnprintf(buf, sizeof buf, msg, ap);
    std::lock_guard lock(g_first_mu);
    g_first_message = "ODE message " + std::to_string(errnum) + ": " + buf;
  }
}
}  // namespace

OdeMessages ode_messages() {
  std::lock_guard lock(g_first_mu);
  return {g_ode_messages.load(), g_first_message};
}

void ensure_ode_thread() {
  static std::once_flag once;
  std::call_once(once, [] {
    dInitODE2(0);
    dSetMessageHandler(&on_ode_message);
  });
  thread_local bool allocated = false;
  if (!allocated) {
    dAllocateODEDataForThread(dAllocateMaskAll);
    allocated = true;
  }
}

struct World::Impl {
  WorldConfig cfg;
  Rng babble_rng, ball_rng;
  // Declared first so it outlives the world that steps with it.
  std::unique_ptr<dxThreadingImplementation, ThreadingDeleter> threading;
  std::unique_ptr<dxWorld, WorldDeleter> world;
  std::unique_ptr<dxSpace, SpaceDeleter> space;
  std::unique_ptr<dxJointGroup, GroupDeleter> contacts;
  std::array<dBodyID, kJoints> bodies{};
  std::array<dGeomID, kJoints> geoms{};
  std::array<dJointID, kJoints> joints{};
  std::vector<Ball> balls;
  dGeomID floor = nullptr;
  JointVector target = kStart;
  std::uint64_t steps = 0, babble_steps = 1, ball_steps = 0;
  int dropped = 0, recycled = 0;
  std::uint64_t redrop_cursor = 0;
  double dt = 0.01;

  Impl(const WorldConfig& c, std::uint64_t seed, std::uint64_t babble_seed)
      : cfg(c), babble_rng(babble_seed, "world.babble"), ball_rng(seed, "world.balls") {}

  void build();
  void tick();
  void servo();
  void babble();
  void drop(Ball& b);
  void drop_ball();
  void settle_landed();
  static void near_callback(void* data, dGeomID o1, dGeomID o2);
};

namespace {

void validate(const WorldConfig& c) {
  auto bad = [](const std::string& what) { throw ConfigError("world config: " + what); };
  if (!(c.physics_hz >= 50 && c.physics_hz <= 1000)) bad("physics_hz must be in [50, 1000]");
  if (!(c.babble_period_s >= 1.0 / c.physics_hz && c.babble_period_s <= 3600))
    bad("babble_period_s must be in [one physics step, 3600]");
  if (!(c.ball_period_s == 0 || (c.ball_period_s >= 1.0 / c.physics_hz && c.ball_period_s <= 3600)))
    bad("ball_period_s must be 0 or in [one physics step, 3600]");
  if (c.max_balls < 0 || c.max_balls > 100) bad("max_balls must be in [0, 100]");
  if (!(c.ball_radius_m >= 0.005 && c.ball_radius_m <= 0.1))
    bad("ball_radius_m must be in [0.005, 0.1]");
  if (!(c.ball_drop_height_m >= 0.1 && c.ball_drop_height_m <= 3))
    bad("ball_drop_height_m must be in [0.1, 3]");
  if (!(c.max_joint_speed_deg_s >= 1 && c.max_joint_speed_deg_s <= 1000))
    bad("max_joint_speed_deg_s must be in [1, 1000]");
  if (c.image_width < 1 || c.image_height < 1) bad("image size must be positive");
  if (!(c.fov_y_deg >= 20 && c.fov_y_deg <= 90)) bad("fov_y_deg must be in [20, 90]");
}

}  // namespace

void World::Impl::build() {
  dt = 1.0 / cfg.physics_hz;
  babble_steps = std::max<std::uint64_t>(1, std::llround(cfg.babble_period_s * cfg.physics_hz));
  ball_steps = (cfg.ball_period_s > 0 && cfg.max_balls > 0)
                   ? std::max<std::uint64_t>(1, std::llround(cfg.ball_period_s * cfg.physics_hz))
                   : 0;

  // Without its own threading implementation every world steps through ODE's one global
  // self-threaded instance, whose fake mutexes assert when two threads step at once
  // (measured: "assertion failed in WaitWakeup() [threading_fake_sync.h]", 1 in 12 runs
  // of two concurrent worlds). One self-threaded implementation per world shares nothing.
  threading.reset(dThreadingAllocateSelfThreadedImplementation());
  world.reset(dWorldCreate());
  dWorldSetStepThreadingImplementation(
      world.get(), dThreadingImplementationGetFunctions(threading.get()), threading.get());
  space.reset(dSimpleSpaceCreate(nullptr));  // list order only: no address-dependent hashing
  contacts.reset(dJointGroupCreate(0));
  dWorldSetGravity(world.get(), 0, 0, -9.81);
  dWorldSetERP(world.get(), 0.2);
  dWorldSetCFM(world.get(), 1e-6);
  dWorldSetContactSurfaceLayer(world.get(), 0.001);
  dWorldSetContactMaxCorrectingVel(world.get(), 1.0);

  auto static_box = [&](const Vector3d& c, const Matrix3d& R, const Vector3d& half,
                        unsigned long cat, unsigned long coll) {
    dGeomID g = dCreateBox(space.get(), 2 * half.x(), 2 * half.y(), 2 * half.z());
    dGeomSetPosition(g, c.x(), c.y(), c.z());
    dMatrix3 m;
    to_ode(R, m);
    dGeomSetRotation(g, m);
    dGeomSetCategoryBits(g, cat);
    dGeomSetCollideBits(g, coll);
  };
  floor = dCreatePlane(space.get(), 0, 0, 1, 0);
  dGeomSetCategoryBits(floor, kCatStatic);
  dGeomSetCollideBits(floor, kCatArm | kCatBall);
  static_box(kTorsoCentre, Matrix3d::Identity(), kTorsoHalf, kCatTorso, kCatBall);
  for (const auto& bp : layout::board_poses())
    static_box(
        bp.p - 0.5 * layout::kBoardThickness * bp.R.col(2), bp.R,
        Vector3d(0.5 * layout::kBoardSize, 0.5 * layout::kBoardSize, 0.5 * layout::kBoardThickness),
        kCatStatic, kCatArm | kCatBall);

  // Bodies at the zero pose, where every hinge angle is 0 by construction.
  const auto& L = arm::links();
  for (int j = 0; j < kJoints; ++j) {
    dBodyID b = dBodyCreate(world.get());
    dMass m;
    Vector3d centre;
    dGeomID g = nullptr;
    if (L[j].shape == arm::Shape::Capsule) {
      const Vector3d d = L[j].b - L[j].a;
      const double len = d.norm();
      centre = 0.5 * (L[j].a + L[j].b);
      dMassSetCapsuleTotal(&m, L[j].mass, 3, L[j].radius, len);
      dMatrix3 R;
      to_ode(z_onto(d / len), R);
      dMassRotate(&m, R);
      g = dCreateCapsule(space.get(), L[j].radius, len);
      dGeomSetBody(g, b);
      dGeomSetOffsetRotation(g, R);
    } else {
      centre = L[j].a;
      dMassSetBoxTotal(&m, L[j].mass, 2 * L[j].b.x(), 2 * L[j].b.y(), 2 * L[j].b.z());
      g = dCreateBox(space.get(), 2 * L[j].b.x(), 2 * L[j].b.y(), 2 * L[j].b.z());
      dGeomSetBody(g, b);
    }
    dBodySetMass(b, &m);
    dBodySetPosition(b, centre.x(), centre.y(), centre.z());
    dGeomSetCategoryBits(g, kCatArm);
    dGeomSetCollideBits(g, kCatStatic | kCatBall);
    bodies[j] = b;
    geoms[j] = g;

    dJointID h = dJointCreateHinge(world.get(), nullptr);
    dJointAttach(h, b, L[j].parent < 0 ? nullptr : bodies[L[j].parent]);
    dJointSetHingeAnchor(h, L[j].anchor.x(), L[j].anchor.y(), L[j].anchor.z());
    dJointSetHingeAxis(h, L[j].axis.x(), L[j].axis.y(), L[j].axis.z());
    // The stops sit kStopMarginDeg outside the commanded range: a servo holding a target
    // at a limit (the wrist pitch at 0) would otherwise run a motor row and a stop row on
    // the same degree of freedom, a redundant pair that dWorldStep's LCP can resolve with
    // the motor at its force bound, flinging the light wrist link tens of degrees.
    dJointSetHingeParam(h, dParamLoStop, L[j].ratio * (kMin[j] - kStopMarginDeg) * kDeg);
    dJointSetHingeParam(h, dParamHiStop, L[j].ratio * (kMax[j] + kStopMarginDeg) * kDeg);
    dJointSetHingeParam(h, dParamStopERP, 0.8);
    dJointSetHingeParam(h, dParamStopCFM, 1e-8);
    dJointSetHingeParam(h, dParamFMax, L[j].fmax);
    dJointSetHingeParam(h, dParamVel, 0.0);
    joints[j] = h;
  }

  // Move every body rigidly to the start pose; the joints' relative frames stay valid.
  const auto T = arm::forward_kinematics(kStart);
  for (int j = 0; j < kJoints; ++j) {
    const dReal* p = dBodyGetPosition(bodies[j]);
    const Vector3d c = T[j] * Vector3d(p[0], p[1], p[2]);
    dBodySetPosition(bodies[j], c.x(), c.y(), c.z());
    dMatrix3 R;
    to_ode(T[j].linear(), R);
    dBodySetRotation(bodies[j], R);
  }
  babble();  // the first target, in effect from step 0
}

void World::Impl::servo() {
  const auto& L = arm::links();
  for (int j = 0; j < kJoints; ++j) {
    const double q = dJointGetHingeAngle(joints[j]) / kDeg / L[j].ratio;
    const double v = std::clamp(kServoGain * (target[j] - q), -cfg.max_joint_speed_deg_s,
                                cfg.max_joint_speed_deg_s);
    dJointSetHingeParam(joints[j], dParamVel, L[j].ratio * v * kDeg);
  }
}

void World::Impl::drop(Ball& b) {
  const double along = ball_rng.uniform(cfg.drop_along_m[0], cfg.drop_along_m[1]);
  const double across = ball_rng.uniform(cfg.drop_across_m[0], cfg.drop_across_m[1]);
  const Eigen::Vector2d xy = cfg.drop_frame == DropFrame::Base
                                 ? Eigen::Vector2d(along, across)
                                 : layout::from_heading(along, across);
  b.gray = static_cast<float>(ball_rng.uniform(0.1, 1.0));
  b.touched = -1.0;
  if (b.landed) {
    b.landed = false;
    dBodyEnable(b.body);
    dGeomSetCollideBits(b.geom, kBallCollides);
  }
  dBodySetPosition(b.body, xy.x(), xy.y(), cfg.ball_drop_height_m);
  dBodySetLinearVel(b.body, 0, 0, 0);
  dBodySetAngularVel(b.body, 0, 0, 0);
  dBodySetRotation(b.body, std::array<dReal, 12>{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0}.data());
}

void World::Impl::drop_ball() {
  if (static_cast<int>(balls.size()) < cfg.max_balls) {
    Ball b{dBodyCreate(world.get()), dCreateSphere(space.get(), cfg.ball_radius_m), 0.f, false,
           -1.0};
    dMass m;
    dMassSetSphereTotal(&m, kBallMass, cfg.ball_radius_m);
    dBodySetMass(b.body, &m);
    dBodySetAngularDamping(b.body, 0.005);
    dGeomSetBody(b.geom, b.body);
    dGeomSetCategoryBits(b.geom, kCatBall);
    dGeomSetCollideBits(b.geom, kBallCollides);
    balls.push_back(b);
    drop(balls.back());
  } else {
    // At the cap the oldest drop is re-dropped: slots were filled in order, so round robin.
    drop(balls[redrop_cursor++ % balls.size()]);
  }
  ++dropped;
}

void World::Impl::near_callback(void* data, dGeomID o1, dGeomID o2) {
  auto* self = static_cast<World::Impl*>(data);
  dBodyID b1 = dGeomGetBody(o1), b2 = dGeomGetBody(o2);
  if (b1 && b2 && dAreConnectedExcluding(b1, b2, dJointTypeContact)) return;
  dContact c[kMaxContacts];
  const int n = dCollide(o1, o2, kMaxContacts, &c[0].geom, sizeof(dContact));
  const bool ball = (dGeomGetCategoryBits(o1) | dGeomGetCategoryBits(o2)) & kCatBall;
  if (n > 0 && ball && self->cfg.landed == Landing::Rest &&
      (o1 == self->floor || o2 == self->floor)) {
    // A ball that reaches the floor rests there rest_after_s later (settle_landed); with 0 at
    // once, without bouncing.
    const dGeomID g = o1 == self->floor ? o2 : o1;
    Ball& b = *std::find_if(self->balls.begin(), self->balls.end(),
                            [g](const Ball& x) { return x.geom == g; });
    if (b.touched < 0) b.touched = static_cast<double>(self->steps) * self->dt;
    if (self->cfg.rest_after_s <= 0) {
      b.landed = true;
      return;
    }
  }
  for (int i = 0; i < n; ++i) {
    c[i].surface.mode = dContactSoftCFM | dContactApprox1 | (ball ? dContactBounce : 0);
    c[i].surface.mu = 0.6;
    c[i].surface.soft_cfm = 1e-5;
    c[i].surface.bounce = 0.6;
    c[i].surface.bounce_vel = 0.2;
    dJointID j = dJointCreateContact(self->world.get(), self->contacts.get(), &c[i]);
    dJointAttach(j, b1, b2);
  }
}

void World::Impl::settle_landed() {
  const double now = static_cast<double>(steps + 1) * dt;
  for (auto& b : balls) {
    if (b.touched >= 0 && now - b.touched >= cfg.rest_after_s - 1e-9) b.landed = true;
    if (!b.landed || !dBodyIsEnabled(b.body)) continue;
    dBodySetLinearVel(b.body, 0, 0, 0);
    dBodySetAngularVel(b.body, 0, 0, 0);
    const dReal* p = dBodyGetPosition(b.body);
    dBodySetPosition(b.body, p[0], p[1], cfg.ball_radius_m);  // on the floor, not in it
    dBodyDisable(b.body);
    // Nothing touches it any more: a disabled body that a contact joined to a moving one
    // would be woken by ODE and roll on.
    dGeomSetCollideBits(b.geom, 0);
  }
}

void World::Impl::babble() {
  // Joints 0-3 and 7-15 babble; the wrist (4-6) is held as in the original.
  for (int j = 0; j < kJoints; ++j)
    target[j] =
        (j >= 4 && j <= 6) ? kStart[j] : static_cast<float>(babble_rng.uniform(kMin[j], kMax[j]));
}

void World::Impl::tick() {
  if (ball_steps && steps % ball_steps == 0) drop_ball();
  servo();
  dSpaceCollide(space.get(), this, &near_callback);
  dWorldStep(world.get(), dt);
  dJointGroupEmpty(contacts.get());
  settle_landed();
  ++steps;
  // The next target is set as soon as the step before it ends, so a sample taken at a
  // babbling instant records the command that drives the motion from that frame on (the
  // paper's M(t) is the command applied at time t). Setting it at the start of the next
  // tick instead gave the same motion but recorded the old command on that frame.
  if (steps % babble_steps == 0) babble();
  // A ball that rolled away over the floor (out of the camera's view) comes back from above
  // at a new drop point; it is a recycled ball, not a scheduled drop. Resting balls stay
  // where they are, in view or not, until the cap re-drops them; only a ball that fell
  // through the floor is recycled then.
  const bool keep_region = cfg.landed == Landing::Roll;
  for (auto& b : balls) {
    if (b.landed) continue;
    const dReal* p = dBodyGetPosition(b.body);
    const Eigen::Vector2d h = layout::to_heading(Eigen::Vector2d(p[0], p[1]));
    if (p[2] < -0.1 ||
        (keep_region && (h.x() < layout::kKeepAlong0 || h.x() > layout::kKeepAlong1 ||
                         std::abs(h.y()) > layout::kKeepAcross))) {
      drop(b);
      ++recycled;
    }
  }
}

World::World(const WorldConfig& cfg, std::uint64_t episode_seed)
    : World(cfg, episode_seed, episode_seed) {}

World::World(const WorldConfig& cfg, std::uint64_t episode_seed, std::uint64_t babble_seed) {
  validate(cfg);
  ensure_ode_thread();
  auto impl = std::make_unique<Impl>(cfg, episode_seed, babble_seed);
  impl->build();
  impl_ = impl.release();
}

World::~World() { delete impl_; }

void World::advance_to(double t) {
  if (!std::isfinite(t) || t > 1e7)
    throw InputError("World::advance_to: bad time " + std::to_string(t));
  const double hz = impl_->cfg.physics_hz;
  while (static_cast<double>(impl_->steps) / hz < t - 1e-9) impl_->tick();
  for (int j = 0; j < kJoints; ++j)
    if (!std::isfinite(dJointGetHingeAngle(impl_->joints[j])))
      throw PhysicsError("World: physics diverged at t = " + std::to_string(time()));
}

double World::time() const { return static_cast<double>(impl_->steps) / impl_->cfg.physics_hz; }
std::uint64_t World::steps() const { return impl_->steps; }

JointVector World::joints_deg() const {
  JointVector q;
  const auto& L = arm::links();
  for (int j = 0; j < kJoints; ++j)
    q[j] = static_cast<float>(dJointGetHingeAngle(impl_->joints[j]) / kDeg / L[j].ratio);
  return q;
}

JointVector World::command_deg() const { return impl_->target; }

void World::set_command_deg(const JointVector& target) {
  for (int j = 0; j < kJoints; ++j) {
    if (!std::isfinite(target[j])) throw InputError("World::set_command_deg: non-finite target");
    impl_->target[j] = std::clamp(target[j], kMin[j], kMax[j]);
  }
}

int World::balls_alive() const { return static_cast<int>(impl_->balls.size()); }
int World::balls_dropped() const { return impl_->dropped; }
int World::balls_recycled() const { return impl_->recycled; }
int World::balls_landed() const {
  return static_cast<int>(std::count_if(impl_->balls.begin(), impl_->balls.end(),
                                        [](const Ball& b) { return b.landed; }));
}

scene::Scene World::background_scene(const WorldConfig&) {
  scene::Scene s;
  add_static_scene(s);
  return s;
}

scene::Scene World::scene() const {
  scene::Scene s = background_scene(impl_->cfg);
  const auto& L = arm::links();
  for (int j = 0; j < kJoints; ++j) {
    const auto id = static_cast<std::uint16_t>(scene::kIdArmFirst + j);
    const float gray = j >= 6 ? kHandGray : kArmGray;
    if (L[j].shape == arm::Shape::Box) {
      s.boxes.push_back(scene::Box{geom_pose(impl_->geoms[j]), L[j].b, gray, id});
    } else {
      s.capsules.push_back(scene::Capsule{geom_pose(impl_->geoms[j]), L[j].radius,
                                          0.5 * (L[j].b - L[j].a).norm(), gray, id});
    }
  }
  for (std::size_t i = 0; i < impl_->balls.size(); ++i) {
    const dReal* p = dBodyGetPosition(impl_->balls[i].body);
    s.spheres.push_back(scene::Sphere{Vector3d(p[0], p[1], p[2]), impl_->cfg.ball_radius_m,
                                      impl_->balls[i].gray,
                                      static_cast<std::uint16_t>(scene::kIdBallFirst + i)});
  }
  return s;
}

scene::Camera World::camera(const WorldConfig& cfg) {
  scene::Camera c;
  c.pose = layout::camera_pose();
  c.fov_y_deg = cfg.fov_y_deg;
  return c;
}

}  // namespace efference::sim
