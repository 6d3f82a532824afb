// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/flight/status_msg.h"

#include <cmath>
#include <string>

#include "cbf_teleop/core/thrust_map.h"
#include "cbf_teleop/wrapper/flight/conversions.h"

namespace cbf_teleop {
namespace wrapper {
namespace {

// "arm refused: X" → "X".
const char* refusalText(ArmRefusal refusal) {
  const char* text = toString(refusal);
  const std::string prefix = "arm refused: ";
  return std::string(text).rfind(prefix, 0) == 0 ? text + prefix.size() : text;
}

}  // namespace

cbf_teleop::RectifierStatus toStatusMsg(const NodeConfig& config, const SupervisedStep& step,
                                        const std::vector<NamedBarrier>& barriers,
                                        const StatusContext& context) {
  const SupervisorDecision& d = *step.decision;
  cbf_teleop::RectifierStatus s;
  s.header.stamp = context.stamp;
  s.header.frame_id = config.world_frame;
  s.mode = static_cast<uint8_t>(d.mode);
  s.mode_name = toString(d.mode);
  s.reason = d.reason;
  if (context.shown_refusal != ArmRefusal::kNone) {
    s.reason += std::string("; ") + toString(context.shown_refusal);
  } else if (d.not_ready != ArmRefusal::kNone) {
    s.reason += std::string("; not ready: ") + refusalText(d.not_ready);
  }
  if ((context.shown_refusal != ArmRefusal::kNone ? context.shown_refusal : d.not_ready) ==
      ArmRefusal::kNoLink) {
    s.reason += std::string(" (") + toString(d.link) + ")";
  }
  s.joy_stamp = context.joy_stamp;
  s.joy_receive_stamp = context.joy_receive_stamp;
  s.pose_stamp = context.pose_stamp;
  s.joy_age_s = d.joystick_age_s;
  s.pose_age_s = step.pose_age_s;
  s.tick = context.tick;
  s.poses_fused = context.poses_fused;
  s.pose_seq = context.pose_seq;
  s.joy_received = context.joy_received;
  s.joy_received_this_tick = context.joy_received_this_tick;
  s.joy_seq = context.joy_seq;
  // The estimate the step used (predicted to now + latency_compensation_s), whenever the
  // estimator has a pose: a failsafe lands on it even before the filter is initialised again.
  s.estimator_initialized = step.estimator_initialized;
  if (step.estimator_initialized || std::isfinite(step.pose_age_s)) {
    const VehicleState& state = step.state;
    s.position = toPoint(state.position_m);
    s.velocity = toVector3(state.velocity_mps);
    s.yaw_rad = state.yaw_rad;
    s.tilt_rad = state.tilt_rad;
    s.measured_roll_rad = state.roll_rad;
    s.measured_pitch_rad = state.pitch_rad;
    s.attitude_age_s = state.attitude_age_s;
    s.coasting = state.coasting;
    s.barrier_margin_m = state.barrier_margin_m;
  }
  s.learned_disturbance = toVector3(step.learned_disturbance_mps2);
  s.roll_rad = d.command.roll_rad;
  s.pitch_rad = d.command.pitch_rad;
  s.yaw_rate_radps = d.command.yaw_rate_radps;
  s.thrust_pwm = d.command.thrust_pwm;
  s.thrust_n = pwmToThrust(config.rectifier.rectifier.thrust_map, d.command.thrust_pwm);
  const CrazyflieCommand& input = step.rectifier_input;
  const RectifierParams& rp = config.rectifier.rectifier;
  s.barrier_model = toString(rp.barrier_model);
  s.mocap_latency_s = config.rectifier.latency_compensation_s;
  s.radio_latency_s =
      rp.barrier_model == BarrierModelKind::kPaperEcbf ? 0.0 : rp.braking.radio_latency_s;
  if (step.rectified) {
    const RectifierResult& r = *step.result;
    s.pilot_roll_rad = input.roll_rad;
    s.pilot_pitch_rad = input.pitch_rad;
    s.pilot_thrust_n = r.pilot.thrust_n;
    s.u = toVector3(r.u_mps2);
    s.u_hat = toVector3(r.u_hat_mps2);
    s.overridden = r.overridden;
    s.tilt_clamped = r.tilt_clamped;
    s.prediction_horizon_xy_s = r.prediction_horizon_xy_s;
    s.prediction_horizon_z_s = r.prediction_horizon_z_s;
    s.predicted_position = toPoint(r.predicted_position_m);
    s.disturbance = toVector3(r.disturbance_mps2);
    s.thrust_scale = r.thrust_scale;
    s.mapped_yaw_rad = r.mapped_yaw_rad;
    s.yaw_rate_capped = r.yaw_rate_capped;
    s.hover_thrust_pwm = r.hover_thrust_pwm;
    s.constraints.resize(r.num_barriers);
    for (int i = 0; i < r.num_barriers; ++i) {
      s.constraints[i].name = barriers[i].name;
      s.constraints[i].h = r.barriers[i].h_m;
      s.constraints[i].h_dot = r.barriers[i].h_dot_mps;
      s.constraints[i].multiplier = r.barriers[i].multiplier;
      s.constraints[i].engaged = r.barriers[i].engaged;
      s.constraints[i].active = r.barriers[i].active;
    }
    s.qp_status = toString(r.qp.status);
    s.qp_iterations = r.qp.iterations;
    s.qp_rows = r.num_qp_rows;
    s.qp_relaxation = r.qp.relaxation;
  } else {
    s.qp_status = "not run";
  }
  // What the rectifier was given: the pilot's command (yaw rate from the yaw hold) when ARMED,
  // the failsafe's command in a joystick-lost hold.
  s.pilot_yaw_rate_radps = input.yaw_rate_radps;
  s.pilot_thrust_pwm = input.thrust_pwm;
  s.qp_solve_time_s = context.step_time_s;
  const Expertise& e = context.expertise;
  s.expertise_roll_rad2 = e.roll_rad2;
  s.expertise_pitch_rad2 = e.pitch_rad2;
  s.expertise_thrust_n2 = e.thrust_n2;
  s.expertise_acceleration_m2ps4 = e.acceleration_m2ps4;
  s.expertise_duration_s = e.duration_s;
  s.link_checked = context.link.checked;
  s.link_cmd_subscribers = context.link.cmd_subscribers;
  s.link_message_required = context.link.message_required;
  s.link_message_age_s = context.link.message_age_s;
  s.link_state = toString(d.link);
  s.not_ready = d.not_ready == ArmRefusal::kNone ? "" : refusalText(d.not_ready);
  s.thrust_stick_seen_low = d.thrust_stick_seen_low;
  s.thrust_slew_limited = d.thrust_slew_limited;
  s.link_ready_required = context.link.ready_required;
  s.link_ready = context.link.ready;
  s.emergency_call = context.emergency_call;
  const TrainingStatus& training = context.training;
  s.training_log = training::toString(training.log_state);
  if (training.log_state != training::LogState::kOff) {
    s.pilot_name = config.training.pilot_name;
    s.round = training.round;
    s.round_running = training.round_running;
    s.training_log_dropped = static_cast<int32_t>(training.log_dropped);
    s.training_log_errors = static_cast<int32_t>(training.log_write_errors);
  }
  s.rumble_intensity = training.rumble_intensity;
  return s;
}

}  // namespace wrapper
}  // namespace cbf_teleop
