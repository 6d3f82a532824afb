// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <cbf_teleop/RectifierStatus.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <diagnostic_updater/publisher.h>
#include <geometry_msgs/PoseStamped.h>
#include <ros/message_event.h>
#include <ros/ros.h>
#include <sensor_msgs/Joy.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <topic_tools/shape_shifter.h>

#include <array>
#include <memory>
#include <string>

#include "cbf_teleop/core/step_clock.h"
#include "cbf_teleop/core/supervised_rectifier.h"
#include "cbf_teleop/training/rumble_cue.h"
#include "cbf_teleop/training/training_log.h"
#include "cbf_teleop/training/training_recorder.h"
#include "cbf_teleop/wrapper/flight/background_service_call.h"
#include "cbf_teleop/wrapper/flight/config/launched_parameters.h"
#include "cbf_teleop/wrapper/flight/config/node_config.h"
#include "cbf_teleop/wrapper/flight/input_source.h"
#include "cbf_teleop/wrapper/flight/marker_publisher.h"

namespace cbf_teleop {
namespace wrapper {

/// The live rectifier: `joy` + `pose` (or tf) in, `cmd_vel` (crazyflie_ros convention), `~status`,
/// `~markers`, `~config` and diagnostics out. A thin shell around SupervisedRectifier: callbacks
/// convert and hand over, one step runs it and publishes: on every pose (trigger: pose, the
/// default) with the timer as a heartbeat that steps when no pose has for 1.5 periods, or on
/// the timer alone (trigger: timer, and always with pose_source: tf). A steady-clock timer
/// publishes the diagnostics and steps while ROS time is stalled (StepClock), so neither goes
/// quiet when simulated time stops or jumps. All parameters are loaded and validated before
/// construction (loadNodeConfig); nothing is read afterwards.
class RectifierNode {
 public:
  /// `config_yaml` is the parameter tree as YAML, published latched on ~config for replay;
  /// `changed_parameters` where it differs from what the launch loaded (compareWithLaunched():
  /// arming is refused while it is not empty).
  RectifierNode(ros::NodeHandle nh, ros::NodeHandle pnh, const NodeConfig& config,
                const std::string& config_yaml, std::vector<YamlDifference> changed_parameters);

  /// The way out (SIGINT, SIGTERM, `rosnode kill`, roslaunch stop): stops the control step and
  /// publishes zero thrust on cmd_vel at rate_hz for node.shutdown_zero_s (wall time), so that
  /// crazyflie_server, which repeats nothing, forwards a zero instead of leaving the last
  /// setpoint in the vehicle. Call it with no callback running (after the spinner stopped) and
  /// before ros::shutdown().
  void publishZeroOnExit();

 private:
  /// Poses received between two steps, fused in order at the next step.
  static constexpr int kPoseQueue = 32;
  struct PendingPose {
    ros::Time stamp;
    uint32_t seq;  ///< header.seq, for the replay bookkeeping in ~status.
    Eigen::Vector3d position_m;
    Eigen::Quaterniond orientation;
  };

  void joyCallback(const ros::MessageEvent<sensor_msgs::Joy const>& event);
  void poseCallback(const ros::MessageEvent<geometry_msgs::PoseStamped const>& event);
  /// Whether a message of `topic` from `publisher` may be used (InputSource policy); logs an
  /// ignored newcomer once.
  bool fromOurSource(InputSource* source, const char* topic, const std::string& publisher);
  void linkCallback(const topic_tools::ShapeShifter::ConstPtr& msg);
  /// The link as observed now; also ends and begins link sessions (the probe, the topic).
  LinkObservation observeLink(const ros::Time& now);
  InputSources observeSources() const;
  void bindSources(const SupervisedStep& step);
  void steadyTimerCallback(const ros::SteadyTimerEvent& event);
  void logClockStall();
  void addSourceStatus(cbf_teleop::RectifierStatus* status) const;
  void diagnoseSources(diagnostic_updater::DiagnosticStatusWrapper& status);
  void logLinkAndEmergency(const SupervisorDecision& decision);
  void diagnoseFlightDay(diagnostic_updater::DiagnosticStatusWrapper& status);
  void timerCallback(const ros::TimerEvent& event);
  void step(const ros::Time& now);
  void lookupTfPose();
  /// Fuses the queued poses before the step at t_s (the step clock; stamps mapped onto it), read
  /// at clock_s and steady_s (the clock's stall watch takes each pose's verdict).
  void fusePendingPoses(double clock_s, double steady_s, double t_s);
  /// The step time t_s as a message stamp (see the definition).
  ros::Time rosStamp(const ros::Time& clock, double t_s) const;
  void logEvents(const SupervisorDecision& decision);
  void publishStatus(const ros::Time& now, const SupervisedStep& step, double step_time_s);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status);
  /// Pilot training: the step into the training log and the rumble (both never wait).
  void trainStep(const SupervisedStep& step);
  void publishRumble(double intensity);
  void diagnoseTraining(diagnostic_updater::DiagnosticStatusWrapper& status);

