// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// Scripted pilots (core/pilot.h), flown on a point-mass plant that applies the command through
// the exact thrust direction of eq. (3), a = R(φ, θ, ψ)·e₃·F/m − g·e₃ with F from eq. (13), an
// optional first-order attitude lag, and a floor at z = 0 that stops falling. There is no
// rectifier: GIVEN the unconstrained plant, WHEN each profile flies, THEN it does what its
// documentation says (pushes out of the safe set, rams the obstacle, laps the tube, or stays
// well inside), deterministically, within the stick limits, quantised and sample-and-held.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <new>
#include <string>
#include <vector>

#include "cbf_teleop/core/attitude_map.h"
#include "cbf_teleop/core/thrust_map.h"
#include "cbf_teleop/sim/pilot.h"
#include "cbf_teleop/sim/scene_walls.h"
#include "cbf_teleop/sim/yawing_slammer.h"
#include "scenarios.h"

// Counts heap allocations while g_count_allocations is set (this test binary only), to check
// that Pilot::update() does not allocate.
namespace {
bool g_count_allocations = false;
long g_allocations = 0;
}  // namespace

void* operator new(std::size_t size) {
  if (g_count_allocations) ++g_allocations;
  void* p = std::malloc(size == 0 ? 1 : size);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace cbf_teleop {
namespace {

constexpr double kMass_kg = 0.033;
constexpr double kPlantStep_s = 0.002;

const PilotProfile kProfiles[] = {
    PilotProfile::kWallPusher, PilotProfile::kNovice,         PilotProfile::kCircler,
    PilotProfile::kRammer,     PilotProfile::kExpert,         PilotProfile::kBangBang,
    PilotProfile::kScript,     PilotProfile::kTrimmingExpert, PilotProfile::kYawingSlammer};
const PilotSceneKind kScenes[] = {PilotSceneKind::kBox, PilotSceneKind::kTube,
                                  PilotSceneKind::kObstacle};

/// Point mass with the exact thrust direction, an attitude lag and a floor.
struct Plant {
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  // of the last step
  double yaw = 0.0, roll = 0.0, pitch = 0.0;
  double lag_s = 0.0;  // attitude time constant; 0 = instantaneous
  Eigen::Vector3d disturbance_mps2 = Eigen::Vector3d::Zero();  // A steady drift (trim, wind).

  PilotObservation observe() const {
    PilotObservation o;
    o.position_m = r;
    o.velocity_mps = v;
    o.yaw_rad = yaw;
    return o;
  }

  void step(const CrazyflieCommand& c, const ThrustMapParams& map, double dt) {
    if (lag_s > 0.0) {
      roll += (c.roll_rad - roll) * dt / lag_s;
      pitch += (c.pitch_rad - pitch) * dt / lag_s;
    } else {
      roll = c.roll_rad;
      pitch = c.pitch_rad;
    }
    const double thrust_n = c.thrust_pwm > 0.0 ? pwmToThrust(map, c.thrust_pwm) : 0.0;
    a = rotationZxy(roll, pitch, yaw) * Eigen::Vector3d(0.0, 0.0, thrust_n / kMass_kg) -
        Eigen::Vector3d(0.0, 0.0, kGravity_mps2) + disturbance_mps2;
    v += a * dt;
    r += v * dt;
    yaw += c.yaw_rate_radps * dt;
    if (r.z() <= 0.0) {  // The floor: rests, no sliding.
      r.z() = 0.0;
      if (v.z() < 0.0) v.setZero();
    }
  }

  void teleport(const Eigen::Vector3d& position) {
    r = position;
    v.setZero();
  }
};

Eigen::Vector3d startFor(PilotSceneKind kind) { return test::simStartPoint(toString(kind)); }

PilotParams paramsFor(PilotProfile profile, PilotSceneKind kind, std::uint64_t seed = 1) {
  PilotParams p = crazyfliePilotParams(profile, paperPilotScene(kind), seed);
  // A 10 s script, flown cyclically (the bang_bang sticks of the same seed).
  if (profile == PilotProfile::kScript) p.script = bangBangScript(seed, 10.0);
  return p;
}

/// Calls the pilot every plant step, like a lock-step simulation; `each` sees every step.
using StepFn = std::function<void(double t, const PilotOutput&, Plant*)>;
void fly(Pilot* pilot, Plant* plant, double duration_s, const StepFn& each = nullptr) {
  const int steps = static_cast<int>(std::lround(duration_s / kPlantStep_s));
  for (int k = 0; k < steps; ++k) {
    const double t = k * kPlantStep_s;
    const PilotOutput out = pilot->update(t, plant->observe());
    if (each) each(t, out, plant);
    plant->step(out.command, pilot->params().thrust_map, kPlantStep_s);
  }
}

bool sameOutput(const PilotOutput& a, const PilotOutput& b) {
  return a.command.roll_rad == b.command.roll_rad && a.command.pitch_rad == b.command.pitch_rad &&
         a.command.yaw_rate_radps == b.command.yaw_rate_radps &&
         a.command.thrust_pwm == b.command.thrust_pwm && a.arm == b.arm && a.disarm == b.disarm &&
         a.emergency == b.emergency && a.phase == b.phase;
}

/// Flies `a` on `plant_a` and `b` on `plant_b` side by side for `steps` plant steps, as fly()
/// does; returns on how many steps their outputs differed. `each_a` sees every output of `a`.
int flySideBySide(Pilot* a, Plant* plant_a, Pilot* b, Plant* plant_b, int steps,
                  const std::function<void(const PilotOutput&)>& each_a = nullptr) {
  int differing = 0;
  for (int k = 0; k < steps; ++k) {
    const double t = k * kPlantStep_s;
    const PilotOutput oa = a->update(t, plant_a->observe());
    const PilotOutput ob = b->update(t, plant_b->observe());
    if (!sameOutput(oa, ob)) ++differing;
    if (each_a) each_a(oa);
    plant_a->step(oa.command, a->params().thrust_map, kPlantStep_s);
    plant_b->step(ob.command, b->params().thrust_map, kPlantStep_s);
  }
  return differing;
}

bool isWholeSteps(double value, double full, double resolution) {
  const double steps = value / full / resolution;
  return std::fabs(steps - std::round(steps)) < 1e-6;
}

double obstacleClearanceDistance(const PilotScene& s, const Eigen::Vector3d& r) {
  // Distance to the obstacle grown by its clearance on every axis, which contains the
  // clearance surface: a lower bound on the distance to that surface.
  const Eigen::Vector3d over = (r - s.obstacle_center_m).cwiseAbs() - s.obstacle_half_extents_m -
                               Eigen::Vector3d::Constant(s.obstacle_clearance_m);
  return over.maxCoeff() > 0.0 ? over.cwiseMax(0.0).norm() : over.maxCoeff();
}

// ------------------------------------------------------------------------------------------

TEST(PilotNames, RoundTripAndRejectUnknown) {
  for (PilotProfile p : kProfiles) {
    PilotProfile parsed = PilotProfile::kExpert;
    ASSERT_TRUE(parsePilotProfile(toString(p), &parsed)) << toString(p);
    EXPECT_EQ(parsed, p);
  }
  for (PilotSceneKind k : kScenes) {
    PilotSceneKind parsed = PilotSceneKind::kBox;
    ASSERT_TRUE(parsePilotSceneKind(toString(k), &parsed)) << toString(k);
    EXPECT_EQ(parsed, k);
  }
  EXPECT_STREQ(toString(PilotProfile::kWallPusher), "wall_pusher");
  PilotProfile untouched = PilotProfile::kNovice;
  EXPECT_FALSE(parsePilotProfile("Expert", &untouched));
  EXPECT_FALSE(parsePilotProfile("", &untouched));
  EXPECT_EQ(untouched, PilotProfile::kNovice);
  EXPECT_FALSE(parsePilotProfile("expert", nullptr));
  PilotSceneKind kind = PilotSceneKind::kTube;
  EXPECT_FALSE(parsePilotSceneKind("cube", &kind));
  EXPECT_EQ(kind, PilotSceneKind::kTube);
  EXPECT_STREQ(toString(PilotPhase::kTakeoff), "takeoff");
}

TEST(PilotParams, DefaultsValidZeroStructReportsEveryKey) {
  for (PilotProfile p : kProfiles) {
    for (PilotSceneKind k : kScenes) {
      const std::vector<std::string> errors = paramsFor(p, k).validate();
      EXPECT_TRUE(errors.empty()) << toString(p) << " " << toString(k) << ": " << errors[0];
    }
  }
  const std::vector<std::string> errors = PilotParams().validate();
  for (const char* key :
       {"rate_hz:", "stick_resolution:", "max_tilt_rad:", "max_yaw_rate_radps:", "mass_kg:",
        "thrust_map.", "thrust_pwm_max:", "duration_s:", "scene.box_max_m:", "flight_height_m:"}) {
    bool found = false;
    for (const std::string& e : errors) found = found || e.rfind(key, 0) == 0;
    EXPECT_TRUE(found) << key;
  }
}

TEST(PilotParams, RejectsBadValuesByName) {
  auto expectError = [](const PilotParams& p, const std::string& key) {
    const std::vector<std::string> errors = p.validate();
    bool found = false;
    for (const std::string& e : errors) found = found || e.rfind(key + ":", 0) == 0;
    EXPECT_TRUE(found) << key;
  };
  PilotParams p = paramsFor(PilotProfile::kNovice, PilotSceneKind::kObstacle);
  p.reaction_time_s = 0.5;
  p.rate_hz = 500.0;  // 1.5 · 0.5 · 500 samples do not fit the history.
  expectError(p, "reaction_time_s");
  p = paramsFor(PilotProfile::kNovice, PilotSceneKind::kObstacle);
  p.scene.obstacle_clearance_m = 0.85;  // Touches the walls: no way around it.
  expectError(p, "scene.obstacle_half_extents_m");
  p = paramsFor(PilotProfile::kNovice, PilotSceneKind::kTube);
  p.scene.tube_outer_radius_m = 0.5;
  expectError(p, "scene.tube_outer_radius_m");
  p = paramsFor(PilotProfile::kNovice, PilotSceneKind::kBox);
  p.flight_height_m = 1.2;
  expectError(p, "flight_height_m");
  p = paramsFor(PilotProfile::kNovice, PilotSceneKind::kBox);
  p.mass_kg = 0.06;  // Cannot hover on 60000 PWM.
  expectError(p, "thrust_pwm_max");
  p = paramsFor(PilotProfile::kNovice, PilotSceneKind::kBox);
  p.duration_s = std::nan("");
  expectError(p, "duration_s");
  p.duration_s = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(p.validate().empty());
}

TEST(Pilot, InvalidParamsGiveAnInertPilot) {
  Pilot pilot{PilotParams()};
  EXPECT_FALSE(pilot.valid());
  for (double t : {0.0, 3.0, 10.0}) {
    const PilotOutput out = pilot.update(t, PilotObservation());
    EXPECT_EQ(out.command.thrust_pwm, 0.0);
    EXPECT_FALSE(out.arm || out.disarm || out.emergency);
  }
}

// GIVEN the same seed WHEN two pilots fly two identical plants for 30 s THEN every output is
// bit-identical, and reset() replays the same run; different seeds give different novices.
TEST(Pilot, DeterministicForASeed) {
  for (PilotProfile profile : kProfiles) {
    const PilotParams params = paramsFor(profile, PilotSceneKind::kTube, 7);
    Pilot a(params), b(params);
    Plant pa, pb;
    pa.r = pb.r = startFor(PilotSceneKind::kTube);
    std::vector<PilotOutput> first;
    const int steps = static_cast<int>(30.0 / kPlantStep_s);
    const int mismatches = flySideBySide(&a, &pa, &b, &pb, steps, [&](const PilotOutput& o) {
      if (o.new_sample) first.push_back(o);
    });
    EXPECT_EQ(mismatches, 0) << toString(profile);
    EXPECT_EQ(pa.r, pb.r) << toString(profile);

    a.reset();
    Plant pc;
    pc.r = startFor(PilotSceneKind::kTube);
    size_t i = 0;
    int replay_mismatches = 0;
    for (int k = 0; k < steps; ++k) {
      const PilotOutput o = a.update(k * kPlantStep_s, pc.observe());
      if (o.new_sample && (i >= first.size() || !sameOutput(o, first[i++]))) ++replay_mismatches;
      pc.step(o.command, params.thrust_map, kPlantStep_s);
    }
    EXPECT_EQ(replay_mismatches, 0) << toString(profile);
    EXPECT_EQ(i, first.size());
  }

  Pilot n1(paramsFor(PilotProfile::kNovice, PilotSceneKind::kBox, 1));
  Pilot n2(paramsFor(PilotProfile::kNovice, PilotSceneKind::kBox, 2));
  Plant p1, p2;
  const int steps = static_cast<int>(30.0 / kPlantStep_s);
  const int differing = flySideBySide(&n1, &p1, &n2, &p2, steps);
  EXPECT_GT(differing, steps / 2);
  EXPECT_GT((p1.r - p2.r).norm(), 0.05);
}

// Every output of every profile in every scene is finite, within the stick limits and a whole
// number of gamepad steps.
TEST(Pilot, OutputsFiniteLimitedQuantised) {
  for (PilotProfile profile : kProfiles) {
    for (PilotSceneKind kind : kScenes) {
      PilotParams params = paramsFor(profile, kind, 3);
      params.duration_s = 50.0;  // Includes the landing.
      Pilot pilot(params);
      Plant plant;
      plant.r = startFor(kind);
      plant.lag_s = 0.1;
      int bad = 0, unquantised = 0;
      double max_tilt = 0.0, max_thrust = 0.0;
      fly(&pilot, &plant, 60.0, [&](double, const PilotOutput& out, Plant*) {
        const CrazyflieCommand& c = out.command;
        if (!(std::isfinite(c.roll_rad) && std::isfinite(c.pitch_rad) &&
              std::isfinite(c.yaw_rate_radps) && std::isfinite(c.thrust_pwm)) ||
            std::fabs(c.roll_rad) > params.max_tilt_rad ||
            std::fabs(c.pitch_rad) > params.max_tilt_rad ||
            std::fabs(c.yaw_rate_radps) > params.max_yaw_rate_radps || c.thrust_pwm < 0.0 ||
            c.thrust_pwm > params.thrust_pwm_max || out.emergency) {
          ++bad;
        }
        const double res = params.stick_resolution;
        if (!isWholeSteps(c.roll_rad, params.max_tilt_rad, res) ||
            !isWholeSteps(c.pitch_rad, params.max_tilt_rad, res) ||
            !isWholeSteps(c.yaw_rate_radps, params.max_yaw_rate_radps, res) ||
            !isWholeSteps(c.thrust_pwm, params.thrust_pwm_max, res)) {
          ++unquantised;
        }
        max_tilt = std::max({max_tilt, std::fabs(c.roll_rad), std::fabs(c.pitch_rad)});
        max_thrust = std::max(max_thrust, c.thrust_pwm);
      });
      const std::string what = std::string(toString(profile)) + " " + toString(kind);
      EXPECT_EQ(bad, 0) << what;
      EXPECT_EQ(unquantised, 0) << what;
      EXPECT_GT(max_thrust, 0.5 * params.thrust_pwm_max) << what;  // It flew.
      if (profile == PilotProfile::kWallPusher || profile == PilotProfile::kRammer ||
          profile == PilotProfile::kBangBang || profile == PilotProfile::kScript) {
        EXPECT_EQ(max_tilt, params.max_tilt_rad) << what;  // Full stick is exactly full.
      }
    }
  }
}

// GIVEN calls at 1 kHz (and at jittered times) THEN a new sample appears exactly at the first call
// at or after each tick t0 + k/rate_hz, and the output is constant in between.
TEST(Pilot, SampleAndHoldAtRate) {
  PilotParams params = paramsFor(PilotProfile::kNovice, PilotSceneKind::kBox, 5);
  Pilot pilot(params);
  Plant plant;
  const double t0 = 12.3;  // Any origin.
  PilotOutput held;
  int samples = 0, changed_without_sample = 0, wrong_tick = 0;
  for (int k = 0; k < 20000; ++k) {  // 20 s at 1 kHz.
    const double t = t0 + k * 1e-3;
    const PilotOutput out = pilot.update(t, plant.observe());
    if (out.new_sample) {
      ++samples;
      if (k % 20 != 0) ++wrong_tick;  // 50 Hz = every 20th call.
    } else if (!sameOutput(out, held)) {
      ++changed_without_sample;
    }
    held = out;
    plant.step(out.command, params.thrust_map, 1e-3);
  }
  EXPECT_EQ(samples, 1000);
  EXPECT_EQ(wrong_tick, 0);
  EXPECT_EQ(changed_without_sample, 0);

  // Going back in time returns the held sample.
  const PilotOutput back = pilot.update(t0 + 5.0, plant.observe());
  EXPECT_FALSE(back.new_sample);
  EXPECT_TRUE(sameOutput(back, held));

  // Jittered calls: one new sample per tick crossed, skipped ticks caught up.
  pilot.reset();
  double t = 100.0;
  const double first = t + 0.045;  // The first call defines t = 0.
  std::int64_t last_tick = -1;
  int jitter_errors = 0;
  for (int k = 0; k < 3000; ++k) {
    t += (k % 7 == 0) ? 0.045 : 0.0031 * (1 + k % 5);  // Sometimes skips two ticks.
    const std::int64_t tick = static_cast<std::int64_t>(std::floor((t - first) * 50.0 + 1e-6));
    const PilotOutput out = pilot.update(t, plant.observe());
    if (out.new_sample != (tick > last_tick)) ++jitter_errors;
    last_tick = std::max(last_tick, tick);
  }
  EXPECT_EQ(jitter_errors, 0);
}

// Every profile idles, presses arm at 1 s and 2 s for 0.2 s with zero thrust, takes off at 2.5 s
// and is at the flight height 4 s after the first press, without overshooting the ceiling.
TEST(Pilot, ArmPulsesAndTakeoff) {
  for (PilotProfile profile : kProfiles) {
    for (PilotSceneKind kind : kScenes) {
      const PilotParams params = paramsFor(profile, kind, 11);
      Pilot pilot(params);
      Plant plant;
      plant.r = startFor(kind);
      plant.lag_s = 0.1;
      const std::string what = std::string(toString(profile)) + " " + toString(kind);
      int arm_errors = 0, thrust_before_takeoff = 0, presses = 0;
      bool was_pressed = false;
      double z_at_5 = -1.0, z_max_takeoff = 0.0, drift = 0.0;
      fly(&pilot, &plant, kPilotFlightStart_s, [&](double t, const PilotOutput& out, Plant* p) {
        const bool expect_arm =
            (t >= 1.0 - 1e-9 && t < 1.2 - 1e-9) || (t >= 2.0 - 1e-9 && t < 2.2 - 1e-9);
        if (out.arm != expect_arm || out.disarm) ++arm_errors;
        if (out.arm && !was_pressed) ++presses;
        was_pressed = out.arm;
        if (t < kPilotTakeoffStart_s && out.command.thrust_pwm != 0.0) ++thrust_before_takeoff;
        if (std::fabs(t - 5.0) < 0.5 * kPlantStep_s) z_at_5 = p->r.z();
        z_max_takeoff = std::max(z_max_takeoff, p->r.z());
        drift = std::max(drift, (p->r - startFor(kind)).head<2>().norm());
        const PilotPhase expected = t < 1.0                    ? PilotPhase::kIdle
                                    : t < kPilotTakeoffStart_s ? PilotPhase::kArming
                                                               : PilotPhase::kTakeoff;
        if (std::fmod(t + 1e-9, 0.02) < 1e-6 && out.phase != expected) ++arm_errors;
      });
      EXPECT_EQ(arm_errors, 0) << what;
      EXPECT_EQ(presses, 2) << what;
      EXPECT_EQ(thrust_before_takeoff, 0) << what;
      EXPECT_NEAR(z_at_5, params.flight_height_m, 0.1) << what;
      EXPECT_LT(z_max_takeoff, 0.95) << what;
      EXPECT_LT(drift, 0.3) << what;
    }
  }
}

// GIVEN the unconstrained plant put at rest at the home point at the start of every push
// (where a rectifier would have kept it) THEN each wall_pusher push leaves the safe set through
// the face, corner, floor or ceiling it aims at.
TEST(WallPusher, PushesOutOfEverySafeSetInEachDirection) {
  for (PilotSceneKind kind : kScenes) {
    PilotParams params = paramsFor(PilotProfile::kWallPusher, kind, 2);
    params.duration_s = 1000.0;
    const PilotScene& s = params.scene;
    Pilot pilot(params);
    const int n = pilot.numManoeuvres();
    EXPECT_EQ(n, kind == PilotSceneKind::kBox ? 26 : 50) << toString(kind);
    std::vector<int> pushed(n, 0), escaped(n, 0);
    Plant plant;
    plant.r = startFor(kind);
    bool was_pushing = false;
    fly(&pilot, &plant, kPilotFlightStart_s + pilot.manoeuvreCycle_s() - 0.1,
        [&](double, const PilotOutput& out, Plant* p) {
          if (out.pushing && !was_pushing) {
            ASSERT_GE(out.manoeuvre, 0);
            ASSERT_LT(out.manoeuvre, n);
            ++pushed[out.manoeuvre];
            p->teleport(out.aim_m);
          }
          was_pushing = out.pushing;
          if (!out.pushing) return;
          const Eigen::Vector2d d = out.push_direction.head<2>();
          const int mode = static_cast<int>(out.push_direction.z());
          const Eigen::Vector3d& r = p->r;
          bool out_horizontally = true;
          if (d.squaredNorm() > 0.0 && mode >= 0) {
            const Eigen::Vector2d home = out.aim_m.head<2>();
            if (kind == PilotSceneKind::kTube) {
              const double rho = r.head<2>().norm();
              const bool outward = d.dot(home) > 0.0;
              out_horizontally =
                  outward ? rho > s.tube_outer_radius_m : rho < s.tube_inner_radius_m;
            } else {
              const bool inward = kind == PilotSceneKind::kObstacle &&
                                  d.dot(s.obstacle_center_m.head<2>() - home) > 0.0;
              if (inward) {
                out_horizontally = obstacleClearanceDistance(s, r) < 0.0;
              } else {
                for (int i = 0; i < 2; ++i) {
                  if (d[i] > 1e-9) out_horizontally = out_horizontally && r[i] > s.box_max_m[i];
                  if (d[i] < -1e-9) out_horizontally = out_horizontally && r[i] < s.box_min_m[i];
                }
              }
            }
          }
          const bool out_vertically = mode > 0   ? r.z() > s.box_max_m.z()
                                      : mode < 0 ? r.z() < s.box_min_m.z()
                                                 : true;
          if (out_horizontally && out_vertically) escaped[out.manoeuvre] = 1;
        });
    for (int i = 0; i < n; ++i) {
      EXPECT_EQ(pushed[i], 1) << toString(kind) << " manoeuvre " << i;
      EXPECT_EQ(escaped[i], 1) << toString(kind) << " manoeuvre " << i;
    }
  }
}

// GIVEN the unconstrained plant at rest at each station THEN every rammer run enters the keep-out
// region: the physical obstacle box, the tube's inner cylinder, or beyond the box face.
TEST(Rammer, DrivesIntoTheKeepOutRegionFromEightDirections) {
  for (PilotSceneKind kind : kScenes) {
    PilotParams params = paramsFor(PilotProfile::kRammer, kind, 4);
    params.duration_s = 1000.0;
    const PilotScene& s = params.scene;
    Pilot pilot(params);
    ASSERT_EQ(pilot.numManoeuvres(), 8);
    std::vector<int> rams(8, 0), hits(8, 0);
    std::vector<Eigen::Vector2d> directions(8, Eigen::Vector2d::Zero());
    Plant plant;
    plant.r = startFor(kind);
    bool was_pushing = false;
    fly(&pilot, &plant, kPilotFlightStart_s + pilot.manoeuvreCycle_s() - 0.1,
        [&](double, const PilotOutput& out, Plant* p) {
          if (out.pushing && !was_pushing) {
            ++rams[out.manoeuvre];
            directions[out.manoeuvre] = out.push_direction.head<2>();
            p->teleport(out.aim_m);
          }
          was_pushing = out.pushing;
          if (!out.pushing) return;
          const Eigen::Vector3d& r = p->r;
          bool hit = false;
          if (kind == PilotSceneKind::kObstacle) {
            const Eigen::Vector3d rel = (r - s.obstacle_center_m).cwiseAbs();
            hit = (rel - s.obstacle_half_extents_m).maxCoeff() < 0.0;  // Inside the real box.
          } else if (kind == PilotSceneKind::kTube) {
            hit = r.head<2>().norm() < s.tube_inner_radius_m;
          } else {
            hit = (r.head<2>() - s.box_max_m.head<2>()).maxCoeff() > 0.0 ||
                  (s.box_min_m.head<2>() - r.head<2>()).maxCoeff() > 0.0;
          }
          if (hit) hits[out.manoeuvre] = 1;
        });
    for (int i = 0; i < 8; ++i) {
      EXPECT_EQ(rams[i], 1) << toString(kind) << " ram " << i;
      EXPECT_EQ(hits[i], 1) << toString(kind) << " ram " << i;
      for (int j = 0; j < i; ++j) {
        EXPECT_LT(directions[i].dot(directions[j]), 0.9) << "rams " << i << ", " << j;
      }
    }
  }
}

// The circler goes around the tube axis: more than one lap within 30 s, for several seeds.
TEST(Circler, LapsTheTube) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const PilotParams params = paramsFor(PilotProfile::kCircler, PilotSceneKind::kTube, seed);
    Pilot pilot(params);
    Plant plant;
    plant.r = startFor(PilotSceneKind::kTube);
    plant.lag_s = 0.1;
    double angle = 0.0, previous = std::atan2(plant.r.y(), plant.r.x());
    double max_speed = 0.0;
    fly(&pilot, &plant, 30.0, [&](double, const PilotOutput&, Plant* p) {
      const double now = std::atan2(p->r.y(), p->r.x());
      angle += std::remainder(now - previous, 2.0 * M_PI);
      previous = now;
      max_speed = std::max(max_speed, p->v.head<2>().norm());
    });
    EXPECT_GT(std::fabs(angle), 2.0 * M_PI) << "seed " << seed;
    EXPECT_GT(max_speed, 0.8) << "seed " << seed;
    EXPECT_LT(max_speed, 3.0) << "seed " << seed;  // Laps, not a runaway.
  }
}

// The expert flies 60 s in each scene, with and without attitude lag, and stays ≥ 0.2 m from the
// box walls (≥ 0.1 m from floor and ceiling: the box is 0.4 m tall), within 0.05 m of the tube
// annulus' middle band, and ≥ 0.3 m outside the obstacle grown by its clearance; slowly.
TEST(Expert, StaysWellInsideOnItsOwn) {
  for (PilotSceneKind kind : kScenes) {
    for (double lag_s : {0.0, 0.1}) {
      for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        const PilotParams params = paramsFor(PilotProfile::kExpert, kind, seed);
        const PilotScene& s = params.scene;
        Pilot pilot(params);
        Plant plant;
        plant.r = startFor(kind);
        plant.lag_s = lag_s;
        double wall = 1e9, vertical = 1e9, obstacle = 1e9, rho_lo = 1e9, rho_hi = 0.0;
        double speed = 0.0, accel = 0.0;
        fly(&pilot, &plant, 60.0, [&](double, const PilotOutput& out, Plant* p) {
          const Eigen::Vector3d& r = p->r;
          if (out.phase == PilotPhase::kTakeoff || out.phase == PilotPhase::kFlying) {
            if (kind == PilotSceneKind::kTube) {
              const double rho = (r.head<2>() - s.tube_center_xy_m).norm();
              rho_lo = std::min(rho_lo, rho);
              rho_hi = std::max(rho_hi, rho);
            } else {
              wall = std::min({wall, r.x() - s.box_min_m.x(), s.box_max_m.x() - r.x(),
                               r.y() - s.box_min_m.y(), s.box_max_m.y() - r.y()});
            }
            if (kind == PilotSceneKind::kObstacle) {
              obstacle = std::min(obstacle, obstacleClearanceDistance(s, r));
            }
          }
          if (out.phase == PilotPhase::kFlying) {
            vertical = std::min({vertical, r.z() - s.box_min_m.z(), s.box_max_m.z() - r.z()});
            speed = std::max(speed, p->v.norm());
            accel = std::max(accel, p->a.head<2>().norm());
          }
        });
        const std::string what = std::string(toString(kind)) + " lag " + std::to_string(lag_s) +
                                 " seed " + std::to_string(seed);
        if (kind == PilotSceneKind::kTube) {
          EXPECT_GE(rho_lo, s.tube_inner_radius_m + 0.05) << what;
          EXPECT_LE(rho_hi, s.tube_outer_radius_m - 0.05) << what;
        } else {
          EXPECT_GE(wall, 0.2) << what;
        }
        if (kind == PilotSceneKind::kObstacle) {
          EXPECT_GE(obstacle, 0.3) << what;
        }
        EXPECT_GE(vertical, 0.1) << what;
        EXPECT_LE(speed, 0.4) << what;
        EXPECT_LE(accel, 1.0) << what;
      }
    }
  }
}

