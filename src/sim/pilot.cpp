// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/sim/pilot.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cbf_teleop/core/angles.h"
#include "cbf_teleop/core/attitude_map.h"
#include "cbf_teleop/sim/random.h"
#include "cbf_teleop/sim/scene_walls.h"

namespace cbf_teleop {
namespace {

// Script.
constexpr double kSettle_s = kPilotFlightStart_s - kPilotTakeoffStart_s - kPilotClimb_s;
static_assert(kSettle_s > 0.0, "the takeoff must leave time to settle");
constexpr double kLandingUndershoot_m = 0.2;  // Descend below the ground so thrust drops.
constexpr double kLandingDwell_s = 1.5;

// Manoeuvres (wall_pusher, rammer).
constexpr double kTravel_s = 4.0;
constexpr double kPush_s = 3.0;
constexpr double kVerticalPush_s = 0.7;
constexpr double kRam_s = 2.5;

// The gentle controller used to return, travel and hold position.
constexpr double kGentleKp_per_s = 1.2;
constexpr double kGentleKv_per_s = 2.0;
constexpr double kGentleMaxSpeed_mps = 0.6;
constexpr double kGentleMaxAccel_mps2 = 2.0;

// Altitude hold output limit.
constexpr double kMaxVerticalAccel_mps2 = 4.0;
constexpr double kMaxTrim_mps2 = 2.0;  // |ki·∫e| bound (anti-windup).

// Paths (expert, novice).
constexpr double kRamp_s = 4.0;
constexpr double kExpertSpeed_mps = 0.3;
constexpr double kExpertObstacleSpeed_mps = 0.2;  // Narrow gaps: gentler corners.
constexpr double kNoviceSpeed_mps = 0.3;
constexpr double kExpertKp_per_s2 = 2.0;
constexpr double kExpertKd_per_s = 2.8;
// The trimming expert: the expert's PD (crossover near 3 rad/s with its 0.1 s reaction and the
// attitude lag), and the trim's integral, its time Kp/Ki 2 s.
constexpr double kTrimmerKp_per_s2 = kExpertKp_per_s2;
constexpr double kTrimmerKd_per_s = kExpertKd_per_s;
constexpr double kTrimmerKi_per_s3 = 1.0;
constexpr double kTrimmerMaxTrim_mps2 = 1.0;
constexpr double kTrimmerPositionNoise_m = 0.01;
constexpr double kTrimmerVelocityNoise_mps = 0.03;
constexpr double kNoviceKp_per_s2 = 0.6;
constexpr double kNoviceKd_per_s = 1.0;

// Novice overcorrection.
constexpr double kPanicDistance_m = 0.3;
constexpr double kPanicKp_per_s2 = 4.0;
constexpr double kPanicKd_per_s = 2.0;
constexpr double kPanicMaxAccel_mps2 = 8.0;
constexpr double kNoviceYawHold_per_s = 0.5;

// Circler.
constexpr double kCirclerRadius_m = 0.7;
constexpr double kCirclerKr_per_s = 1.2;
constexpr double kCirclerKv_per_s = 2.0;

constexpr double kNoiseCutoff_hz = 0.7;

double clampAbs(double x, double limit) { return std::max(-limit, std::min(limit, x)); }

Eigen::Vector2d clampNorm(const Eigen::Vector2d& v, double limit) {
  const double n = v.norm();
  return n > limit ? Eigen::Vector2d(v * (limit / n)) : v;
}

double cubicStep(double x) {
  x = std::max(0.0, std::min(1.0, x));
  return x * x * (3.0 - 2.0 * x);
}

// Minimum-jerk blend s(x) = 10x³ − 15x⁴ + 6x⁵ and its first two derivatives in x.
void quinticStep(double x, double* s, double* ds, double* dds) {
  if (x <= 0.0) {
    *s = *ds = *dds = 0.0;
    return;
  }
  if (x >= 1.0) {
    *s = 1.0;
    *ds = *dds = 0.0;
    return;
  }
  const double x2 = x * x;
  *s = x2 * x * (10.0 - 15.0 * x + 6.0 * x2);
  *ds = 30.0 * x2 * (1.0 - 2.0 * x + x2);
  *dds = 60.0 * x * (1.0 - 3.0 * x + 2.0 * x2);
}

bool finite(const PilotObservation& o) {
  return o.position_m.allFinite() && o.velocity_mps.allFinite() && std::isfinite(o.yaw_rad);
}

struct ProfileTraits {
  double delay_factor;
  double alt_kp_per_s2, alt_kd_per_s, alt_ki_per_s3;
  double stick_noise, thrust_noise, yaw_noise;  // Std of the normalised sticks.
};

ProfileTraits traits(PilotProfile profile) {
  switch (profile) {
    case PilotProfile::kExpert:
      return {0.5, 6.0, 4.5, 3.0, 0.0005, 0.001, 0.0};
    case PilotProfile::kTrimmingExpert:
      return {0.5, 6.0, 4.5, 3.0, 0.0005, 0.001, 0.0};
    case PilotProfile::kNovice:
      return {1.5, 3.0, 2.5, 1.2, 0.1, 0.01, 0.1};
    case PilotProfile::kCircler:
      return {1.0, 4.0, 3.0, 2.0, 0.05, 0.005, 0.0};
    case PilotProfile::kBangBang:
    case PilotProfile::kScript:
    case PilotProfile::kWallScript:
    case PilotProfile::kYawingSlammer:
      // Slammed sticks, no noise; the gains fly the common takeoff, landing and held heights.
      return {1.0, 4.0, 3.0, 2.0, 0.0, 0.0, 0.0};
    case PilotProfile::kWallPusher:
    case PilotProfile::kRammer:
      break;
  }
  return {1.0, 4.0, 3.0, 2.0, 0.02, 0.005, 0.0};
}

// The eight compass directions, counter-clockwise from +x.
Eigen::Vector2d compass(int k) {
  const double a = k * kPi / 4.0;
  Eigen::Vector2d d(std::cos(a), std::sin(a));
  // Exact zeros for the faces, so a face push is full on one axis only.
  if (std::fabs(d.x()) < 1e-12) d.x() = 0.0;
  if (std::fabs(d.y()) < 1e-12) d.y() = 0.0;
  return d;
}

}  // namespace

// ------------------------------------------------------------------------------------------
// Construction.

Pilot::Pilot(const PilotParams& params) : params_(params) {
  valid_ = params_.validate().empty();
  if (!valid_) return;
  const ProfileTraits t = traits(params_.profile);
  dt_s_ = 1.0 / params_.rate_hz;
  delay_samples_ =
      static_cast<int>(std::lround(t.delay_factor * params_.reaction_time_s * params_.rate_hz));
  alt_kp_ = t.alt_kp_per_s2;
  alt_kd_ = t.alt_kd_per_s;
  alt_ki_ = t.alt_ki_per_s3;
  stick_noise_ = t.stick_noise;
  thrust_noise_ = t.thrust_noise;
  yaw_noise_ = t.yaw_noise;
  noise_a_ = std::exp(-2.0 * kPi * kNoiseCutoff_hz * dt_s_);
  noise_gain_ = (1.0 + noise_a_) / std::sqrt(1.0 + noise_a_ * noise_a_);

  flight_height_m_ = params_.flight_height_m;
  const PilotScene& s = params_.scene;
  if (params_.profile == PilotProfile::kRammer && s.kind == PilotSceneKind::kObstacle) {
    // Ram at the middle of the obstacle's part inside the box, so the ram hits the real box.
    const double lo =
        std::max(s.box_min_m.z(), s.obstacle_center_m.z() - s.obstacle_half_extents_m.z());
    const double hi =
        std::min(s.box_max_m.z(), s.obstacle_center_m.z() + s.obstacle_half_extents_m.z());
    if (hi > lo) flight_height_m_ = 0.5 * (lo + hi);
  }

  // The circler's circle.
  if (s.kind == PilotSceneKind::kTube) {
    circle_center_ = s.tube_center_xy_m;
    circle_radius_m_ = 0.5 * (s.tube_inner_radius_m + s.tube_outer_radius_m);
  } else {
    circle_center_ = 0.5 * (s.box_min_m + s.box_max_m).head<2>();
    const double half = 0.5 * (s.box_max_m - s.box_min_m).head<2>().minCoeff();
    circle_radius_m_ = std::min(kCirclerRadius_m, 0.7 * half);
  }

  path_ = PilotPath(params_.scene);
  buildManoeuvres();
  reset();
}

void Pilot::addManoeuvre(const Eigen::Vector3d& home_m, const Eigen::Vector2d& direction,
                         int thrust_mode, double push_s) {
  if (num_manoeuvres_ >= kMaxManoeuvres) return;
  Manoeuvre& m = manoeuvres_[num_manoeuvres_++];
  m.home_m = home_m;
  m.direction = direction;
  m.thrust_mode = thrust_mode;
  m.push_s = push_s;
  cycle_s_ += kTravel_s + push_s;
}

void Pilot::buildManoeuvres() {
  num_manoeuvres_ = 0;
  cycle_s_ = 0.0;
  const PilotScene& s = params_.scene;
  const Eigen::Vector2d box_centre = 0.5 * (s.box_min_m + s.box_max_m).head<2>();
  const Eigen::Vector2d box_half = 0.5 * (s.box_max_m - s.box_min_m).head<2>();
  const double z = flight_height_m_;
  auto at = [z](const Eigen::Vector2d& xy) { return Eigen::Vector3d(xy.x(), xy.y(), z); };
  // Station k, its outward push and (tube, obstacle) its inward push.
  auto station = [&](int k, Eigen::Vector2d* home, Eigen::Vector2d* out, Eigen::Vector2d* in) {
    const Eigen::Vector2d d = compass(k);
    switch (s.kind) {
      case PilotSceneKind::kBox:
        *home = box_centre;
        *out = d;
        *in = -d;
        return false;
      case PilotSceneKind::kTube:
        *home = circle_center_ + circle_radius_m_ * d;
        *out = d;
        *in = -d;
        return true;
      case PilotSceneKind::kObstacle:
        *home = path_.station(d);
        *out = d;
        *in = (s.obstacle_center_m.head<2>() - *home).normalized();
        return true;
    }
    return false;
  };

  Eigen::Vector2d home, out, in;
  if (params_.profile == PilotProfile::kWallPusher) {
    for (int mode : {0, 1, -1}) {
      for (int k = 0; k < 8; ++k) {
        const bool inward = station(k, &home, &out, &in);
        addManoeuvre(at(home), out, mode, kPush_s);
        if (inward) addManoeuvre(at(home), in, mode, kPush_s);
      }
      if (mode == 0) {
        station(0, &home, &out, &in);
        addManoeuvre(at(home), Eigen::Vector2d::Zero(), -1, kVerticalPush_s);
        addManoeuvre(at(home), Eigen::Vector2d::Zero(), 1, kVerticalPush_s);
      }
    }
  } else if (params_.profile == PilotProfile::kRammer) {
    for (int k = 0; k < 8; ++k) {
      station(k, &home, &out, &in);
      if (s.kind == PilotSceneKind::kBox) {
        // Run-up from halfway towards the opposite side (square-gate direction).
        const Eigen::Vector2d sq = out / out.cwiseAbs().maxCoeff();
        addManoeuvre(at(box_centre - 0.5 * sq.cwiseProduct(box_half)), out, 0, kRam_s);
      } else {
        addManoeuvre(at(home), in, 0, kRam_s);
      }
    }
  }
}

// ------------------------------------------------------------------------------------------
// The plan along the path.

PathReference Pilot::pathReference(double tau_s, double speed_mps) const {
  return path_.reference(path_phi0_, tau_s, speed_mps, kRamp_s);
}

PathReference Pilot::expertReference(double tau_s, double speed_mps) const {
  if (tau_s < approach_s_) {
    PathReference ref;
    double s, ds, dds;
    quinticStep(approach_s_ > 0.0 ? tau_s / approach_s_ : 1.0, &s, &ds, &dds);
    const Eigen::Vector2d d = approach_end_xy_ - flight_start_xy_;
    ref.p = flight_start_xy_ + d * s;
    if (approach_s_ > 0.0) {
      ref.v = d * (ds / approach_s_);
      ref.a = d * (dds / (approach_s_ * approach_s_));
    }
    return ref;
  }
  return pathReference(tau_s - approach_s_, speed_mps);
}

// ------------------------------------------------------------------------------------------
// Randomness: uniform01() (random.h) and Box–Muller on it, so the streams are the same with
// every standard library.

double Pilot::uniform() { return uniform01(&rng_); }

double Pilot::gaussian() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double u1 = 1.0 - uniform();  // (0, 1]
  const double u2 = uniform();
  const double r = std::sqrt(-2.0 * std::log(u1));
  spare_ = r * std::sin(2.0 * kPi * u2);
  has_spare_ = true;
  return r * std::cos(2.0 * kPi * u2);
}