  NodeConfig config_;
  ros::NodeHandle nh_;
  ros::NodeHandle pnh_;
  ros::Subscriber joy_sub_;
  ros::Subscriber pose_sub_;
  ros::Subscriber link_sub_;
  ros::Publisher cmd_pub_;
  ros::Publisher status_pub_;
  ros::Publisher config_pub_;
  ros::Timer timer_;
  ros::SteadyTimer steady_timer_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  diagnostic_updater::Updater diagnostics_;
  double joy_rate_min_hz_ = 0.0, joy_rate_max_hz_ = 0.0;
  double pose_rate_min_hz_ = 0.0, pose_rate_max_hz_ = 0.0;
  std::unique_ptr<diagnostic_updater::FrequencyStatus> joy_rate_;
  std::unique_ptr<diagnostic_updater::FrequencyStatus> pose_rate_;
  std::unique_ptr<MarkerPublisher> markers_;

  SupervisedRectifier core_;
  StepClock step_clock_;  ///< The steps' and callbacks' time base.
  double last_step_steady_s_;
  double last_diagnostics_steady_s_;
  long clock_stalls_logged_ = 0;

  // One source per input, on the steady clock (see InputSource); tf has no publisher identity.
  InputSource joy_source_;
  InputSource pose_source_;
  std::vector<YamlDifference> changed_parameters_;

  // Stored by the callbacks, consumed by step().
  ros::Time joy_receive_time_;
  ros::Time joy_stamp_;
  std::array<PendingPose, kPoseQueue> pending_poses_{};
  int num_pending_poses_ = 0;
  ros::Time last_tf_stamp_;

  // Replay bookkeeping, published in ~status (see RectifierStatus.msg).
  uint32_t tick_ = 0;
  uint32_t poses_fused_ = 0;
  uint32_t last_pose_seq_ = 0;
  uint32_t joy_received_ = 0;
  uint32_t joy_received_this_tick_ = 0;
  uint32_t last_joy_seq_ = 0;

  // Bookkeeping for the status, diagnostics and throttled logs.
  ros::Time last_step_clock_;  ///< The clock at the last step (the timer's heartbeat test).
  ros::Time last_pose_stamp_;
  ros::Time last_step_stamp_;
  long rejected_poses_ = 0;
  long dropped_poses_ = 0;
  long rejected_joy_ = 0;
  long relaxed_steps_ = 0;
  long failed_steps_ = 0;
  long overruns_ = 0;
  double max_step_time_s_ = 0.0;
  long clock_jumps_logged_ = 0;
  ArmRefusal last_refusal_ = ArmRefusal::kNone;
  ros::Time last_refusal_time_;

  // The link (FlightSupervisor policy (e)) and the emergency call, as last observed.
  bool has_link_message_ = false;
  ros::Time link_message_time_;
  LinkObservation link_;
  LinkState link_state_ = LinkState::kNotChecked;
  bool link_logged_ = false;
  std::unique_ptr<BackgroundServiceCall> emergency_;  ///< Null without node.emergency_service.
  /// node.link_ready_service (null without), asked once per link session: cmd_vel subscribed
  /// and link_topic fresh, without a break.
  std::unique_ptr<BackgroundServiceCall> link_ready_;
  bool link_session_ = false;

  // Pilot training (training.*): the log (null without a database), the rounds into it, the cue.
  std::unique_ptr<training::TrainingLog> training_log_;
  std::unique_ptr<training::TrainingRecorder> training_recorder_;
  training::LogState training_log_state_ = training::LogState::kStarting;  ///< As last logged.
  training::RumbleCue rumble_;
  ros::Publisher feedback_pub_;  ///< joy/set_feedback, only with training.rumble.enabled.
  BackgroundServiceCall::State emergency_logged_ = BackgroundServiceCall::State::kIdle;
  bool emergency_timeout_logged_ = false;
};

}  // namespace wrapper
}  // namespace cbf_teleop
