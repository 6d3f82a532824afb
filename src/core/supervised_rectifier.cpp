// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/supervised_rectifier.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "cbf_teleop/core/attitude_map.h"
#include "cbf_teleop/core/learned_vehicle.h"
#include "cbf_teleop/core/thrust_map.h"

namespace cbf_teleop {

SupervisedRectifier::SupervisedRectifier(const RectifierParams& rectifier,
                                         std::vector<NamedBarrier> barriers,
                                         const StateEstimatorParams& estimator,
                                         const SupervisorParams& supervisor,
                                         double latency_compensation_s)
    : rectifier_(rectifier, std::move(barriers)),
      estimator_(estimator),
      supervisor_params_(supervisor),
      supervisor_(supervisor, rectifier.thrust_map, rectifier.acceleration_map.mass_kg, true),
      latency_compensation_s_(latency_compensation_s),
      learning_(supervisor.learning_time_constant_s, supervisor.landed_height_m) {
  step_.decision = &supervisor_.decision();
  if (rectifier.barrier_model != BarrierModelKind::kPaperEcbf) {
    delay_xy_s_ = rectifier.braking.horizontalDelayS();
    delay_z_s_ = rectifier.braking.verticalDelayS();
  } else {
    delay_xy_s_ = rectifier.attitude_lag_compensation_s;
  }
}

PoseCheck SupervisedRectifier::addPose(double stamp_s, const Eigen::Vector3d& position_m,
                                       const Eigen::Quaterniond& orientation, double clock_s) {
  last_pose_check_ = estimator_.addPose(stamp_s, position_m, orientation, clock_s);
  return last_pose_check_;
}

bool SupervisedRectifier::receiveJoystick(const JoystickReading& reading, double receive_s) {
  if (!reading.valid) {
    // Its sticks and arm button are ignored, but an emergency or disarm request must reach the
    // supervisor: ORed into the pending reading, or pending on its own (invalid, so the
    // supervisor takes only those two buttons from it).
    if (!reading.emergency && !reading.disarm) return false;
    if (joystick_pending_) {
      joystick_.emergency = joystick_.emergency || reading.emergency;
      joystick_.disarm = joystick_.disarm || reading.disarm;
    } else {
      joystick_ = reading;
      joystick_.arm = false;
      joystick_pending_ = true;
    }
    return false;
  }
  // A pending invalid reading's arm flag is false, so only valid messages' presses arm.
  const bool arm = reading.arm || (joystick_pending_ && joystick_.arm);
  const bool disarm = reading.disarm || (joystick_pending_ && joystick_.disarm);
  const bool emergency = reading.emergency || (joystick_pending_ && joystick_.emergency);
  joystick_ = reading;
  joystick_.arm = arm;
  joystick_.disarm = disarm;
  joystick_.emergency = emergency;
  joystick_pending_ = true;
  joystick_receive_s_ = receive_s;
  return true;
}

const SupervisedStep& SupervisedRectifier::step(double clock_s, const GivenEstimate* given) {
  const double t_s = std::max({clock_s, last_t_s_, estimator_.lastStampS()});
  last_t_s_ = t_s;
  SupervisorInputs inputs;
  inputs.joystick = joystick_pending_ ? &joystick_ : nullptr;
  inputs.joystick_receive_s = joystick_receive_s_;
  inputs.link = link_;
  inputs.sources = sources_;
  if (given != nullptr) {
    inputs.estimator_initialized = given->initialized;
    inputs.pose_age_s = given->pose_age_s;
    inputs.last_pose_check = PoseCheck::kAccepted;  // log text only
    inputs.state = given->state;
    if (!given->coast_given) {
      const double horizon_s = given->pose_age_s + latency_compensation_s_;
      inputs.state.coasting = horizon_s > estimator_.params().coast_after_s;
      inputs.state.barrier_margin_m = estimator_.coastMarginM(horizon_s);
    }
  } else {
    inputs.estimator_initialized = estimator_.initialized();
    inputs.pose_age_s = estimator_.ageS(t_s);
    inputs.last_pose_check = last_pose_check_;
    if (std::isfinite(inputs.pose_age_s)) {
      inputs.state = estimator_.predict(t_s + latency_compensation_s_);
    }
  }
  inputs.disturbance_mps2 = learning_.disturbance();
  joystick_pending_ = false;

  const SupervisorDecision& pre = supervisor_.preStep(t_s, inputs);
  step_.t_s = t_s;
  step_.estimator_initialized = inputs.estimator_initialized;
  step_.pose_age_s = inputs.pose_age_s;
  step_.state = inputs.state;
  step_.learned_disturbance_mps2 = inputs.disturbance_mps2;
  step_.just_armed = pre.just_armed;
  step_.rectified = pre.rectify;
  step_.rectifier_input = pre.command;
  if (pre.just_armed) {
    rectifier_.reset();
    expertise_.reset();
    learning_.reset();
  }
  if (step_.rectified) {
    rectifier_.step(step_.rectifier_input, inputs.state, t_s, &result_);
    learning_.add(t_s, inputs.state.position_m.z(), result_.disturbance_mps2);
  }
  step_.result = step_.rectified ? &result_ : nullptr;
  const SupervisorDecision& out = supervisor_.postStep(step_.result);
  step_.decision = &out;
  if (step_.rectified && out.mode == FlightMode::kArmed) {
    expertise_.add(t_s, result_.pilot, result_.rectified, result_.u_mps2, result_.u_hat_mps2);
  }
  recordModelInput(t_s, out.mode, out.command, inputs.state.yaw_rad);
  return step_;
}

void SupervisedRectifier::recordModelInput(double t_s, FlightMode mode,
                                           const CrazyflieCommand& command, double yaw_rad) {
  const bool flying = mode == FlightMode::kArmed || mode == FlightMode::kFailsafe;
  const LearnedVehicle vehicle = LearnedVehicle::fromDisturbance(
      rectifier_.params().acceleration_map.mass_kg, learning_.disturbance());
  // What the command does once the attitude loop has realised it; at rest (not flying) the
  // vehicle stands on the ground: nothing.
  Eigen::Vector3d sent = Eigen::Vector3d::Zero();
  if (flying) {
    const AttitudeThrust attitude{command.roll_rad, command.pitch_rad,
                                  pwmToThrust(rectifier_.params().thrust_map, command.thrust_pwm)};
    sent = vehicle.acceleration(attitude, std::isfinite(yaw_rad) ? yaw_rad : 0.0);
  }
  sent_.push(t_s, sent);
  yaw_rates_.push(t_s, Eigen::Vector3d(flying ? command.yaw_rate_radps : 0.0, 0.0, 0.0));
  VehicleModelInput model;
  model.acceleration_mps2 = sent_.actingAt(t_s, delay_xy_s_, delay_z_s_);
  const Eigen::Vector3d specific_thrust =
      model.acceleration_mps2 + Eigen::Vector3d(0.0, 0.0, kGravity_mps2);
  model.tilt_rad = flying ? std::atan2(specific_thrust.head<2>().norm(), specific_thrust.z()) : 0.0;
  model.yaw_rate_radps = yaw_rates_.actingAt(t_s, delay_xy_s_, delay_xy_s_).x();
  estimator_.addModelInput(t_s, model);
}

void SupervisedRectifier::resetSupervision() {
  const RectifierParams& p = rectifier_.params();
  supervisor_ =
      FlightSupervisor(supervisor_params_, p.thrust_map, p.acceleration_map.mass_kg, true);
  rectifier_.reset();
  expertise_.reset();
  learning_.reset();
  joystick_pending_ = false;
  step_.decision = &supervisor_.decision();
}

void SupervisedRectifier::preRoll(double t_s, const JoystickReading& reading, double receive_s) {
  SupervisorInputs inputs;
  inputs.joystick = &reading;
  inputs.joystick_receive_s = receive_s;
  supervisor_.preStep(t_s, inputs);
  supervisor_.postStep(nullptr);
}

}  // namespace cbf_teleop