void Pilot::stepNoise() {
  // Two cascaded exact first-order lags: x1 is a unit-variance AR(1) (Ornstein–Uhlenbeck) at
  // the cutoff, x2 low-passes it again; var(x2) = (1 + a²)/(1 + a)², undone by noise_gain_.
  const double b = std::sqrt(1.0 - noise_a_ * noise_a_);
  for (NoiseFilter* f : {&noise_roll_, &noise_pitch_, &noise_yaw_, &noise_thrust_}) {
    f->x2 = noise_a_ * f->x2 + (1.0 - noise_a_) * f->x1;
    f->x1 = noise_a_ * f->x1 + b * gaussian();
  }
  if (params_.profile != PilotProfile::kTrimmingExpert) return;
  for (NoiseFilter* f : {&noise_x_, &noise_y_, &noise_vx_, &noise_vy_}) {
    f->x2 = noise_a_ * f->x2 + (1.0 - noise_a_) * f->x1;
    f->x1 = noise_a_ * f->x1 + b * gaussian();
  }
}

// ------------------------------------------------------------------------------------------
// Script.

void Pilot::reset() {
  if (!valid_) return;
  rng_.seed(params_.seed);
  has_spare_ = false;
  spare_ = 0.0;
  // Fixed draw order: the same seed gives the same pilot for every call pattern.
  const double hover_true = thrustToPwm(params_.thrust_map, params_.mass_kg * kGravity_mps2);
  const double e = params_.hover_error_fraction * (2.0 * uniform() - 1.0);
  hover_pwm_estimate_ = std::min(hover_true * (1.0 + e), params_.thrust_pwm_max);
  mass_estimate_kg_ = pwmToThrust(params_.thrust_map, hover_pwm_estimate_) / kGravity_mps2;
  circler_speed_mps_ = 0.8 + 0.7 * uniform();
  circler_direction_ = uniform() < 0.5 ? 1.0 : -1.0;
  circler_gain_ = 0.7 + 0.6 * uniform();
  circler_lean_ = 0.7 + 0.4 * uniform();
  segment_rng_.seed(bangBangSeed(params_.seed));
  segment_ = StickSegment();
  segment_index_ = 0;
  segment_end_s_ = 0.0;
  if (params_.profile == PilotProfile::kBangBang) segment_ = drawBangBangSegment(&segment_rng_);
  if (usesScript(params_.profile)) segment_ = params_.script.front();
  segment_end_s_ = segment_.duration_s;
  noise_roll_ = noise_pitch_ = noise_yaw_ = noise_thrust_ = NoiseFilter();
  noise_x_ = noise_y_ = noise_vx_ = noise_vy_ = NoiseFilter();
  // Its own stream, apart from the noise and the bang_bang draws.
  slammer_ = YawingSlammer(params_.scene, bangBangSeed(params_.seed) ^ 0x5A5A5A5A5A5A5A5AULL);

  started_ = false;
  t0_s_ = 0.0;
  last_tick_ = -1;
  history_.fill(PilotObservation());
  history_head_ = 0;
  last_finite_ = PilotObservation();
  takeoff_latched_ = flight_latched_ = landing_latched_ = false;
  takeoff_point_m_.setZero();
  flight_start_xy_.setZero();
  path_phi0_ = 0.0;
  approach_s_ = 0.0;
  approach_end_xy_.setZero();
  landing_start_m_.setZero();
  altitude_integral_m_s_ = 0.0;
  position_integral_m_s_.setZero();
  output_ = PilotOutput();
}

