// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// Tests of toStatusMsg(), the ~status message of one rectifier_node step (no ROS master needed):
// every field comes from the step, the configuration or the node's context it belongs to.
#include "cbf_teleop/wrapper/flight/status_msg.h"

#include <gtest/gtest.h>

#include <limits>

#include <string>
#include <vector>

#include "cbf_teleop/core/thrust_map.h"
#include "shipped_config.h"

namespace cbf_teleop {
namespace wrapper {
namespace {

NodeConfig shippedConfig() {
  NodeConfig config;
  const std::vector<std::string> errors = loadNodeConfig(shippedNodeTree("box"), &config);
  EXPECT_TRUE(errors.empty()) << errors.front();
  return config;
}

// A step with distinct values in every field, so that a field copied from the wrong source shows.
struct ArmedStep {
  SupervisorDecision decision;
  RectifierResult result;
  SupervisedStep step;

  explicit ArmedStep(int num_barriers) {
    decision.mode = FlightMode::kArmed;
    decision.reason = "armed";
    decision.command = {0.11, -0.12, 0.13, 31000.0};
    decision.joystick_age_s = 0.021;
    decision.link = LinkState::kPresent;
    decision.thrust_stick_seen_low = true;
    decision.thrust_slew_limited = true;
    result.pilot = {0.21, -0.22, 0.23};
    result.u_mps2 = Eigen::Vector3d(1.0, 2.0, 3.0);
    result.u_hat_mps2 = Eigen::Vector3d(4.0, 5.0, 6.0);
    result.overridden = true;
    result.tilt_clamped = true;
    result.prediction_horizon_xy_s = 0.31;
    result.prediction_horizon_z_s = 0.32;
    result.predicted_position_m = Eigen::Vector3d(0.41, 0.42, 0.43);
    result.disturbance_mps2 = Eigen::Vector3d(0.51, 0.52, 0.53);
    result.thrust_scale = 0.87;
    result.mapped_yaw_rad = 0.88;
    result.yaw_rate_capped = true;
    result.hover_thrust_pwm = 43210.0;
    result.num_barriers = num_barriers;
    for (int i = 0; i < num_barriers; ++i) {
      result.barriers[i] = {0.1 * (i + 1), -0.01 * (i + 1), 0.5 * i, i % 2 == 0, i == 1};
    }
    result.qp.status = QpStatus::kOptimal;
    result.qp.iterations = 3;
    result.qp.relaxation = 0.0;
    result.num_qp_rows = num_barriers + 6;
    step.t_s = 12.5;
    step.estimator_initialized = true;
    step.pose_age_s = 0.013;
    step.state.position_m = Eigen::Vector3d(0.61, 0.62, 0.63);
    step.state.velocity_mps = Eigen::Vector3d(0.71, 0.72, 0.73);
    step.state.yaw_rad = 0.81;
    step.state.tilt_rad = 0.082;
    step.state.roll_rad = 0.083;
    step.state.pitch_rad = 0.084;
    step.state.attitude_age_s = 0.015;
    step.state.coasting = true;
    step.state.barrier_margin_m = 0.0123;
    step.learned_disturbance_mps2 = Eigen::Vector3d(0.05, -0.06, 1.2);
    step.rectified = true;
    step.rectifier_input = {0.91, -0.92, 0.93, 29000.0};
    step.decision = &decision;
    step.result = &result;
  }
};

StatusContext context() {
  StatusContext c;
  c.stamp = ros::Time(100, 5);
  c.joy_stamp = ros::Time(99, 1);
  c.joy_receive_stamp = ros::Time(99, 2);
  c.pose_stamp = ros::Time(99, 3);
  c.tick = 7;
  c.poses_fused = 8;
  c.pose_seq = 9;
  c.joy_received = 10;
  c.joy_received_this_tick = 2;
  c.joy_seq = 11;
  c.step_time_s = 4e-6;
  c.expertise.roll_rad2 = 1.5;
  c.expertise.pitch_rad2 = 2.5;
  c.expertise.thrust_n2 = 3.5;
  c.expertise.acceleration_m2ps4 = 4.5;
  c.expertise.duration_s = 5.5;
  c.link.checked = true;
  c.link.cmd_subscribers = 1;
  c.link.message_required = true;
  c.link.message_age_s = 0.05;
  c.emergency_call = "idle";
  return c;
}

TEST(StatusMsg, AnArmedStepReportsTheStepTheConfigurationAndTheContext) {
  const NodeConfig config = shippedConfig();
  const std::vector<NamedBarrier>& barriers = config.rectifier.barriers;
  ASSERT_GE(barriers.size(), 2u);
  const ArmedStep a(static_cast<int>(barriers.size()));
  const StatusContext c = context();
  const cbf_teleop::RectifierStatus s = toStatusMsg(config, a.step, barriers, c);

  EXPECT_EQ(s.header.stamp, c.stamp);
  EXPECT_EQ(s.header.frame_id, config.world_frame);
  EXPECT_EQ(s.mode, static_cast<uint8_t>(FlightMode::kArmed));
  EXPECT_EQ(s.mode_name, toString(FlightMode::kArmed));
  EXPECT_EQ(s.reason, "armed");
  // The node's bookkeeping, for the replay.
  EXPECT_EQ(s.joy_stamp, c.joy_stamp);
  EXPECT_EQ(s.joy_receive_stamp, c.joy_receive_stamp);
  EXPECT_EQ(s.pose_stamp, c.pose_stamp);
  EXPECT_EQ(s.tick, 7u);
  EXPECT_EQ(s.poses_fused, 8u);
  EXPECT_EQ(s.pose_seq, 9u);
  EXPECT_EQ(s.joy_received, 10u);
  EXPECT_EQ(s.joy_received_this_tick, 2u);
  EXPECT_EQ(s.joy_seq, 11u);
  EXPECT_EQ(s.joy_age_s, 0.021);
  EXPECT_EQ(s.pose_age_s, 0.013);
  // The estimate the step used.
  EXPECT_TRUE(s.estimator_initialized);
  EXPECT_EQ(s.position.x, 0.61);
  EXPECT_EQ(s.position.z, 0.63);
  EXPECT_EQ(s.velocity.y, 0.72);
  EXPECT_EQ(s.yaw_rad, 0.81);
  EXPECT_EQ(s.tilt_rad, 0.082);
  EXPECT_EQ(s.measured_roll_rad, 0.083);
  EXPECT_EQ(s.measured_pitch_rad, 0.084);
  EXPECT_EQ(s.attitude_age_s, 0.015);
  EXPECT_TRUE(s.coasting);
  EXPECT_EQ(s.barrier_margin_m, 0.0123);
  EXPECT_EQ(s.learned_disturbance.x, 0.05);
  EXPECT_EQ(s.learned_disturbance.y, -0.06);
  EXPECT_EQ(s.learned_disturbance.z, 1.2);
  // The final command, and the thrust it asks for through the configured thrust map.
  EXPECT_EQ(s.roll_rad, 0.11);
  EXPECT_EQ(s.pitch_rad, -0.12);
  EXPECT_EQ(s.yaw_rate_radps, 0.13);
  EXPECT_EQ(s.thrust_pwm, 31000.0);
  EXPECT_EQ(s.thrust_n, pwmToThrust(config.rectifier.rectifier.thrust_map, 31000.0));
  // The pilot's command as the rectifier was given it.
  EXPECT_EQ(s.pilot_roll_rad, 0.91);
  EXPECT_EQ(s.pilot_pitch_rad, -0.92);
  EXPECT_EQ(s.pilot_yaw_rate_radps, 0.93);
  EXPECT_EQ(s.pilot_thrust_pwm, 29000.0);
  EXPECT_EQ(s.pilot_thrust_n, 0.23);
  // The rectifier's result.
  EXPECT_EQ(s.u.x, 1.0);
  EXPECT_EQ(s.u.z, 3.0);
  EXPECT_EQ(s.u_hat.y, 5.0);
  EXPECT_TRUE(s.overridden);
  EXPECT_TRUE(s.tilt_clamped);
  EXPECT_EQ(s.prediction_horizon_xy_s, 0.31);
  EXPECT_EQ(s.prediction_horizon_z_s, 0.32);
  EXPECT_EQ(s.predicted_position.y, 0.42);
  EXPECT_EQ(s.disturbance.z, 0.53);
  EXPECT_EQ(s.thrust_scale, 0.87);
  EXPECT_EQ(s.mapped_yaw_rad, 0.88);
  EXPECT_TRUE(s.yaw_rate_capped);
  EXPECT_EQ(s.hover_thrust_pwm, 43210.0);
  ASSERT_EQ(s.constraints.size(), barriers.size());
  for (std::size_t i = 0; i < barriers.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(s.constraints[i].name, barriers[i].name);
    EXPECT_EQ(s.constraints[i].h, a.result.barriers[i].h_m);
    EXPECT_EQ(s.constraints[i].h_dot, a.result.barriers[i].h_dot_mps);
    EXPECT_EQ(s.constraints[i].multiplier, a.result.barriers[i].multiplier);
    EXPECT_EQ(s.constraints[i].engaged, a.result.barriers[i].engaged);
    EXPECT_EQ(s.constraints[i].active, a.result.barriers[i].active);
  }
  EXPECT_EQ(s.qp_status, toString(QpStatus::kOptimal));
  EXPECT_EQ(s.qp_iterations, 3);
  EXPECT_EQ(s.qp_rows, static_cast<int>(barriers.size()) + 6);
  EXPECT_EQ(s.qp_solve_time_s, 4e-6);
  // The model and latencies the rectifier is configured with.
  const RectifierParams& rp = config.rectifier.rectifier;
  EXPECT_EQ(s.barrier_model, toString(rp.barrier_model));
  EXPECT_EQ(s.mocap_latency_s, config.rectifier.latency_compensation_s);
  // Expertise, link, flight day.
  EXPECT_EQ(s.expertise_roll_rad2, 1.5);
  EXPECT_EQ(s.expertise_pitch_rad2, 2.5);
  EXPECT_EQ(s.expertise_thrust_n2, 3.5);
  EXPECT_EQ(s.expertise_acceleration_m2ps4, 4.5);
  EXPECT_EQ(s.expertise_duration_s, 5.5);
  EXPECT_TRUE(s.link_checked);
  EXPECT_EQ(s.link_cmd_subscribers, 1);
  EXPECT_TRUE(s.link_message_required);
  EXPECT_EQ(s.link_message_age_s, 0.05);
  EXPECT_EQ(s.link_state, toString(LinkState::kPresent));
  EXPECT_EQ(s.not_ready, "");
  EXPECT_TRUE(s.thrust_stick_seen_low);
  EXPECT_TRUE(s.thrust_slew_limited);
  EXPECT_EQ(s.emergency_call, "idle");
}

TEST(StatusMsg, WithoutTheRectifierNoConstraintsAndTheQpNotRun) {
  const NodeConfig config = shippedConfig();
  ArmedStep a(0);
  a.decision.mode = FlightMode::kDisarmed;
  a.decision.reason = "disarmed";
  a.step.rectified = false;
  a.step.result = nullptr;
  a.step.estimator_initialized = false;
  a.step.pose_age_s = std::numeric_limits<double>::infinity();
  const cbf_teleop::RectifierStatus s =
      toStatusMsg(config, a.step, config.rectifier.barriers, context());
  EXPECT_EQ(s.qp_status, "not run");
  EXPECT_TRUE(s.constraints.empty());
  EXPECT_FALSE(s.estimator_initialized);
  EXPECT_EQ(s.position.x, 0.0);  // not the state's 0.61: no pose, no estimate
  EXPECT_FALSE(s.coasting);
  // One pose (the filter restarted, not initialised yet): its state, which a landing flies on.
  a.step.pose_age_s = 0.004;
  const cbf_teleop::RectifierStatus one =
      toStatusMsg(config, a.step, config.rectifier.barriers, context());
  EXPECT_FALSE(one.estimator_initialized);
  EXPECT_EQ(one.position.x, 0.61);
  EXPECT_EQ(s.u.x, 0.0);
  EXPECT_EQ(s.pilot_roll_rad, 0.0);        // only from a rectified step
  EXPECT_EQ(s.pilot_thrust_pwm, 29000.0);  // what the rectifier would have been given
}

TEST(StatusMsg, TheReasonNamesAShownRefusalOrWhatIsNotReadyAndTheLinkWhenItIsMissing) {
  const NodeConfig config = shippedConfig();
  ArmedStep a(0);
  a.decision.mode = FlightMode::kDisarmed;
  a.decision.reason = "disarmed";
  a.decision.link = LinkState::kNoSubscriber;
  a.step.rectified = false;
  a.step.result = nullptr;
  StatusContext c = context();

  // Nothing missing: the supervisor's reason alone.
  EXPECT_EQ(toStatusMsg(config, a.step, {}, c).reason, "disarmed");

  // Not ready: named without the "arm refused: " prefix, and the link's state when it is missing.
  a.decision.not_ready = ArmRefusal::kNoLink;
  std::string not_ready = toString(ArmRefusal::kNoLink);
  const std::string prefix = "arm refused: ";
  ASSERT_EQ(not_ready.rfind(prefix, 0), 0u) << not_ready;
  not_ready = not_ready.substr(prefix.size());
  cbf_teleop::RectifierStatus s = toStatusMsg(config, a.step, {}, c);
  EXPECT_EQ(s.reason,
            "disarmed; not ready: " + not_ready + " (" + toString(LinkState::kNoSubscriber) + ")");
  EXPECT_EQ(s.not_ready, not_ready);

  // A refusal still shown wins over what is not ready, in full; the link only if it is the cause.
  c.shown_refusal = ArmRefusal::kThrustStickNotLow;
  s = toStatusMsg(config, a.step, {}, c);
  EXPECT_EQ(s.reason, std::string("disarmed; ") + toString(ArmRefusal::kThrustStickNotLow));
  c.shown_refusal = ArmRefusal::kNoLink;
  s = toStatusMsg(config, a.step, {}, c);
  EXPECT_EQ(s.reason, std::string("disarmed; ") + toString(ArmRefusal::kNoLink) + " (" +
                          toString(LinkState::kNoSubscriber) + ")");
}

// GIVEN a node with a training log THEN ~status names the pilot, the round and the log's state
// and counters as the node observed them, and the rumble last sent; GIVEN none THEN the log is
// "off" and no pilot, round or counter is claimed (the rumble is reported either way).
TEST(StatusMsg, PilotTrainingReportsTheLogTheRoundAndTheRumble) {
  NodeConfig config = shippedConfig();
  config.training.pilot_name = "ada";
  const ArmedStep a(0);
  StatusContext c = context();
  c.training.log_state = training::LogState::kLocked;
  c.training.round = 3;
  c.training.round_running = true;
  c.training.log_dropped = 4;
  c.training.log_write_errors = 5;
  c.training.rumble_intensity = 0.25;
  cbf_teleop::RectifierStatus s = toStatusMsg(config, a.step, {}, c);
  EXPECT_EQ(s.pilot_name, "ada");
  EXPECT_EQ(s.round, 3u);
  EXPECT_TRUE(s.round_running);
  EXPECT_EQ(s.training_log, "database locked");
  EXPECT_EQ(s.training_log_dropped, 4);
  EXPECT_EQ(s.training_log_errors, 5);
  EXPECT_EQ(s.rumble_intensity, 0.25);

  c.training.log_state = training::LogState::kOff;
  s = toStatusMsg(config, a.step, {}, c);
  EXPECT_EQ(s.training_log, "off");
  EXPECT_EQ(s.pilot_name, "");
  EXPECT_EQ(s.round, 0u);
  EXPECT_FALSE(s.round_running);
  EXPECT_EQ(s.training_log_dropped, 0);
  EXPECT_EQ(s.training_log_errors, 0);
  EXPECT_EQ(s.rumble_intensity, 0.25);
}

}  // namespace
}  // namespace wrapper
}  // namespace cbf_teleop
