// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/sim/quadrotor_sim.h"

#include <algorithm>
#include <cmath>

#include "cbf_teleop/core/angles.h"
#include "cbf_teleop/core/attitude_map.h"
#include "cbf_teleop/sim/random.h"

namespace cbf_teleop {
namespace {

constexpr double kMotorPwmMax = 65535.0;

bool finite(double x) { return std::isfinite(x); }

// True when period = n·step for an integer n ≥ 1 (relative tolerance 1e-6).
bool isMultipleOf(double period_s, double step_s, int* n) {
  if (!(period_s > 0.0) || !(step_s > 0.0) || !finite(period_s / step_s)) return false;
  const double ratio = period_s / step_s;
  const double rounded = std::round(ratio);
  if (rounded < 1.0 || rounded > 1e9 || std::fabs(ratio - rounded) > 1e-6 * rounded) return false;
  if (n != nullptr) *n = static_cast<int>(rounded);
  return true;
}

// SplitMix64: turns one user seed into independent engine seeds.
std::uint64_t splitMix64(std::uint64_t* x) {
  std::uint64_t z = (*x += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

double wrapPi(double a) { return std::remainder(a, 2.0 * kPi); }

Eigen::Quaterniond yawOnly(const Eigen::Quaterniond& q) {
  const double yaw = eulerZxyFromRotation(q.toRotationMatrix()).z();
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
}

// exp of a rotation vector as a unit quaternion.
Eigen::Quaterniond quaternionExp(const Eigen::Vector3d& rotation_vector) {
  const double angle = rotation_vector.norm();
  if (angle < 1e-12) {
    return Eigen::Quaterniond(1.0, 0.5 * rotation_vector.x(), 0.5 * rotation_vector.y(),
                              0.5 * rotation_vector.z())
        .normalized();
  }
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, rotation_vector / angle));
}

// Squared distance from a point to an axis-aligned box (0 inside).
double squaredDistanceToBox(const Eigen::Vector3d& p, const ObstacleBox& box) {
  const Eigen::Vector3d d = ((p - box.center_m).cwiseAbs() - box.half_extents_m).cwiseMax(0.0);
  return d.squaredNorm();
}

void checkPositive(double value, const char* field, std::vector<std::string>* errors) {
  if (!finite(value) || !(value > 0.0)) errors->push_back(std::string(field) + ": must be > 0");
}

void checkNonNegative(double value, const char* field, std::vector<std::string>* errors) {
  if (!finite(value) || !(value >= 0.0)) errors->push_back(std::string(field) + ": must be >= 0");
}

void checkNonNegative(const Eigen::Vector3d& value, const char* field,
                      std::vector<std::string>* errors) {
  if (!value.allFinite() || !(value.minCoeff() >= 0.0)) {
    errors->push_back(std::string(field) + ": every component must be finite and >= 0");
  }
}

}  // namespace

std::vector<std::string> QuadrotorSimParams::validate() const {
  std::vector<std::string> e;
  checkPositive(mass_kg, "mass_kg", &e);
  if (!inertia_diag_kg_m2.allFinite() || !(inertia_diag_kg_m2.minCoeff() > 0.0)) {
    e.push_back("inertia_diag_kg_m2: every component must be finite and > 0");
  } else {
    const Eigen::Vector3d& j = inertia_diag_kg_m2;
    // Triangle inequality of principal moments; 1e-9 relative slack for planar bodies.
    const double slack = 1e-9 * j.sum();
    if (j.x() + j.y() < j.z() - slack || j.y() + j.z() < j.x() - slack ||
        j.z() + j.x() < j.y() - slack) {
      e.push_back("inertia_diag_kg_m2: each moment must be <= the sum of the other two");
    }
  }
  checkNonNegative(gravity_mps2, "gravity_mps2", &e);
  checkNonNegative(body_linear_drag_n_per_mps, "body_linear_drag_n_per_mps", &e);
  checkPositive(arm_length_m, "arm_length_m", &e);
  for (const std::string& m : thrust_map.validate()) e.push_back("thrust_map." + m);
  if (thrust_map.num_rotors != 4) e.push_back("thrust_map.num_rotors: must be 4");
  if (finite(thrust_map.c2_n_per_pwm2) && finite(thrust_map.c1_n_per_pwm) &&
      finite(thrust_map.c0_n)) {
    // Each motor may see any PWM in [0, 65535]: the map must be increasing and >= 0 there.
    const double c2 = thrust_map.c2_n_per_pwm2, c1 = thrust_map.c1_n_per_pwm;
    if (!(c1 >= 0.0) || !(c1 + 2.0 * c2 * kMotorPwmMax >= 0.0) || !(thrust_map.c0_n >= 0.0)) {
      e.push_back("thrust_map: eq. (13) must be >= 0 and non-decreasing on PWM 0..65535");
    }
  }
  checkNonNegative(torque_to_thrust_ratio_m, "torque_to_thrust_ratio_m", &e);
  checkPositive(motor_time_constant_s, "motor_time_constant_s", &e);
  if (!thrust_axis_tilt_rad.allFinite() ||
      !(thrust_axis_tilt_rad.cwiseAbs().maxCoeff() <= 10.0 * kDegToRad)) {
    e.push_back("thrust_axis_tilt_rad: each component must be in [-10 deg, 10 deg]");
  }

  if (!finite(physics_step_s) || !(physics_step_s > 0.0) || !(physics_step_s <= 0.01)) {
    e.push_back("physics_step_s: must be in (0, 0.01]");
  }
  const bool step_ok = finite(physics_step_s) && physics_step_s > 0.0;
  if (!finite(controller_rate_hz) || !(controller_rate_hz > 0.0)) {
    e.push_back("controller_rate_hz: must be > 0");
  } else if (step_ok && !isMultipleOf(1.0 / controller_rate_hz, physics_step_s, nullptr)) {
    e.push_back("controller_rate_hz: its period must be a whole multiple of physics_step_s");
  }

  const AttitudeControllerGains& g = attitude_gains;
  checkNonNegative(g.angle_kp_per_s, "attitude_gains.angle_kp_per_s", &e);
  checkNonNegative(g.angle_ki_per_s2, "attitude_gains.angle_ki_per_s2", &e);
  checkNonNegative(g.angle_integral_limit_rad_s, "attitude_gains.angle_integral_limit_rad_s", &e);
  checkNonNegative(g.rate_kp_pwm_s_per_rad, "attitude_gains.rate_kp_pwm_s_per_rad", &e);
  checkNonNegative(g.rate_ki_pwm_per_rad, "attitude_gains.rate_ki_pwm_per_rad", &e);
  checkNonNegative(g.rate_kd_pwm_s2_per_rad, "attitude_gains.rate_kd_pwm_s2_per_rad", &e);
  checkNonNegative(g.rate_integral_limit_rad, "attitude_gains.rate_integral_limit_rad", &e);
  checkNonNegative(g.yaw_rate_kp_pwm_s_per_rad, "attitude_gains.yaw_rate_kp_pwm_s_per_rad", &e);
  checkNonNegative(g.yaw_rate_ki_pwm_per_rad, "attitude_gains.yaw_rate_ki_pwm_per_rad", &e);
  checkNonNegative(g.yaw_rate_integral_limit_rad, "attitude_gains.yaw_rate_integral_limit_rad", &e);
  checkPositive(g.output_limit_pwm, "attitude_gains.output_limit_pwm", &e);

  if (!finite(thrust_deadband_pwm) || !(thrust_deadband_pwm >= 0.0) ||
      !(thrust_deadband_pwm <= kMotorPwmMax)) {
    e.push_back("thrust_deadband_pwm: must be in [0, 65535]");
  }
  checkPositive(command_level_timeout_s, "command_level_timeout_s", &e);
  if (!finite(command_stop_timeout_s) || !(command_stop_timeout_s > command_level_timeout_s)) {
    e.push_back("command_stop_timeout_s: must be finite and > command_level_timeout_s");
  }

  if (!room_min_m.allFinite() || !room_max_m.allFinite() ||
      !((room_max_m - room_min_m).minCoeff() > 0.0)) {
    e.push_back("room_min_m, room_max_m: must be finite with room_min_m < room_max_m");
  }
  checkNonNegative(collision_radius_m, "collision_radius_m", &e);
  if (room_min_m.allFinite() && room_max_m.allFinite() && finite(collision_radius_m) &&
      !((room_max_m - room_min_m).head<2>().minCoeff() > 2.0 * collision_radius_m)) {
    e.push_back("collision_radius_m: the room must be wider than the vehicle");
  }
  checkPositive(floor_crash_speed_mps, "floor_crash_speed_mps", &e);
  if (!finite(floor_crash_tilt_rad) || !(floor_crash_tilt_rad > 0.0) ||
      !(floor_crash_tilt_rad <= kPi)) {
    e.push_back("floor_crash_tilt_rad: must be in (0, pi]");
  }
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const ObstacleBox& b = obstacles[i];
    if (!b.center_m.allFinite() || !b.half_extents_m.allFinite() ||
        !(b.half_extents_m.minCoeff() > 0.0)) {
      e.push_back("obstacles[" + std::to_string(i) +
                  "]: center_m must be finite and half_extents_m finite and > 0");
    }
  }