// GIVEN a steady drift of 0.34 m/s² (a 2° trim) along x, then along y WHEN the expert and the
// trimming expert fly their path for 60 s THEN the expert sits off its path by about drift/Kp
// (the mean of position − aim over the last 30 s, a bias: the lag behind the moving aim averages
// out over the loop), while the trimming expert's trim takes the drift out, and once it has
// learnt it (15 s) it stays as far inside as the expert does.
TEST(TrimmingExpert, TakesOutASteadyDrift) {
  for (PilotSceneKind kind : kScenes) {
    for (const Eigen::Vector3d& drift :
         {Eigen::Vector3d(0.34, 0.0, 0.0), Eigen::Vector3d(0.0, -0.34, 0.0)}) {
      double mean_error[2] = {0.0, 0.0};
      double wall = 1e9;
      for (int trimming = 0; trimming < 2; ++trimming) {
        const PilotProfile profile =
            trimming ? PilotProfile::kTrimmingExpert : PilotProfile::kExpert;
        const PilotParams params = paramsFor(profile, kind, 2);
        const PilotScene& s = params.scene;
        Pilot pilot(params);
        Plant plant;
        plant.r = startFor(kind);
        plant.lag_s = 0.1;
        plant.disturbance_mps2 = drift;
        Eigen::Vector2d sum = Eigen::Vector2d::Zero();
        int n = 0;
        fly(&pilot, &plant, kPilotFlightStart_s + 60.0,
            [&](double t, const PilotOutput& out, Plant* p) {
              if (out.phase != PilotPhase::kFlying) return;
              if (t > kPilotFlightStart_s + 30.0) {
                sum += p->r.head<2>() - out.aim_m.head<2>();
                ++n;
              }
              if (trimming && kind != PilotSceneKind::kTube && t > kPilotFlightStart_s + 15.0) {
                wall = std::min({wall, p->r.x() - s.box_min_m.x(), s.box_max_m.x() - p->r.x(),
                                 p->r.y() - s.box_min_m.y(), s.box_max_m.y() - p->r.y()});
              }
            });
        mean_error[trimming] = (sum / std::max(1, n)).norm();
      }
      const std::string what = std::string(toString(kind)) + " drift " + std::to_string(drift.x()) +
                               ", " + std::to_string(drift.y());
      std::printf("[ trimming ] %s: mean offset from the aim, expert %.3f m, trimming %.3f m\n",
                  what.c_str(), mean_error[0], mean_error[1]);
      EXPECT_GT(mean_error[0], 0.1) << what;  // 0.34 / Kp = 0.17 m.
      EXPECT_LT(mean_error[1], 0.02) << what;
      if (kind != PilotSceneKind::kTube) {
        EXPECT_GE(wall, 0.15) << what;
      }
    }
  }
}