const PilotObservation& Pilot::delayed() const {
  return history_[(history_head_ - delay_samples_ + kHistorySize) % kHistorySize];
}

PilotOutput Pilot::update(double t_s, const PilotObservation& observation) {
  if (!valid_) return PilotOutput();
  PilotOutput held = output_;
  held.new_sample = false;
  if (!std::isfinite(t_s)) return held;
  if (!started_) {
    started_ = true;
    t0_s_ = t_s;
  }
  const double ticks = std::floor((t_s - t0_s_) * params_.rate_hz + 1e-6);
  if (!(ticks >= 0.0)) return held;
  const std::int64_t tick = static_cast<std::int64_t>(std::min(ticks, 1e15));
  if (tick <= last_tick_) return held;

  if (finite(observation)) last_finite_ = observation;
  if (last_tick_ < 0) {
    history_.fill(last_finite_);  // Before the first sample the pilot saw the vehicle as now.
    history_head_ = 0;
  }
  const std::int64_t catch_up = std::min<std::int64_t>(tick - last_tick_, kHistorySize);
  for (std::int64_t i = 0; i < catch_up; ++i) {
    history_head_ = (history_head_ + 1) % kHistorySize;
    history_[history_head_] = last_finite_;
    stepNoise();
  }
  last_tick_ = tick;
  computeSample(static_cast<double>(tick) * dt_s_);
  output_.new_sample = true;
  return output_;
}