  if (!wind_mean_force_n.allFinite()) e.push_back("wind_mean_force_n: must be finite");
  checkNonNegative(wind_gust_std_n, "wind_gust_std_n", &e);
  if (wind_enabled) checkPositive(wind_correlation_time_s, "wind_correlation_time_s", &e);

  if (!finite(mocap_rate_hz) || !(mocap_rate_hz > 0.0)) {
    e.push_back("mocap_rate_hz: must be > 0");
  } else if (step_ok && !isMultipleOf(1.0 / mocap_rate_hz, physics_step_s, nullptr)) {
    e.push_back("mocap_rate_hz: its period must be a whole multiple of physics_step_s");
  }
  checkNonNegative(mocap_latency_s, "mocap_latency_s", &e);
  if (finite(mocap_latency_s) && finite(mocap_rate_hz) &&
      !(mocap_latency_s * mocap_rate_hz + 2.0 <= QuadrotorSim::kMocapBufferSize)) {
    e.push_back("mocap_latency_s: latency * mocap_rate_hz + 2 must be <= " +
                std::to_string(QuadrotorSim::kMocapBufferSize) + " (buffer size)");
  }
  checkNonNegative(mocap_position_noise_std_m, "mocap_position_noise_std_m", &e);
  checkNonNegative(mocap_orientation_noise_std_rad, "mocap_orientation_noise_std_rad", &e);
  if (!finite(mocap_dropout_fraction) || !(mocap_dropout_fraction >= 0.0) ||
      !(mocap_dropout_fraction <= 0.9)) {
    e.push_back("mocap_dropout_fraction: must be in [0, 0.9]");
  }
  if (mocap_outages.size() > static_cast<std::size_t>(QuadrotorSim::kMaxMocapOutages)) {
    e.push_back("mocap_outages: at most " + std::to_string(QuadrotorSim::kMaxMocapOutages));
  }
  for (std::size_t i = 0; i < mocap_outages.size(); ++i) {
    for (const std::string& rule : mocap_outages[i].validate()) {
      e.push_back("mocap_outages[" + std::to_string(i) + "]." + rule);
    }
  }
  return e;
}