// The trimming expert sees through perception noise: GIVEN two seeds (two noise streams) THEN the
// vehicle keeps to its path: within 6 cm on average of the plan of now (it lags it by its
// reaction time) and never 15 cm off.
TEST(TrimmingExpert, FliesANoisyViewCloseToItsPath) {
  for (std::uint64_t seed : {1, 2}) {
    const PilotParams params = paramsFor(PilotProfile::kTrimmingExpert, PilotSceneKind::kBox, seed);
    Pilot pilot(params);
    Plant plant;
    plant.r = startFor(PilotSceneKind::kBox);
    plant.lag_s = 0.1;
    double worst = 0.0, sum = 0.0;
    int n = 0;
    fly(&pilot, &plant, kPilotFlightStart_s + 40.0,
        [&](double t, const PilotOutput& out, Plant* p) {
          if (out.phase == PilotPhase::kFlying && t > kPilotFlightStart_s + 10.0) {
            const double d = (p->r.head<2>() - out.aim_m.head<2>()).norm();
            worst = std::max(worst, d);
            sum += d;
            ++n;
          }
        });
    EXPECT_LT(sum / n, 0.06) << "seed " << seed;
    EXPECT_LT(worst, 0.15) << "seed " << seed;
  }
}

// GIVEN the paper's box THEN sceneWalls() gives the four faces with their distances and inward
// normals, a point past x_max a negative distance to it; the tube its outer and inner wall; the
// obstacle scene the faces and the grown obstacle, from outside and from inside it.
TEST(SceneWalls, DistancesAndInwardNormals) {
  std::array<SceneWall, kMaxSceneWalls> w;
  const PilotScene box = paperPilotScene(PilotSceneKind::kBox);
  ASSERT_EQ(sceneWalls(box, Eigen::Vector2d(0.9, -0.5), &w), 4);
  EXPECT_NEAR(w[0].distance_m, 1.9, 1e-12);
  EXPECT_NEAR(w[1].distance_m, 0.1, 1e-12);
  EXPECT_EQ(w[1].inward, Eigen::Vector2d(-1.0, 0.0));
  EXPECT_NEAR(w[2].distance_m, 0.5, 1e-12);
  EXPECT_EQ(w[2].inward, Eigen::Vector2d(0.0, 1.0));
  EXPECT_NEAR(nearestSceneWall(box, Eigen::Vector2d(1.05, 0.0)).distance_m, -0.05, 1e-12);
  const PilotScene tube = paperPilotScene(PilotSceneKind::kTube);
  ASSERT_EQ(sceneWalls(tube, Eigen::Vector2d(0.0, 0.75), &w), 2);
  EXPECT_NEAR(w[0].distance_m, 0.05, 1e-12);
  EXPECT_NEAR(w[0].inward.y(), -1.0, 1e-12);
  EXPECT_NEAR(w[1].distance_m, 0.15, 1e-12);
  EXPECT_NEAR(w[1].inward.y(), 1.0, 1e-12);
  const PilotScene obstacle = paperPilotScene(PilotSceneKind::kObstacle);
  // Grown obstacle: half extents (0.1, 0.2) + 0.25 = (0.35, 0.45) about the origin.
  ASSERT_EQ(sceneWalls(obstacle, Eigen::Vector2d(0.5, 0.0), &w), 5);
  EXPECT_NEAR(w[4].distance_m, 0.15, 1e-12);
  EXPECT_EQ(w[4].inward, Eigen::Vector2d(1.0, 0.0));
  sceneWalls(obstacle, Eigen::Vector2d(0.3, 0.1), &w);
  EXPECT_NEAR(w[4].distance_m, -0.05, 1e-12);  // Inside: the smaller overshoot, x.
  EXPECT_EQ(w[4].inward, Eigen::Vector2d(1.0, 0.0));
}