void Pilot::computeSample(double t_s) {
  const PilotObservation& seen = delayed();
  stick_roll_ = stick_pitch_ = stick_yaw_ = stick_thrust_ = 0.0;
  PilotOutput& out = output_;
  out.arm = out.disarm = out.emergency = false;
  out.manoeuvre = -1;
  out.pushing = false;
  out.push_direction.setZero();
  out.aim_m = seen.position_m;
  stick_noise_on_ = false;

  if (t_s < kPilotArmPressTimes_s[0]) {
    out.phase = PilotPhase::kIdle;
  } else if (t_s < kPilotTakeoffStart_s) {
    out.phase = PilotPhase::kArming;
    for (double press : kPilotArmPressTimes_s) {
      if (t_s >= press && t_s < press + kPilotArmPulse_s) out.arm = true;
    }
  } else if (t_s < kPilotFlightStart_s) {
    out.phase = PilotPhase::kTakeoff;  // Scripted and careful: no stick noise yet.
    if (!takeoff_latched_) {
      takeoff_latched_ = true;
      takeoff_point_m_ = seen.position_m;
      altitude_integral_m_s_ = 0.0;
    }
    // The climb plan: its acceleration now as feed-forward, its height and speed at the moment
    // the pilot is looking at as the feedback reference (comparing a delayed view with the
    // plan of now would overshoot the end of the climb).
    const double rise = params_.flight_height_m - takeoff_point_m_.z();
    double s, ds, dds;
    quinticStep((t_s - kPilotTakeoffStart_s) / kPilotClimb_s, &s, &ds, &dds);
    const double z_now = takeoff_point_m_.z() + rise * s;
    const double az_ref = rise * dds / (kPilotClimb_s * kPilotClimb_s);
    quinticStep((t_s - delay_samples_ * dt_s_ - kPilotTakeoffStart_s) / kPilotClimb_s, &s, &ds,
                &dds);
    const double z_ref = takeoff_point_m_.z() + rise * s;
    const double vz_ref = rise * ds / kPilotClimb_s;
    // The trim is learnt once off the ground (the floor holds the vehicle up before).
    const bool off_ground = seen.position_m.z() > takeoff_point_m_.z() + 0.1;
    setSticksFromAcceleration(gentleTo(takeoff_point_m_.head<2>(), seen), seen.yaw_rad);
    setThrustFromAcceleration(altitudeAcceleration(z_ref, vz_ref, az_ref, seen, off_ground));
    out.aim_m = Eigen::Vector3d(takeoff_point_m_.x(), takeoff_point_m_.y(), z_now);
  } else if (t_s < params_.duration_s) {
    out.phase = PilotPhase::kFlying;
    stick_noise_on_ = true;
    flyProfile(t_s - kPilotFlightStart_s, seen);
  } else {
    if (!landing_latched_) {
      landing_latched_ = true;
      landing_start_m_ = seen.position_m;
    }
    const double tau = t_s - params_.duration_s;
    const double ground = takeoff_point_m_.z() - kLandingUndershoot_m;
    const double descent_s = std::max(0.0, landing_start_m_.z() - ground) / kPilotLandingSpeed_mps;
    if (tau < descent_s + kLandingDwell_s) {
      out.phase = PilotPhase::kLanding;
      stick_noise_on_ = true;
      const double z_ref = std::max(ground, landing_start_m_.z() - kPilotLandingSpeed_mps * tau);
      const double vz_ref = tau < descent_s ? -kPilotLandingSpeed_mps : 0.0;
      setSticksFromAcceleration(gentleTo(landing_start_m_.head<2>(), seen), seen.yaw_rad);
      setThrustFromAcceleration(altitudeAcceleration(z_ref, vz_ref, 0.0, seen, false));
      out.aim_m = Eigen::Vector3d(landing_start_m_.x(), landing_start_m_.y(), z_ref);
    } else {
      out.phase = PilotPhase::kDone;
      out.disarm = true;
    }
  }

  if (stick_noise_on_) {
    stick_roll_ += stick_noise_ * noise_gain_ * noise_roll_.x2;
    stick_pitch_ += stick_noise_ * noise_gain_ * noise_pitch_.x2;
  }
  finishSample();
}