std::vector<std::string> MocapOutage::validate() const {
  std::vector<std::string> e;
  if (!finite(start_s)) e.emplace_back("start_s: must be finite");
  if (!finite(duration_s) || !(duration_s > 0.0) || !(duration_s <= 600.0)) {
    e.emplace_back("duration_s: must be in (0, 600]");
  }
  return e;
}

QuadrotorSimParams crazyflie2SimParams() {
  QuadrotorSimParams p;
  p.mass_kg = 0.033;
  p.inertia_diag_kg_m2 = Eigen::Vector3d(1.66e-5, 1.67e-5, 2.93e-5);
  p.gravity_mps2 = kGravity_mps2;
  p.body_linear_drag_n_per_mps = Eigen::Vector3d::Zero();
  p.arm_length_m = 0.046;
  p.thrust_map = crazyflie2ThrustMap();
  p.torque_to_thrust_ratio_m = 0.006;
  p.motor_time_constant_s = 0.03;

  p.physics_step_s = 0.001;
  p.controller_rate_hz = 500.0;
  // The firmware's PID gains (degrees) converted to radians, with the angle kp raised from 6
  // to 6.5 /s: a 20° step then reaches 63 % in 0.15 s with about 6 % overshoot.
  AttitudeControllerGains& g = p.attitude_gains;
  g.angle_kp_per_s = 6.5;
  g.angle_ki_per_s2 = 3.0;
  g.angle_integral_limit_rad_s = 20.0 * kDegToRad;
  g.rate_kp_pwm_s_per_rad = 250.0 / kDegToRad;
  g.rate_ki_pwm_per_rad = 500.0 / kDegToRad;
  g.rate_kd_pwm_s2_per_rad = 2.5 / kDegToRad;
  g.rate_integral_limit_rad = 33.3 * kDegToRad;
  g.yaw_rate_kp_pwm_s_per_rad = 120.0 / kDegToRad;
  g.yaw_rate_ki_pwm_per_rad = 16.7 / kDegToRad;
  g.yaw_rate_integral_limit_rad = 166.7 * kDegToRad;
  g.output_limit_pwm = 32767.0;

  p.thrust_deadband_pwm = 1000.0;
  p.command_level_timeout_s = 0.5;
  p.command_stop_timeout_s = 2.0;

  p.room_min_m = Eigen::Vector3d(-2.5, -2.5, 0.0);
  p.room_max_m = Eigen::Vector3d(2.5, 2.5, 3.0);
  p.collision_radius_m = 0.07;
  p.floor_crash_speed_mps = 0.5;
  p.floor_crash_tilt_rad = 45.0 * kDegToRad;

  p.wind_enabled = false;
  p.wind_mean_force_n = Eigen::Vector3d::Zero();
  p.wind_gust_std_n = 0.0;
  p.wind_correlation_time_s = 1.0;

  p.mocap_rate_hz = 100.0;
  p.mocap_latency_s = 0.010;
  p.mocap_position_noise_std_m = 0.001;
  p.mocap_orientation_noise_std_rad = 0.003;
  p.seed = 1;
  return p;
}