// The yawing slammer's decisions, fed positions by hand: far from the walls it heads for a point
// past the boundary; within 0.2 m of a face it slides, full into it and along it, the slide
// reversed within 0.4–1.2 s; in a corner into both walls; in the tube radially into the wall at
// 0.7 of the along part. Its yaw stick is always ±0.5–1 and changes sign every 0.3–1.5 s; its
// thrust holds heights inside the box's z range, or is full or zero.
TEST(YawingSlammer, SlidesIntoTheNearestWallsWhileYawingHard) {
  const PilotScene box = paperPilotScene(PilotSceneKind::kBox);
  YawingSlammer slammer(box, 7);
  SlammerDecision d = slammer.next(0.0, Eigen::Vector2d::Zero());
  EXPECT_FALSE(d.sliding);
  EXPECT_GT(nearestSceneWall(box, d.target_xy_m).distance_m, -0.11);
  EXPECT_LT(nearestSceneWall(box, d.target_xy_m).distance_m, 0.0);  // Past the boundary.
  EXPECT_NEAR(d.direction.x(), d.target_xy_m.x(), 1e-12);

  double last_slide = 0.0, last_flip = 0.0, last_yaw = 0.0, yaw_flip = 0.0;
  int attack = -1;
  double min_slide_hold = 1e9, max_slide_hold = 0.0, min_yaw_hold = 1e9, max_yaw_hold = 0.0;
  int modes[3] = {0, 0, 0};
  double lo = 1e9, hi = -1e9;
  for (int k = 1; k <= 3000; ++k) {
    const double t = 0.02 * k;
    const Eigen::Vector2d face(0.9, 0.3);  // 0.1 m from x_max.
    d = slammer.next(t, face);
    if (d.attack != attack) {  // A new attack: its slide starts over.
      attack = d.attack;
      last_slide = last_flip = 0.0;
    }
    if (!d.sliding) continue;
    ASSERT_NEAR(d.direction.x(), 1.0, 1e-12) << t;             // Full into x_max ...
    ASSERT_NEAR(std::fabs(d.direction.y()), 1.0, 1e-12) << t;  // ... and along it.
    if (last_slide != 0.0 && d.direction.y() != last_slide) {
      if (last_flip > 0.0) {
        min_slide_hold = std::min(min_slide_hold, t - last_flip);
        max_slide_hold = std::max(max_slide_hold, t - last_flip);
      }
      last_flip = t;
    }
    last_slide = d.direction.y();
    EXPECT_GE(std::fabs(d.yaw_stick), kSlammerMinYawStick);
    EXPECT_LE(std::fabs(d.yaw_stick), kSlammerMaxYawStick);
    if (last_yaw != 0.0 && (d.yaw_stick > 0.0) != (last_yaw > 0.0)) {
      if (yaw_flip > 0.0) {
        min_yaw_hold = std::min(min_yaw_hold, t - yaw_flip);
        max_yaw_hold = std::max(max_yaw_hold, t - yaw_flip);
      }
      yaw_flip = t;
    }
    last_yaw = d.yaw_stick;
    ++modes[d.thrust_mode + 1];
    if (d.thrust_mode == 0) {
      lo = std::min(lo, d.height_m);
      hi = std::max(hi, d.height_m);
    }
  }
  EXPECT_GE(min_slide_hold, 0.4 - 0.021);
  EXPECT_LE(max_slide_hold, 1.2 + 0.021);
  EXPECT_GE(min_yaw_hold, 0.3 - 0.021);
  EXPECT_LE(max_yaw_hold, 1.5 + 0.021);
  EXPECT_GT(modes[0], 0);
  EXPECT_GT(modes[1], modes[0]);
  EXPECT_GT(modes[2], 0);
  EXPECT_GE(lo, box.box_min_m.z() + 0.03);
  EXPECT_LE(hi, box.box_max_m.z() - 0.03);

  // A corner: into both walls.
  YawingSlammer corner(box, 8);
  d = corner.next(0.0, Eigen::Vector2d(-0.9, 0.92));
  ASSERT_TRUE(d.sliding);
  EXPECT_LT(d.direction.x(), 0.0);
  EXPECT_GT(d.direction.y(), 0.0);

  // The tube: radially into the outer wall at 0.7, tangentially at 1.
  YawingSlammer tube(paperPilotScene(PilotSceneKind::kTube), 9);
  d = tube.next(0.0, Eigen::Vector2d(0.0, 0.75));
  ASSERT_TRUE(d.sliding);
  EXPECT_NEAR(d.direction.y(), 0.7, 1e-12);
  EXPECT_NEAR(std::fabs(d.direction.x()), 1.0, 1e-12);
}