void Pilot::flyProfile(double tau_s, const PilotObservation& seen) {
  if (!flight_latched_) {
    flight_latched_ = true;
    flight_start_xy_ = seen.position_m.head<2>();
    path_phi0_ = path_.nearestParameter(flight_start_xy_);
    Eigen::Vector2d dp, ddp;
    path_.at(path_phi0_, &approach_end_xy_, &dp, &ddp);
    const double dist = (approach_end_xy_ - flight_start_xy_).norm();
    const bool expert = params_.profile == PilotProfile::kExpert ||
                        params_.profile == PilotProfile::kTrimmingExpert;
    approach_s_ = (expert && dist > 0.02) ? std::max(2.0, 3.0 * dist / expertSpeed()) : 0.0;
  }
  switch (params_.profile) {
    case PilotProfile::kWallPusher:
    case PilotProfile::kRammer:
      flyManoeuvres(tau_s, seen);
      return;
    case PilotProfile::kExpert:
    case PilotProfile::kTrimmingExpert:
    case PilotProfile::kNovice:
      flyPath(tau_s, seen);
      return;
    case PilotProfile::kYawingSlammer:
      flyYawingSlammer(tau_s, seen);
      return;
    case PilotProfile::kCircler:
      flyCircler(tau_s, seen);
      return;
    case PilotProfile::kBangBang:
    case PilotProfile::kScript:
      flySticks(tau_s);
      return;
    case PilotProfile::kWallScript:
      flySticks(tau_s);
      alongTheNearestWall(seen);
      return;
  }
}

void Pilot::flySticks(double tau_s) {
  // Samples only move forward in time: advance segment by segment (a long gap in the calls
  // walks through the segments it skipped, so the sequence does not depend on the call times).
  while (tau_s >= segment_end_s_) {
    if (params_.profile == PilotProfile::kBangBang) {
      segment_ = drawBangBangSegment(&segment_rng_);
    } else {
      segment_index_ = (segment_index_ + 1) % params_.script.size();
      segment_ = params_.script[segment_index_];
    }
    segment_end_s_ += segment_.duration_s;
  }
  stick_roll_ = segment_.roll;
  stick_pitch_ = segment_.pitch;
  stick_yaw_ = segment_.yaw;
  stick_thrust_ = segment_.thrust;
}