AttitudeControllerGains scaleAttitudeResponse(const AttitudeControllerGains& gains,
                                              double time_scale) {
  // With t' = s·t, J·θ̈ = k_r·(k_a·(θ_ref − θ) − θ̇) + … keeps its form when both proportional
  // gains scale by 1/s, the integral gains by 1/s² and the derivative gain not at all.
  AttitudeControllerGains g = gains;
  const double s = time_scale;
  g.angle_kp_per_s /= s;
  g.angle_ki_per_s2 /= s * s;
  g.angle_integral_limit_rad_s *= s;
  g.rate_kp_pwm_s_per_rad /= s;
  g.rate_ki_pwm_per_rad /= s * s;
  return g;
}

const char* crashReasonName(CrashReason reason) {
  switch (reason) {
    case CrashReason::kNone:
      return "no crash";
    case CrashReason::kFloorImpactSpeed:
      return "floor impact too fast";
    case CrashReason::kFloorImpactTilt:
      return "floor impact too tilted";
    case CrashReason::kWall:
      return "hit a wall";
    case CrashReason::kCeiling:
      return "hit the ceiling";
    case CrashReason::kObstacle:
      return "hit an obstacle";
  }
  return "unknown";
}

namespace {

// The rigid-body part of the state, and (as Derivative) its time derivative, eq. (2)–(5).
struct RigidBody {
  Eigen::Vector3d position;
  Eigen::Vector3d velocity;
  Eigen::Vector4d quaternion;  // (w, x, y, z), not necessarily unit inside RK4
  Eigen::Vector3d body_rate;
};
using Derivative = RigidBody;

}  // namespace

QuadrotorSim::QuadrotorSim(const QuadrotorSimParams& params) : params_(params) {
  valid_ = params_.validate().empty();
  if (!valid_) return;
  step_s_ = params_.physics_step_s;
  isMultipleOf(1.0 / params_.controller_rate_hz, step_s_, &controller_every_steps_);
  isMultipleOf(1.0 / params_.mocap_rate_hz, step_s_, &mocap_every_steps_);
  const double d = params_.arm_length_m / std::sqrt(2.0);
  rotor_xy_m_ = {Eigen::Vector2d(d, -d), Eigen::Vector2d(-d, -d), Eigen::Vector2d(-d, d),
                 Eigen::Vector2d(d, d)};
  rotor_yaw_sign_ << -1.0, 1.0, -1.0, 1.0;
  reset(Eigen::Vector3d::Zero(), 0.0, 0.0);
}

void QuadrotorSim::resetCommon(double t_s) {
  const Eigen::Vector3d position = state_.position_m;
  const Eigen::Vector3d velocity = state_.velocity_mps;
  const Eigen::Quaterniond orientation = state_.orientation;
  const Eigen::Vector3d body_rate = state_.body_rate_radps;
  const Eigen::Vector4d thrust = state_.motor_thrust_n;
  state_ = QuadrotorState();
  state_.position_m = position;
  state_.velocity_mps = velocity;
  state_.orientation = orientation.normalized();
  state_.body_rate_radps = body_rate;
  state_.motor_thrust_n = thrust;
  state_.time_s = t_s;
  state_.wind_force_n = params_.wind_enabled ? params_.wind_mean_force_n : Eigen::Vector3d::Zero();
  crash_ = CrashReport();
  reset_time_s_ = t_s;
  step_count_ = 0;
  last_command_ = CrazyflieCommand();
  last_command_time_s_ = t_s;
  has_command_ = false;
  roll_angle_ = pitch_angle_ = roll_rate_ = pitch_rate_ = yaw_rate_ = PidState();
  motor_target_thrust_n_.setZero();

  std::uint64_t s = params_.seed;
  wind_rng_.seed(splitMix64(&s));
  mocap_rng_.seed(splitMix64(&s));
  dropout_rng_.seed(splitMix64(&s));
  wind_has_spare_ = mocap_has_spare_ = false;
  wind_spare_ = mocap_spare_ = 0.0;
  mocap_head_ = mocap_count_ = 0;
  mocap_dropped_ = 0;

  const double floor_z = params_.room_min_m.z();
  if (state_.position_m.z() <= floor_z) restOnFloor();
}