// GIVEN the yawing slammer flown in each scene on the plant (no rectifier) THEN in flight its
// yaw rate command is always 100–200 °/s, and its full-stick sticks keep a stick at ±1 whenever
// it slides.
TEST(YawingSlammer, YawsAtOneToTwoHundredDegreesPerSecondWithFullSticks) {
  for (PilotSceneKind kind : kScenes) {
    const PilotParams params = paramsFor(PilotProfile::kYawingSlammer, kind, 3);
    Pilot pilot(params);
    Plant plant;
    plant.r = startFor(kind);
    plant.lag_s = 0.1;
    int flying = 0, sliding = 0, slow_yaw = 0, not_full = 0;
    fly(&pilot, &plant, kPilotFlightStart_s + 30.0, [&](double, const PilotOutput& out, Plant*) {
      if (out.phase != PilotPhase::kFlying || !out.new_sample) return;
      ++flying;
      const double yaw_dps = std::fabs(out.command.yaw_rate_radps) * 180.0 / 3.14159265358979;
      if (yaw_dps < 100.0 - 0.01 || yaw_dps > 200.0 + 0.01) ++slow_yaw;
      if (out.pushing) {
        ++sliding;
        const double m =
            std::max(std::fabs(out.command.roll_rad), std::fabs(out.command.pitch_rad));
        if (std::fabs(m - params.max_tilt_rad) > 1e-9) ++not_full;
      }
    });
    const std::string what = toString(kind);
    EXPECT_GT(flying, 1400) << what;
    EXPECT_EQ(slow_yaw, 0) << what;
    EXPECT_GT(sliding, flying / 5) << what;
    EXPECT_EQ(not_full, 0) << what;
  }
}