void Pilot::flyManoeuvres(double tau_s, const PilotObservation& seen) {
  if (num_manoeuvres_ == 0 || !(cycle_s_ > 0.0)) return;
  double tc = std::fmod(tau_s, cycle_s_);
  int i = 0;
  for (; i < num_manoeuvres_ - 1; ++i) {
    const double seg = kTravel_s + manoeuvres_[i].push_s;
    if (tc < seg) break;
    tc -= seg;
  }
  const Manoeuvre& m = manoeuvres_[i];
  PilotOutput& out = output_;
  out.manoeuvre = i;
  out.aim_m = m.home_m;
  const bool pushing = tc >= kTravel_s;
  if (pushing && m.direction.squaredNorm() > 0.0) {
    setFullStick(m.direction, seen.yaw_rad);
  } else {
    setSticksFromAcceleration(gentleTo(m.home_m.head<2>(), seen), seen.yaw_rad);
  }
  if (pushing && m.thrust_mode > 0) {
    stick_thrust_ = 1.0;
  } else if (pushing && m.thrust_mode < 0) {
    stick_thrust_ = 0.0;
  } else {
    setThrustFromAcceleration(altitudeAcceleration(m.home_m.z(), 0.0, 0.0, seen, true));
  }
  if (pushing) {
    stick_noise_on_ = false;  // Full stick is full: the stick is against its gate.
    out.pushing = true;
    out.push_direction = Eigen::Vector3d(m.direction.x(), m.direction.y(), m.thrust_mode);
  }
}

double Pilot::expertSpeed() const {
  return params_.scene.kind == PilotSceneKind::kObstacle ? kExpertObstacleSpeed_mps
                                                         : kExpertSpeed_mps;
}

void Pilot::flyPath(double tau_s, const PilotObservation& seen) {
  Eigen::Vector2d a;
  PathReference ref;
  if (params_.profile == PilotProfile::kExpert) {
    // Feed-forward of the reference now, feedback against the reference of the moment it saw.
    ref = expertReference(tau_s, expertSpeed());
    const PathReference then = expertReference(tau_s - delay_samples_ * dt_s_, expertSpeed());
    a = ref.a + kExpertKp_per_s2 * (then.p - seen.position_m.head<2>()) +
        kExpertKd_per_s * (then.v - seen.velocity_mps.head<2>());
  } else if (params_.profile == PilotProfile::kTrimmingExpert) {
    // The same plan, on a noisy view, with the trim: ∫ of the position error, bounded.
    ref = expertReference(tau_s, expertSpeed());
    const PathReference then = expertReference(tau_s - delay_samples_ * dt_s_, expertSpeed());
    const PilotObservation view = perceived(seen);
    const Eigen::Vector2d e = then.p - view.position_m.head<2>();
    position_integral_m_s_ =
        clampNorm(position_integral_m_s_ + e * dt_s_, kTrimmerMaxTrim_mps2 / kTrimmerKi_per_s3);
    a = ref.a + kTrimmerKp_per_s2 * e + kTrimmerKd_per_s * (then.v - view.velocity_mps.head<2>()) +
        kTrimmerKi_per_s3 * position_integral_m_s_;
  } else {
    ref = pathReference(tau_s, kNoviceSpeed_mps);
    a = kNoviceKp_per_s2 * (ref.p - seen.position_m.head<2>()) +
        kNoviceKd_per_s * (ref.v - seen.velocity_mps.head<2>()) + novicePanic(seen);
  }
  setSticksFromAcceleration(a, seen.yaw_rad);
  const double az = altitudeAcceleration(flight_height_m_, 0.0, 0.0, seen, true);
  if (params_.profile == PilotProfile::kNovice) {
    // Yaw: random twitches, and a slow correction of the heading it sees.
    stick_yaw_ =
        yaw_noise_ * noise_gain_ * noise_yaw_.x2 -
        kNoviceYawHold_per_s * std::remainder(seen.yaw_rad, 2.0 * kPi) / params_.max_yaw_rate_radps;
  }
  setThrustFromAcceleration(az);
  output_.aim_m = Eigen::Vector3d(ref.p.x(), ref.p.y(), flight_height_m_);
}

void Pilot::flyCircler(double tau_s, const PilotObservation& seen) {
  // It looks ahead by its reaction time (position along the velocity, velocity turned by the
  // seen rate of turn): without that, the radial/tangential frame it thinks in lags by
  // v·delay/ρ, its lean into the turn gets a forward component and the speed runs away.
  const double lead_s = delay_samples_ * dt_s_;
  const Eigen::Vector2d d_seen = seen.position_m.head<2>() - circle_center_;
  const Eigen::Vector2d v_seen = seen.velocity_mps.head<2>();
  const double turn_rate =
      (d_seen.x() * v_seen.y() - d_seen.y() * v_seen.x()) / std::max(d_seen.squaredNorm(), 0.04);
  const double turn = turn_rate * lead_s;
  const Eigen::Vector2d v(std::cos(turn) * v_seen.x() - std::sin(turn) * v_seen.y(),
                          std::sin(turn) * v_seen.x() + std::cos(turn) * v_seen.y());
  const Eigen::Vector2d d = d_seen + v_seen * lead_s;
  const double rho = d.norm();
  const Eigen::Vector2d e_r = rho > 0.05 ? Eigen::Vector2d(d / rho) : Eigen::Vector2d(1.0, 0.0);
  const Eigen::Vector2d e_t = circler_direction_ * Eigen::Vector2d(-e_r.y(), e_r.x());
  const double speed = circler_speed_mps_ * cubicStep(tau_s / kRamp_s);
  const double v_t = v.dot(e_t);
  const Eigen::Vector2d v_des =
      speed * e_t + circler_gain_ * kCirclerKr_per_s * (circle_radius_m_ - rho) * e_r;
  // Leaning into the turn (centripetal v²/ρ), misjudged by circler_lean_.
  const Eigen::Vector2d a = -circler_lean_ * v_t * v_t / std::max(rho, 0.2) * e_r +
                            circler_gain_ * kCirclerKv_per_s * (v_des - v);
  setSticksFromAcceleration(a, seen.yaw_rad);
  setThrustFromAcceleration(altitudeAcceleration(flight_height_m_, 0.0, 0.0, seen, true));
  const Eigen::Vector2d aim = circle_center_ + circle_radius_m_ * e_r;
  output_.aim_m = Eigen::Vector3d(aim.x(), aim.y(), flight_height_m_);
}