void QuadrotorSim::reset(const Eigen::Vector3d& position_m, double yaw_rad, double t_s) {
  if (!valid_) return;
  state_.position_m = position_m;
  state_.velocity_mps.setZero();
  state_.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()));
  state_.body_rate_radps.setZero();
  state_.motor_thrust_n.setZero();
  resetCommon(t_s);
  sampleMocap();
}

void QuadrotorSim::resetToState(const QuadrotorState& state) {
  if (!valid_) return;
  state_.position_m = state.position_m;
  state_.velocity_mps = state.velocity_mps;
  state_.orientation = state.orientation;
  state_.body_rate_radps = state.body_rate_radps;
  state_.motor_thrust_n = state.motor_thrust_n.cwiseMax(0.0);
  resetCommon(state.time_s);
  sampleMocap();
}

void QuadrotorSim::setCommand(const CrazyflieCommand& command, double t_s) {
  if (!valid_) return;
  stepTo(t_s);
  CrazyflieCommand c;
  c.roll_rad = finite(command.roll_rad) ? command.roll_rad : 0.0;
  c.pitch_rad = finite(command.pitch_rad) ? command.pitch_rad : 0.0;
  c.yaw_rate_radps = finite(command.yaw_rate_radps) ? command.yaw_rate_radps : 0.0;
  c.thrust_pwm = (finite(command.thrust_pwm) && command.thrust_pwm >= params_.thrust_deadband_pwm)
                     ? std::min(command.thrust_pwm, kMotorPwmMax)
                     : 0.0;
  if (state_.thrust_locked) {
    if (c.thrust_pwm != 0.0) return;
    state_.thrust_locked = false;
  }
  last_command_ = c;
  last_command_time_s_ = std::max(t_s, state_.time_s);
  has_command_ = true;
  updateSetpoint();
}

void QuadrotorSim::stepTo(double t_s) {
  if (!valid_ || !finite(t_s)) return;
  const double target_steps = std::floor((t_s - reset_time_s_) / step_s_ + 1e-6);
  if (!(target_steps > static_cast<double>(step_count_))) return;
  const auto target = static_cast<std::int64_t>(target_steps);
  while (step_count_ < target) step();
}

void QuadrotorSim::step() {
  if (step_count_ % controller_every_steps_ == 0) {
    updateSetpoint();
    runController();
  }
  updateWind();
  if (!state_.crashed) {
    if (state_.on_floor && !liftsOff()) {
      // Resting: only the motors evolve (exact first-order response to a held input).
      const double decay = std::exp(-step_s_ / params_.motor_time_constant_s);
      state_.motor_thrust_n =
          motor_target_thrust_n_ + (state_.motor_thrust_n - motor_target_thrust_n_) * decay;
      restOnFloor();
    } else {
      state_.on_floor = false;
      integrateFlight();
      checkCollisions();
    }
  }
  ++step_count_;
  state_.time_s = reset_time_s_ + static_cast<double>(step_count_) * step_s_;
  if (step_count_ % mocap_every_steps_ == 0) sampleMocap();
}

void QuadrotorSim::updateSetpoint() {
  CrazyflieCommand sp;
  state_.levelled_out = false;
  state_.stopped = false;
  if (!state_.thrust_locked && has_command_) {
    const double age_s = state_.time_s - last_command_time_s_;
    if (age_s > params_.command_stop_timeout_s) {
      state_.levelled_out = true;
      state_.stopped = true;
    } else if (age_s > params_.command_level_timeout_s) {
      state_.levelled_out = true;
      sp.thrust_pwm = last_command_.thrust_pwm;
    } else {
      sp = last_command_;
    }
  }
  state_.setpoint = sp;
}