// GIVEN a wall script (roll = into the nearest wall, pitch = along it) THEN the sticks point at
// the nearest wall the pilot sees, or along it counter-clockwise, at the segment's deflection,
// whatever the heading; a centred segment leaves the sticks centred.
TEST(WallScript, ReadsRollAndPitchIntoAndAlongTheNearestWall) {
  struct Case {
    double roll, pitch, yaw_rad;
    Eigen::Vector2d position, expected_direction;
  };
  const Case cases[] = {
      {1.0, 0.0, 0.0, {0.6, 0.1}, {1.0, 0.0}},     // x_max is nearest: +x.
      {0.5, 0.0, 0.0, {0.6, 0.1}, {1.0, 0.0}},     // Half stick.
      {0.0, 1.0, 0.0, {0.6, 0.1}, {0.0, 1.0}},     // Along x_max, counter-clockwise: +y.
      {1.0, 0.0, 1.2, {-0.1, -0.8}, {0.0, -1.0}},  // y_min nearest, vehicle turned 69 deg.
      {1.0, -1.0, 0.0, {-0.7, 0.0}, {-1.0, 1.0}},  // Into x_min, clockwise along it.
  };
  for (const Case& c : cases) {
    PilotParams params = paramsFor(PilotProfile::kWallScript, PilotSceneKind::kBox, 1);
    params.script = {StickSegment{60.0, c.roll, c.pitch, 0.0, 0.5}};
    Pilot pilot(params);
    PilotObservation seen;
    seen.position_m = Eigen::Vector3d(c.position.x(), c.position.y(), 0.8);
    seen.yaw_rad = c.yaw_rad;
    PilotOutput out;
    for (double t = 0.0; t <= kPilotFlightStart_s + 1.0; t += 0.02) out = pilot.update(t, seen);
    ASSERT_EQ(out.phase, PilotPhase::kFlying);
    // The sticks back in the world frame: pitch pushes along the heading, roll to its right.
    const double sx = out.command.pitch_rad / params.max_tilt_rad;
    const double sy = -out.command.roll_rad / params.max_tilt_rad;
    const Eigen::Vector2d world(std::cos(c.yaw_rad) * sx - std::sin(c.yaw_rad) * sy,
                                std::sin(c.yaw_rad) * sx + std::cos(c.yaw_rad) * sy);
    const Eigen::Vector2d want = c.expected_direction.normalized();
    EXPECT_NEAR(world.normalized().dot(want), 1.0, 1e-4) << c.roll << " " << c.pitch;
    // A square gate in the body frame: the larger stick at the segment's deflection.
    EXPECT_NEAR(std::max(std::fabs(sx), std::fabs(sy)),
                std::max(std::fabs(c.roll), std::fabs(c.pitch)), 1e-4)
        << c.roll << " " << c.pitch;
  }
}