void Pilot::alongTheNearestWall(const PilotObservation& seen) {
  const SceneWall w = nearestSceneWall(params_.scene, seen.position_m.head<2>());
  const Eigen::Vector2d into = -w.inward;
  const Eigen::Vector2d along(-into.y(), into.x());
  const double into_stick = stick_roll_, along_stick = stick_pitch_;
  const double deflection = std::max(std::fabs(into_stick), std::fabs(along_stick));
  stick_roll_ = stick_pitch_ = 0.0;
  if (!(deflection > 0.0)) return;
  setFullStick(into_stick * into + along_stick * along, seen.yaw_rad);
  stick_roll_ *= deflection;
  stick_pitch_ *= deflection;
}

void Pilot::flyYawingSlammer(double tau_s, const PilotObservation& seen) {
  const SlammerDecision d = slammer_.next(tau_s, seen.position_m.head<2>());
  setFullStick(d.direction, seen.yaw_rad);
  stick_yaw_ = d.yaw_stick;
  if (d.thrust_mode > 0) {
    stick_thrust_ = 1.0;
  } else if (d.thrust_mode < 0) {
    stick_thrust_ = 0.0;
  } else {
    setThrustFromAcceleration(altitudeAcceleration(d.height_m, 0.0, 0.0, seen, true));
  }
  stick_noise_on_ = false;
  PilotOutput& out = output_;
  out.manoeuvre = d.attack;
  out.pushing = d.sliding;
  if (d.sliding) {
    const Eigen::Vector2d u = d.direction.normalized();
    out.push_direction = Eigen::Vector3d(u.x(), u.y(), d.thrust_mode);
  }
  out.aim_m = Eigen::Vector3d(d.target_xy_m.x(), d.target_xy_m.y(), d.height_m);
}

PilotObservation Pilot::perceived(const PilotObservation& seen) const {
  PilotObservation view = seen;
  view.position_m.x() += kTrimmerPositionNoise_m * noise_gain_ * noise_x_.x2;
  view.position_m.y() += kTrimmerPositionNoise_m * noise_gain_ * noise_y_.x2;
  view.velocity_mps.x() += kTrimmerVelocityNoise_mps * noise_gain_ * noise_vx_.x2;
  view.velocity_mps.y() += kTrimmerVelocityNoise_mps * noise_gain_ * noise_vy_.x2;
  return view;
}

Eigen::Vector2d Pilot::gentleTo(const Eigen::Vector2d& target_xy,
                                const PilotObservation& seen) const {
  const Eigen::Vector2d v_des =
      clampNorm(kGentleKp_per_s * (target_xy - seen.position_m.head<2>()), kGentleMaxSpeed_mps);
  return clampNorm(kGentleKv_per_s * (v_des - seen.velocity_mps.head<2>()), kGentleMaxAccel_mps2);
}

double Pilot::altitudeAcceleration(double z_ref_m, double vz_ref_mps, double az_ff_mps2,
                                   const PilotObservation& seen, bool integrate) {
  const double e = z_ref_m - seen.position_m.z();
  if (integrate && alt_ki_ > 0.0) {
    altitude_integral_m_s_ = clampAbs(altitude_integral_m_s_ + e * dt_s_, kMaxTrim_mps2 / alt_ki_);
  }
  const double a = az_ff_mps2 + alt_kp_ * e + alt_kd_ * (vz_ref_mps - seen.velocity_mps.z()) +
                   alt_ki_ * altitude_integral_m_s_;
  return clampAbs(a, kMaxVerticalAccel_mps2);
}