void QuadrotorSim::runController() {
  const double thrust_pwm = state_.setpoint.thrust_pwm;
  if (state_.crashed || !(thrust_pwm > 0.0)) {
    // Firmware: zero thrust stops every motor and resets the PIDs.
    roll_angle_ = pitch_angle_ = roll_rate_ = pitch_rate_ = yaw_rate_ = PidState();
    state_.motor_pwm.setZero();
    motor_target_thrust_n_.setZero();
    state_.motors_running = false;
    return;
  }
  const AttitudeControllerGains& g = params_.attitude_gains;
  const double dt = step_s_ * controller_every_steps_;
  const Eigen::Vector3d euler = eulerZxyFromRotation(state_.orientation.toRotationMatrix());
  const Eigen::Vector3d& omega = state_.body_rate_radps;

  auto pid = [dt](PidState* s, double error, double kp, double ki, double kd, double limit) {
    s->integral = std::clamp(s->integral + error * dt, -limit, limit);
    // No derivative kick on the first sample after a reset.
    const double derivative = s->has_previous ? (error - s->previous_error) / dt : 0.0;
    s->previous_error = error;
    s->has_previous = true;
    return kp * error + ki * s->integral + kd * derivative;
  };

  const double roll_rate_des =
      pid(&roll_angle_, state_.setpoint.roll_rad - euler.x(), g.angle_kp_per_s, g.angle_ki_per_s2,
          0.0, g.angle_integral_limit_rad_s);
  const double pitch_rate_des =
      pid(&pitch_angle_, wrapPi(state_.setpoint.pitch_rad - euler.y()), g.angle_kp_per_s,
          g.angle_ki_per_s2, 0.0, g.angle_integral_limit_rad_s);
  const double limit = g.output_limit_pwm;
  const double ux =
      std::clamp(pid(&roll_rate_, roll_rate_des - omega.x(), g.rate_kp_pwm_s_per_rad,
                     g.rate_ki_pwm_per_rad, g.rate_kd_pwm_s2_per_rad, g.rate_integral_limit_rad),
                 -limit, limit);
  const double uy =
      std::clamp(pid(&pitch_rate_, pitch_rate_des - omega.y(), g.rate_kp_pwm_s_per_rad,
                     g.rate_ki_pwm_per_rad, g.rate_kd_pwm_s2_per_rad, g.rate_integral_limit_rad),
                 -limit, limit);
  const double uz = std::clamp(
      pid(&yaw_rate_, state_.setpoint.yaw_rate_radps - omega.z(), g.yaw_rate_kp_pwm_s_per_rad,
          g.yaw_rate_ki_pwm_per_rad, 0.0, g.yaw_rate_integral_limit_rad),
      -limit, limit);

  const double r = 0.5 * ux, p = 0.5 * uy;
  Eigen::Vector4d pwm(thrust_pwm - r - p - uz, thrust_pwm - r + p + uz, thrust_pwm + r + p - uz,
                      thrust_pwm + r - p + uz);
  pwm = pwm.cwiseMax(0.0).cwiseMin(kMotorPwmMax);
  state_.motor_pwm = pwm;
  const ThrustMapParams& tm = params_.thrust_map;
  for (int i = 0; i < 4; ++i) {
    // Eq. (13) per rotor; a stopped motor (PWM 0) gives no thrust rather than c0.
    motor_target_thrust_n_[i] =
        pwm[i] > 0.0 ? (tm.c2_n_per_pwm2 * pwm[i] + tm.c1_n_per_pwm) * pwm[i] + tm.c0_n : 0.0;
  }
  state_.motors_running = pwm.maxCoeff() > 0.0;
}

double QuadrotorSim::gaussian(std::mt19937_64* engine, bool* has_spare, double* spare) {
  // Box–Muller on raw 64-bit draws: the same numbers with every standard library (unlike
  // std::normal_distribution, whose algorithm is implementation-defined).
  if (*has_spare) {
    *has_spare = false;
    return *spare;
  }
  constexpr double kTwoPow53 = 9007199254740992.0;
  const double u1 = (static_cast<double>((*engine)() >> 11) + 1.0) / kTwoPow53;  // (0, 1]
  const double u2 = uniform01(engine);                                           // [0, 1)
  const double radius = std::sqrt(-2.0 * std::log(u1));
  *spare = radius * std::sin(2.0 * kPi * u2);
  *has_spare = true;
  return radius * std::cos(2.0 * kPi * u2);
}

void QuadrotorSim::updateWind() {
  if (!params_.wind_enabled) {
    state_.wind_force_n.setZero();
    return;
  }
  // Exact discretisation of the OU process dg = −g/τ dt + σ·√(2/τ) dW, stationary std σ.
  const double a = std::exp(-step_s_ / params_.wind_correlation_time_s);
  const double b = params_.wind_gust_std_n * std::sqrt(1.0 - a * a);
  Eigen::Vector3d gust = state_.wind_force_n - params_.wind_mean_force_n;
  for (int i = 0; i < 3; ++i) {
    gust[i] = a * gust[i] + b * gaussian(&wind_rng_, &wind_has_spare_, &wind_spare_);
  }
  state_.wind_force_n = params_.wind_mean_force_n + gust;
}

bool QuadrotorSim::liftsOff() const {
  // Resting is level, so the thrust is vertical.
  return state_.motor_thrust_n.sum() + state_.wind_force_n.z() >
         params_.mass_kg * params_.gravity_mps2;
}