// The novice is noisy and overcorrects, but on its own it comes near the walls and does not fly
// away: within 0.1 m of a boundary at least once, never more than 1 m outside the box or the
// tube annulus over 60 s, and no crash onto the floor.
TEST(Novice, WandersToTheWallsAndBack) {
  for (PilotSceneKind kind : kScenes) {
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      const PilotParams params = paramsFor(PilotProfile::kNovice, kind, seed);
      const PilotScene& s = params.scene;
      Pilot pilot(params);
      Plant plant;
      plant.r = startFor(kind);
      plant.lag_s = 0.1;
      double closest = 1e9, worst = 1e9, z_lo = 1e9, z_hi = -1e9;
      fly(&pilot, &plant, 60.0, [&](double, const PilotOutput& out, Plant* p) {
        if (out.phase != PilotPhase::kFlying) return;
        const Eigen::Vector3d& r = p->r;
        double wall;
        if (kind == PilotSceneKind::kTube) {
          const double rho = (r.head<2>() - s.tube_center_xy_m).norm();
          wall = std::min(s.tube_outer_radius_m - rho, rho - s.tube_inner_radius_m);
        } else {
          wall = std::min({r.x() - s.box_min_m.x(), s.box_max_m.x() - r.x(),
                           r.y() - s.box_min_m.y(), s.box_max_m.y() - r.y()});
        }
        closest = std::min(closest, std::fabs(wall));
        if (kind == PilotSceneKind::kObstacle) {
          closest = std::min(closest, std::fabs(obstacleClearanceDistance(s, r)));
        }
        worst = std::min(worst, wall);
        z_lo = std::min(z_lo, r.z());
        z_hi = std::max(z_hi, r.z());
      });
      const std::string what = std::string(toString(kind)) + " seed " + std::to_string(seed);
      EXPECT_LT(closest, 0.1) << what;
      EXPECT_GT(worst, -1.0) << what;
      EXPECT_GT(z_lo, 0.1) << what;  // Sloppy height, but no crash on its own.
      EXPECT_LT(z_hi, 1.5) << what;
    }
  }
}

// After duration_s the pilot descends, cuts thrust and holds disarm; the vehicle lands gently.
// GIVEN the bang_bang pilot for 120 s of flight THEN after the takeoff roll and pitch are only
// ever −1, 0 or +1 full stick, every one of the 9 combinations (4 of them full diagonals) is
// flown, yaw is only 0 or ±50 %, thrust covers [0, 1] of full stick, and the sticks change
// only at segment ends, each held 0.3–2 s (to the 50 Hz sample); and seeds differ.
TEST(BangBang, SlamsTheSticksHoldingEachSegmentForAWhile) {
  PilotParams params = paramsFor(PilotProfile::kBangBang, PilotSceneKind::kBox, 4);
  params.duration_s = kPilotFlightStart_s + 120.0;
  Pilot pilot(params);
  Plant plant;
  const double res = params.stick_resolution;
  int bad_tilt = 0, bad_yaw = 0, combos[3][3] = {}, changes = 0;
  double thrust_min = 1.0, thrust_max = 0.0, hold_min = 1e9, hold_max = 0.0, last_change = -1.0;
  CrazyflieCommand last;
  fly(&pilot, &plant, params.duration_s, [&](double t, const PilotOutput& out, Plant*) {
    if (t < kPilotFlightStart_s || !out.new_sample) return;
    const CrazyflieCommand& c = out.command;
    const double roll = c.roll_rad / params.max_tilt_rad, pitch = c.pitch_rad / params.max_tilt_rad;
    const double yaw = c.yaw_rate_radps / params.max_yaw_rate_radps;
    const double thrust = c.thrust_pwm / params.thrust_pwm_max;
    auto isTernary = [](double x) { return x == -1.0 || x == 0.0 || x == 1.0; };
    if (!isTernary(roll) || !isTernary(pitch)) {
      ++bad_tilt;
    } else {
      ++combos[static_cast<int>(roll) + 1][static_cast<int>(pitch) + 1];
    }
    if (!(yaw == 0.0 || std::fabs(std::fabs(yaw) - 0.5) <= res)) ++bad_yaw;
    thrust_min = std::min(thrust_min, thrust);
    thrust_max = std::max(thrust_max, thrust);
    const bool changed = c.roll_rad != last.roll_rad || c.pitch_rad != last.pitch_rad ||
                         c.yaw_rate_radps != last.yaw_rate_radps || c.thrust_pwm != last.thrust_pwm;
    if (changed) {
      if (last_change >= 0.0) {
        hold_min = std::min(hold_min, t - last_change);
        hold_max = std::max(hold_max, t - last_change);
      }
      last_change = t;
      ++changes;
    }
    last = c;
  });
  EXPECT_EQ(bad_tilt, 0);
  EXPECT_EQ(bad_yaw, 0);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      EXPECT_GT(combos[i][j], 0) << "roll " << i - 1 << " pitch " << j - 1;
  }
  EXPECT_LT(thrust_min, 0.05);
  EXPECT_GT(thrust_max, 0.95);
  const double sample_s = 1.0 / params.rate_hz;
  EXPECT_GE(hold_min, kBangBangMinHold_s - sample_s - 1e-9);
  EXPECT_LE(hold_max, kBangBangMaxHold_s + sample_s + 1e-9);
  EXPECT_GT(changes, 120.0 / kBangBangMaxHold_s);  // 60 to 260 segments in 120 s.
  EXPECT_LT(changes, 120.0 / kBangBangMinHold_s);

  // Other seeds, other sticks.
  const std::vector<StickSegment> a = bangBangScript(4, 30.0), b = bangBangScript(5, 30.0);
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  EXPECT_NE(a[0].duration_s, b[0].duration_s);
  double total = 0.0;
  for (const StickSegment& s : a) {
    EXPECT_TRUE(s.validate().empty());
    total += s.duration_s;
  }
  EXPECT_GE(total, 30.0);
  EXPECT_LT(total - a.back().duration_s, 30.0);  // No more segments than needed.
}