Eigen::Vector2d Pilot::novicePanic(const PilotObservation& seen) const {
  // Sum over the horizontal boundaries it is close to: a stiff one-sided PD on the distance,
  // along the inward normal n.
  const PilotScene& s = params_.scene;
  const Eigen::Vector2d v = seen.velocity_mps.head<2>();
  // In a narrow tube both walls would be "near" everywhere and the two stiff, delayed kicks
  // would add up to an unstable spring: only the outer quarter of the annulus on either side
  // counts as near there.
  const double near_m =
      s.kind == PilotSceneKind::kTube
          ? std::min(kPanicDistance_m, 0.25 * (s.tube_outer_radius_m - s.tube_inner_radius_m))
          : kPanicDistance_m;
  std::array<SceneWall, kMaxSceneWalls> walls;
  const int num_walls = sceneWalls(s, seen.position_m.head<2>(), &walls);
  Eigen::Vector2d a = Eigen::Vector2d::Zero();
  for (int i = 0; i < num_walls; ++i) {
    const SceneWall& w = walls[i];
    if (w.distance_m < near_m) {
      // Deep past a wall it yanks no harder than 0.3 m past: no runaway anti-spring about the
      // tube axis once it is inside the inner cylinder.
      const double depth = std::min(near_m - w.distance_m, near_m + 0.3);
      a += (kPanicKp_per_s2 * depth - kPanicKd_per_s * v.dot(w.inward)) * w.inward;
    }
  }
  return clampNorm(a, kPanicMaxAccel_mps2);
}

// ------------------------------------------------------------------------------------------
// Sticks.

void Pilot::setSticksFromAcceleration(const Eigen::Vector2d& a_xy_mps2, double yaw_rad) {
  // Eq. (7) in the yaw-aligned frame: θ = a_x'/g, φ = −a_y'/g; a vector past the tilt limit is
  // scaled down as a whole so the push keeps its direction.
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  const double ax = c * a_xy_mps2.x() + s * a_xy_mps2.y();
  const double ay = -s * a_xy_mps2.x() + c * a_xy_mps2.y();
  double roll = -ay / kGravity_mps2 / params_.max_tilt_rad;
  double pitch = ax / kGravity_mps2 / params_.max_tilt_rad;
  const double m = std::max(std::fabs(roll), std::fabs(pitch));
  if (m > 1.0) {
    roll /= m;
    pitch /= m;
  }
  stick_roll_ = roll;
  stick_pitch_ = pitch;
}

void Pilot::setFullStick(const Eigen::Vector2d& direction, double yaw_rad) {
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  const double dx = c * direction.x() + s * direction.y();
  const double dy = -s * direction.x() + c * direction.y();
  const double m = std::max(std::fabs(dx), std::fabs(dy));
  if (!(m > 0.0)) return;
  stick_pitch_ = dx / m;
  stick_roll_ = -dy / m;
}

void Pilot::setThrustFromAcceleration(double az_mps2) {
  // F = m̂·(g + a_z) (eq. (7), no tilt compensation: that is how a person thinks), eq. (13)⁻¹.
  const double thrust_n = mass_estimate_kg_ * (kGravity_mps2 + az_mps2);
  const double pwm = thrust_n > 0.0 ? thrustToPwm(params_.thrust_map, thrust_n) : 0.0;
  stick_thrust_ = pwm / params_.thrust_pwm_max;
  if (stick_noise_on_) stick_thrust_ += thrust_noise_ * noise_gain_ * noise_thrust_.x2;
}

void Pilot::finishSample() {
  // Whole steps of stick_resolution, at most full deflection (a whole number of steps).
  const double res = params_.stick_resolution;
  const double max_steps = std::floor(1.0 / res + 1e-9);
  auto quantise = [res, max_steps](double x, double lo) {
    if (!std::isfinite(x)) x = 0.0;
    const double steps = std::round(std::max(lo, std::min(1.0, x)) / res);
    return std::max(lo * max_steps, std::min(max_steps, steps)) * res;
  };
  CrazyflieCommand& c = output_.command;
  c.roll_rad = quantise(stick_roll_, -1.0) * params_.max_tilt_rad;
  c.pitch_rad = quantise(stick_pitch_, -1.0) * params_.max_tilt_rad;
  c.yaw_rate_radps = quantise(stick_yaw_, -1.0) * params_.max_yaw_rate_radps;
  c.thrust_pwm = quantise(stick_thrust_, 0.0) * params_.thrust_pwm_max;
}

const char* toString(PilotPhase phase) {
  switch (phase) {
    case PilotPhase::kIdle:
      return "idle";
    case PilotPhase::kArming:
      return "arming";
    case PilotPhase::kTakeoff:
      return "takeoff";
    case PilotPhase::kFlying:
      return "flying";
    case PilotPhase::kLanding:
      return "landing";
    case PilotPhase::kDone:
      return "done";
  }
  return "unknown";
}

PilotObservation observeVehicle(const Eigen::Vector3d& position_m,
                                const Eigen::Vector3d& velocity_mps,
                                const Eigen::Quaterniond& orientation) {
  PilotObservation seen;
  seen.position_m = position_m;
  seen.velocity_mps = velocity_mps;
  seen.yaw_rad = eulerZxyFromRotation(orientation.toRotationMatrix()).z();
  return seen;
}

}  // namespace cbf_teleop