void QuadrotorSim::integrateFlight() {
  const double m = params_.mass_kg;
  const Eigen::Vector3d& j = params_.inertia_diag_kg_m2;
  const double tau = params_.motor_time_constant_s;
  const Eigen::Vector4d thrust0 = state_.motor_thrust_n;
  const Eigen::Vector4d target = motor_target_thrust_n_;
  const Eigen::Vector3d wind = state_.wind_force_n;
  const Eigen::Vector3d thrust_axis =
      rotationZxy(params_.thrust_axis_tilt_rad.x(), params_.thrust_axis_tilt_rad.y(), 0.0).col(2);

  // The motor lag has a closed form for a held input; RK4 samples it at its stage times.
  auto thrustAt = [&](double t) -> Eigen::Vector4d {
    return target + (thrust0 - target) * std::exp(-t / tau);
  };

  auto derivative = [&](const RigidBody& x, const Eigen::Vector4d& f) {
    const Eigen::Quaterniond q(x.quaternion[0], x.quaternion[1], x.quaternion[2], x.quaternion[3]);
    const Eigen::Matrix3d rot = q.normalized().toRotationMatrix();
    Derivative d;
    d.position = x.velocity;
    const Eigen::Vector3d drag =
        -rot * params_.body_linear_drag_n_per_mps.cwiseProduct(rot.transpose() * x.velocity);
    d.velocity = (rot * thrust_axis * f.sum() + wind + drag) / m -
                 Eigen::Vector3d(0.0, 0.0, params_.gravity_mps2);
    // q̇ = ½·q ⊗ (0, Ω), eq. (4).
    const Eigen::Vector3d& w = x.body_rate;
    const Eigen::Vector4d& qc = x.quaternion;
    d.quaternion << -qc[1] * w.x() - qc[2] * w.y() - qc[3] * w.z(),
        qc[0] * w.x() + qc[2] * w.z() - qc[3] * w.y(),
        qc[0] * w.y() - qc[1] * w.z() + qc[3] * w.x(),
        qc[0] * w.z() + qc[1] * w.y() - qc[2] * w.x();
    d.quaternion *= 0.5;
    Eigen::Vector3d torque = Eigen::Vector3d::Zero();
    for (int i = 0; i < 4; ++i) {
      torque.x() += rotor_xy_m_[i].y() * f[i];
      torque.y() -= rotor_xy_m_[i].x() * f[i];
    }
    torque.z() = params_.torque_to_thrust_ratio_m * rotor_yaw_sign_.dot(f);
    // Eq. (5): J·Ω̇ = M − Ω × J·Ω.
    const Eigen::Vector3d jw = j.cwiseProduct(w);
    d.body_rate = (torque - w.cross(jw)).cwiseQuotient(j);
    return d;
  };

  auto add = [](const RigidBody& x, const Derivative& d, double h) {
    RigidBody y;
    y.position = x.position + h * d.position;
    y.velocity = x.velocity + h * d.velocity;
    y.quaternion = x.quaternion + h * d.quaternion;
    y.body_rate = x.body_rate + h * d.body_rate;
    return y;
  };

  const double h = step_s_;
  RigidBody x0;
  x0.position = state_.position_m;
  x0.velocity = state_.velocity_mps;
  x0.quaternion << state_.orientation.w(), state_.orientation.x(), state_.orientation.y(),
      state_.orientation.z();
  x0.body_rate = state_.body_rate_radps;
  const Eigen::Vector4d f_mid = thrustAt(0.5 * h);
  const Eigen::Vector4d f_end = thrustAt(h);
  const Derivative k1 = derivative(x0, thrust0);
  const Derivative k2 = derivative(add(x0, k1, 0.5 * h), f_mid);
  const Derivative k3 = derivative(add(x0, k2, 0.5 * h), f_mid);
  const Derivative k4 = derivative(add(x0, k3, h), f_end);

  state_.position_m +=
      h / 6.0 * (k1.position + 2.0 * k2.position + 2.0 * k3.position + k4.position);
  state_.velocity_mps +=
      h / 6.0 * (k1.velocity + 2.0 * k2.velocity + 2.0 * k3.velocity + k4.velocity);
  const Eigen::Vector4d q1 =
      x0.quaternion +
      h / 6.0 * (k1.quaternion + 2.0 * k2.quaternion + 2.0 * k3.quaternion + k4.quaternion);
  state_.orientation = Eigen::Quaterniond(q1[0], q1[1], q1[2], q1[3]).normalized();
  state_.body_rate_radps +=
      h / 6.0 * (k1.body_rate + 2.0 * k2.body_rate + 2.0 * k3.body_rate + k4.body_rate);
  state_.motor_thrust_n = f_end;
}