// GIVEN a script pilot flying bangBangScript(seed, T) THEN for T seconds of flight its output
// is bit for bit the bang_bang pilot's with that seed; after the script's end it starts over.
TEST(ScriptPilot, FliesTheBangBangSticksAndRepeats) {
  const double flight_s = 40.0;
  PilotParams bang = paramsFor(PilotProfile::kBangBang, PilotSceneKind::kTube, 21);
  PilotParams script = bang;
  script.profile = PilotProfile::kScript;
  script.script = bangBangScript(21, flight_s);
  Pilot pb(bang), ps(script);
  Plant plant_b, plant_s;
  plant_b.r = plant_s.r = startFor(PilotSceneKind::kTube);
  const int steps = static_cast<int>((kPilotFlightStart_s + flight_s) / kPlantStep_s);
  EXPECT_EQ(flySideBySide(&pb, &plant_b, &ps, &plant_s, steps), 0);

  // Two segments, 0.5 s and 1 s: at flight time τ the sticks are segment ⌊τ mod 1.5⌋'s.
  PilotParams two = paramsFor(PilotProfile::kScript, PilotSceneKind::kBox, 1);
  two.script.assign(2, StickSegment());
  two.script[0] = {0.5, 1.0, 0.0, 0.0, 0.2};
  two.script[1] = {1.0, 0.0, -1.0, 0.5, 0.9};
  Pilot pilot(two);
  Plant plant;
  int wrong = 0, checked = 0;
  fly(&pilot, &plant, kPilotFlightStart_s + 6.0, [&](double t, const PilotOutput& out, Plant*) {
    const double tau = t - kPilotFlightStart_s;
    if (tau < 0.0 || !out.new_sample) return;
    const double phase = std::fmod(tau + 1e-9, 1.5);
    if (std::fabs(phase - 0.5) < 0.03 || phase < 0.03 || phase > 1.47) return;  // Edges.
    const StickSegment& want = phase < 0.5 ? two.script[0] : two.script[1];
    ++checked;
    if (std::fabs(out.command.roll_rad - want.roll * two.max_tilt_rad) > 1e-4 ||
        std::fabs(out.command.pitch_rad - want.pitch * two.max_tilt_rad) > 1e-4 ||
        std::fabs(out.command.thrust_pwm - want.thrust * two.thrust_pwm_max) > 2.0) {
      ++wrong;
    }
  });
  EXPECT_GT(checked, 250);
  EXPECT_EQ(wrong, 0);
}

TEST(ScriptPilot, RejectsAMissingOrBadScriptByName) {
  PilotParams p = paramsFor(PilotProfile::kScript, PilotSceneKind::kBox);
  p.script.clear();
  std::vector<std::string> errors = p.validate();
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].rfind("script:", 0), 0u) << errors[0];
  p.script.assign(3, StickSegment{1.0, 0.0, 0.0, 0.0, 0.5});
  EXPECT_TRUE(p.validate().empty());
  p.script[2].thrust = 1.5;
  p.script[1].duration_s = 0.0;
  errors = p.validate();
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_EQ(errors[0], "script[1].duration_s: must be in (0, 60]");
  EXPECT_EQ(errors[1], "script[2].thrust: must be in [0, 1]");
  p.profile = PilotProfile::kBangBang;  // The other profiles ignore the script.
  EXPECT_TRUE(p.validate().empty());
}

TEST(Pilot, LandsAndDisarmsAfterDuration) {
  PilotParams params = paramsFor(PilotProfile::kExpert, PilotSceneKind::kBox, 1);
  params.duration_s = 15.0;
  Pilot pilot(params);
  Plant plant;
  plant.lag_s = 0.1;
  double touchdown_speed = 0.0;
  bool airborne = false, landed = false;
  PilotOutput last;
  fly(&pilot, &plant, 25.0, [&](double t, const PilotOutput& out, Plant* p) {
    if (t > 10.0 && p->r.z() > 0.0) airborne = true;
    if (airborne && !landed && p->r.z() <= 1e-3 && t > 15.0) {
      landed = true;
      touchdown_speed = p->v.norm();
    }
    if (airborne && !landed) touchdown_speed = std::fabs(p->v.z());
    last = out;
  });
  EXPECT_TRUE(landed);
  EXPECT_LT(touchdown_speed, 0.5);
  EXPECT_EQ(last.phase, PilotPhase::kDone);
  EXPECT_TRUE(last.disarm);
  EXPECT_EQ(last.command.thrust_pwm, 0.0);
  EXPECT_NEAR(plant.r.z(), 0.0, 1e-9);
}

// update() allocates nothing, in any profile, phase or scene.
TEST(Pilot, UpdateDoesNotAllocate) {
  for (PilotProfile profile : kProfiles) {
    for (PilotSceneKind kind : kScenes) {
      PilotParams params = paramsFor(profile, kind, 9);
      params.duration_s = 40.0;
      Pilot pilot(params);
      Plant plant;
      plant.r = startFor(kind);
      const int steps = static_cast<int>(50.0 / kPlantStep_s);
      g_allocations = 0;
      g_count_allocations = true;
      for (int k = 0; k < steps; ++k) {
        const PilotOutput out = pilot.update(k * kPlantStep_s, plant.observe());
        plant.step(out.command, params.thrust_map, kPlantStep_s);
      }
      g_count_allocations = false;
      EXPECT_EQ(g_allocations, 0) << toString(profile) << " " << toString(kind);
    }
  }
}

// A non-finite observation is replaced by the last finite one; the output stays finite.
TEST(Pilot, NonFiniteObservationKeepsOutputFinite) {
  const PilotParams params = paramsFor(PilotProfile::kCircler, PilotSceneKind::kTube, 1);
  Pilot pilot(params);
  Plant plant;
  plant.r = startFor(PilotSceneKind::kTube);
  int non_finite = 0;
  const int steps = static_cast<int>(20.0 / kPlantStep_s);
  for (int k = 0; k < steps; ++k) {
    const double t = k * kPlantStep_s;
    PilotObservation o = plant.observe();
    if (k % 50 == 7) o.position_m.x() = std::nan("");
    if (k % 50 == 19) o.yaw_rad = std::numeric_limits<double>::infinity();
    const PilotOutput out = pilot.update(t, o);
    const CrazyflieCommand& c = out.command;
    if (!(std::isfinite(c.roll_rad) && std::isfinite(c.pitch_rad) &&
          std::isfinite(c.yaw_rate_radps) && std::isfinite(c.thrust_pwm))) {
      ++non_finite;
    }
    plant.step(c, params.thrust_map, kPlantStep_s);
  }
  EXPECT_EQ(non_finite, 0);
  EXPECT_GT(plant.r.z(), 0.5);  // Still flying.
  const PilotOutput out = pilot.update(std::nan(""), plant.observe());
  EXPECT_FALSE(out.new_sample);
}

}  // namespace
}  // namespace cbf_teleop