void QuadrotorSim::restOnFloor() {
  state_.position_m.z() = params_.room_min_m.z();
  state_.velocity_mps.setZero();
  state_.body_rate_radps.setZero();
  state_.orientation = yawOnly(state_.orientation);
  state_.on_floor = true;
}

void QuadrotorSim::checkCollisions() {
  const Eigen::Vector3d& p = state_.position_m;
  const double r = params_.collision_radius_m;
  const Eigen::Vector3d& lo = params_.room_min_m;
  const Eigen::Vector3d& hi = params_.room_max_m;
  if (p.x() - r <= lo.x() || p.x() + r >= hi.x() || p.y() - r <= lo.y() || p.y() + r >= hi.y()) {
    recordCrash(CrashReason::kWall, -1);
    return;
  }
  if (p.z() + r >= hi.z()) {
    recordCrash(CrashReason::kCeiling, -1);
    return;
  }
  for (std::size_t i = 0; i < params_.obstacles.size(); ++i) {
    if (squaredDistanceToBox(p, params_.obstacles[i]) <= r * r) {
      recordCrash(CrashReason::kObstacle, static_cast<int>(i));
      return;
    }
  }
  if (p.z() <= lo.z()) {
    const double descent_mps = -state_.velocity_mps.z();
    const double tilt = tiltAngle(state_.orientation.toRotationMatrix());
    state_.position_m.z() = lo.z();  // no penetration, crash or not
    if (descent_mps > params_.floor_crash_speed_mps) {
      recordCrash(CrashReason::kFloorImpactSpeed, -1);
    } else if (tilt > params_.floor_crash_tilt_rad) {
      recordCrash(CrashReason::kFloorImpactTilt, -1);
    } else {
      restOnFloor();
    }
  }
}

void QuadrotorSim::recordCrash(CrashReason reason, int obstacle_index) {
  crash_.crashed = true;
  crash_.reason = reason;
  crash_.obstacle_index = obstacle_index;
  crash_.time_s = reset_time_s_ + static_cast<double>(step_count_ + 1) * step_s_;
  crash_.position_m = state_.position_m;
  crash_.velocity_mps = state_.velocity_mps;
  crash_.speed_mps = state_.velocity_mps.norm();
  state_.crashed = true;
  state_.velocity_mps.setZero();
  state_.body_rate_radps.setZero();
  state_.motor_thrust_n.setZero();
  state_.motor_pwm.setZero();
  state_.motors_running = false;
  motor_target_thrust_n_.setZero();
}

void QuadrotorSim::sampleMocap() {
  MocapSample s;
  s.sample_time_s = state_.time_s;
  s.delivery_time_s = state_.time_s + params_.mocap_latency_s;
  Eigen::Vector3d noise;
  for (int i = 0; i < 3; ++i) noise[i] = gaussian(&mocap_rng_, &mocap_has_spare_, &mocap_spare_);
  s.position_m = state_.position_m + params_.mocap_position_noise_std_m * noise;
  for (int i = 0; i < 3; ++i) noise[i] = gaussian(&mocap_rng_, &mocap_has_spare_, &mocap_spare_);
  s.orientation =
      (state_.orientation * quaternionExp(params_.mocap_orientation_noise_std_rad * noise))
          .normalized();
  // Drawn for every sample, so the stream does not depend on which samples were lost.
  const double u = uniform01(&dropout_rng_);
  if (u < params_.mocap_dropout_fraction) return;
  for (const MocapOutage& o : params_.mocap_outages) {
    // Half a physics step of tolerance: the window's ends fall between sample times.
    const double half_step_s = 0.5 * step_s_;
    if (s.sample_time_s >= o.start_s - half_step_s &&
        s.sample_time_s < o.start_s + o.duration_s - half_step_s) {
      return;
    }
  }
  if (mocap_count_ == kMocapBufferSize) {
    mocap_head_ = (mocap_head_ + 1) % kMocapBufferSize;
    --mocap_count_;
    ++mocap_dropped_;
  }
  mocap_buffer_[(mocap_head_ + mocap_count_) % kMocapBufferSize] = s;
  ++mocap_count_;
}

bool QuadrotorSim::popMocap(double t_now_s, MocapSample* out) {
  if (!valid_ || out == nullptr || mocap_count_ == 0) return false;
  const MocapSample& oldest = mocap_buffer_[mocap_head_];
  if (!(oldest.delivery_time_s <= t_now_s + 1e-9)) return false;
  *out = oldest;
  mocap_head_ = (mocap_head_ + 1) % kMocapBufferSize;
  --mocap_count_;
  return true;
}

}  // namespace cbf_teleop
