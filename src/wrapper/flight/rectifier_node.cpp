// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/flight/rectifier_node.h"

#include <cbf_teleop/UpdateParams.h>
#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/Twist.h>
#include <sensor_msgs/JoyFeedbackArray.h>
#include <std_msgs/String.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <utility>

#include "cbf_teleop/wrapper/flight/conversions.h"
#include "cbf_teleop/wrapper/flight/status_msg.h"

namespace cbf_teleop {
namespace wrapper {
namespace {

// A publisher counts as present for this long after its last message: far longer than any gap
// of a live one (a gamepad driver repeats at 20 Hz or more, mocap runs at 50 Hz or more), short
// enough that arming after a second source was switched off waits only this long.
constexpr double kPublisherWindowS = 1.0;
// /diagnostics period, on the steady clock (diagnostic_updater's own period runs on ROS time,
// which a backward jump or a stopped /clock would hold up).
constexpr double kDiagnosticsPeriodS = 1.0;

double steadyNowS() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// An empty list changes nothing: the answer only shows that the driver's vehicle loop runs.
bool callUpdateParams(const std::string& resolved_name) {
  cbf_teleop::UpdateParams srv;
  return ros::service::call(resolved_name, srv);
}

}  // namespace

RectifierNode::RectifierNode(ros::NodeHandle nh, ros::NodeHandle pnh, const NodeConfig& config,
                             const std::string& config_yaml,
                             std::vector<YamlDifference> changed_parameters)
    : config_(config),
      nh_(nh),
      pnh_(pnh),
      diagnostics_(nh, pnh),
      core_(config.rectifier.rectifier, config.rectifier.barriers, config.rectifier.estimator,
            config.supervisor, config.rectifier.latency_compensation_s),
      // ROS time standing still for a pose timeout while poses arrive: their age is unknown.
      step_clock_(config.supervisor.pose_timeout_s),
      last_step_steady_s_(steadyNowS()),
      last_diagnostics_steady_s_(last_step_steady_s_),
      joy_source_(kPublisherWindowS),
      pose_source_(kPublisherWindowS),
      changed_parameters_(std::move(changed_parameters)),
      rumble_(config.training.rumble, config.training.round.override_threshold_mps2) {
  cmd_pub_ = nh_.advertise<geometry_msgs::Twist>("cmd_vel", 1);
  // A deep queue: a recorder stalled for a moment must not lose ticks, or the bag cannot be
  // replayed exactly past them (rectifier_replay needs every armed tick's status).
  status_pub_ = pnh_.advertise<cbf_teleop::RectifierStatus>("status", 100);
  config_pub_ = pnh_.advertise<std_msgs::String>("config", 1, true);
  std_msgs::String config_msg;
  config_msg.data = config_yaml;
  config_pub_.publish(config_msg);

  const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
  // Every joy message must reach the callback (which keeps the latest and ORs the buttons), or
  // a short press could be lost in the transport queue and a bag would not replay exactly.
  joy_sub_ = nh_.subscribe("joy", 10, &RectifierNode::joyCallback, this, hints);
  if (config_.pose_from_tf) {
    tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_);
  } else {
    // Several poses may arrive between two steps; every one is fused, so keep a few.
    pose_sub_ = nh_.subscribe("pose", 10, &RectifierNode::poseCallback, this, hints);
  }

  diagnostics_.setHardwareID("crazyflie");
  joy_rate_min_hz_ = 1.0 / config_.supervisor.joy_timeout_s;
  joy_rate_max_hz_ = 1000.0;
  // Slower, and the node coasts on the model between every two poses.
  pose_rate_min_hz_ = 1.0 / config_.rectifier.estimator.coast_after_s;
  pose_rate_max_hz_ = 2000.0;
  joy_rate_ = std::make_unique<diagnostic_updater::FrequencyStatus>(
      diagnostic_updater::FrequencyStatusParam(&joy_rate_min_hz_, &joy_rate_max_hz_), "joy rate");
  pose_rate_ = std::make_unique<diagnostic_updater::FrequencyStatus>(
      diagnostic_updater::FrequencyStatusParam(&pose_rate_min_hz_, &pose_rate_max_hz_),
      "pose rate");
  diagnostics_.add(*joy_rate_);
  diagnostics_.add(*pose_rate_);
  diagnostics_.add("rectifier", this, &RectifierNode::diagnose);
  diagnostics_.add("driver and gamepad", this, &RectifierNode::diagnoseFlightDay);
  diagnostics_.add("input sources and clock", this, &RectifierNode::diagnoseSources);

  if (!config_.link_topic.empty()) {
    link_sub_ = nh_.subscribe(config_.link_topic, 1, &RectifierNode::linkCallback, this, hints);
  }
  if (!config_.emergency_service.empty()) {
    emergency_ =
        std::make_unique<BackgroundServiceCall>(nh_.resolveName(config_.emergency_service));
  }
  if (!config_.link_ready_service.empty()) {
    link_ready_ = std::make_unique<BackgroundServiceCall>(
        nh_.resolveName(config_.link_ready_service), callUpdateParams, 1.0);
  }
  for (const YamlDifference& d : changed_parameters_) {
    ROS_ERROR("rectifier_node: respawned with a parameter changed since the launch: %s",
              describe(d).c_str());
  }
  if (!changed_parameters_.empty()) {
    ROS_ERROR("rectifier_node: arming is refused until the launch is restarted (%zu changed)",
              changed_parameters_.size());
  }

  const TrainingConfig& training = config_.training;
  if (training.log_enabled) {
    training_log_ = std::make_unique<training::TrainingLog>(
        training.log, trainingSession(training, config_.rectifier.scenario_name,
                                      core_.rectifier().barriers(), config_yaml, "live"));
    training_log_->start();
    training_recorder_ = std::make_unique<training::TrainingRecorder>(
        training.round, core_.rectifier().barriers(), training.checkpoint_period_s,
        training_log_.get());
    diagnostics_.add("training log", this, &RectifierNode::diagnoseTraining);
    ROS_INFO("rectifier_node: training log %s: pilot '%s', vehicle '%s'", training.log.path.c_str(),
             training.pilot_name.c_str(), training.vehicle_name.c_str());
  }
  if (training.rumble.enabled) {
    feedback_pub_ = nh_.advertise<sensor_msgs::JoyFeedbackArray>("joy/set_feedback", 1, true);
  }

  markers_ =
      std::make_unique<MarkerPublisher>(pnh_, config_.world_frame, config_.marker_rate_hz,
                                        config_.rectifier.constraints, config_.rectifier.barriers);
  timer_ =
      nh_.createTimer(ros::Duration(1.0 / config_.rate_hz), &RectifierNode::timerCallback, this);
  steady_timer_ = nh_.createSteadyTimer(ros::WallDuration(1.0 / config_.rate_hz),
                                        &RectifierNode::steadyTimerCallback, this);
  ROS_INFO("rectifier_node: scenario '%s' with %zu barriers, %s at %.0f Hz; DISARMED",
           config_.rectifier.scenario_name.c_str(), config_.rectifier.barriers.size(),
           config_.trigger_on_pose ? "timer + every pose" : "timer", config_.rate_hz);
}

bool RectifierNode::fromOurSource(InputSource* source, const char* topic,
                                  const std::string& publisher) {
  const InputSource::Verdict verdict = source->accept(publisher, steadyNowS());
  if (verdict == InputSource::Verdict::kIgnoreNewcomer) {
    ROS_ERROR(
        "rectifier_node: %s has another publisher, %s, during the flight on %s: its messages are "
        "ignored (the flight stays on the publisher it was armed on, and fails safe if that one "
        "is lost)",
        topic, publisher.c_str(), source->boundTo().c_str());
  }
  return verdict == InputSource::Verdict::kUse;
}

void RectifierNode::joyCallback(const ros::MessageEvent<sensor_msgs::Joy const>& event) {
  if (!fromOurSource(&joy_source_, "joy", event.getPublisherName())) return;
  const sensor_msgs::Joy::ConstPtr& msg = event.getMessage();
  ++joy_received_;
  ++joy_received_this_tick_;
  last_joy_seq_ = msg->header.seq;
  const JoystickReading reading = mapJoystick(config_.joystick, msg->axes, msg->buttons);
  const ros::Time clock = ros::Time::now();
  const double received_s = step_clock_.update(clock.toSec(), steadyNowS());
  const ros::Time received = rosStamp(clock, received_s);
  if (!core_.receiveJoystick(reading, received_s)) {
    ++rejected_joy_;
    ROS_WARN_THROTTLE(1.0, "rectifier_node: joystick message rejected: %s (axes %zu, buttons %zu)",
                      reading.message, msg->axes.size(), msg->buttons.size());
    return;
  }
  joy_receive_time_ = received;
  joy_stamp_ = msg->header.stamp;
  joy_rate_->tick();
}

void RectifierNode::poseCallback(const ros::MessageEvent<geometry_msgs::PoseStamped const>& event) {
  if (!fromOurSource(&pose_source_, "pose", event.getPublisherName())) return;
  const geometry_msgs::PoseStamped::ConstPtr& msg = event.getMessage();
  if (num_pending_poses_ == kPoseQueue) {
    std::rotate(pending_poses_.begin(), pending_poses_.begin() + 1, pending_poses_.end());
    --num_pending_poses_;
    ++dropped_poses_;
  }
  pending_poses_[num_pending_poses_++] =
      PendingPose{msg->header.stamp, msg->header.seq, toEigen(msg->pose.position),
                  toEigen(msg->pose.orientation)};
  pose_rate_->tick();
  if (config_.trigger_on_pose) step(ros::Time::now());
}

void RectifierNode::linkCallback(const topic_tools::ShapeShifter::ConstPtr& /*msg*/) {
  has_link_message_ = true;
  link_message_time_ = ros::Time::now();
}

LinkObservation RectifierNode::observeLink(const ros::Time& now) {
  LinkObservation link;
  link.checked = config_.link_check;
  link.cmd_subscribers = static_cast<int>(cmd_pub_.getNumSubscribers());
  // A driver that goes away takes its messages with it: a new one starts with none.
  if (link.cmd_subscribers == 0) has_link_message_ = false;
  link.message_required = !config_.link_topic.empty();
  link.message_age_s = has_link_message_ ? std::max(0.0, (now - link_message_time_).toSec())
                                         : std::numeric_limits<double>::infinity();
  if (link_ready_) {
    // The probe's answer holds for one unbroken link session; a break (a driver restarting, or
    // one whose service went away) asks again, and the new driver answers once it is ready.
    const bool session =
        link.cmd_subscribers > 0 &&
        (!link.message_required || link.message_age_s <= config_.supervisor.link_timeout_s) &&
        !(link_ready_->checked() && !link_ready_->exists() &&
          link_ready_->state() == BackgroundServiceCall::State::kAnswered);
    if (session && !link_session_) link_ready_->request();
    if (!session && link_session_) link_ready_->reset();
    link_session_ = session;
    link.ready_required = true;
    link.ready = session && link_ready_->state() == BackgroundServiceCall::State::kAnswered;
  }
  return link;
}

InputSources RectifierNode::observeSources() const {
  const double steady = steadyNowS();
  InputSources sources;
  // Heard, or connected without having published yet (a bridge whose body is not tracked).
  sources.joy_publishers =
      std::max(joy_source_.count(steady), static_cast<int>(joy_sub_.getNumPublishers()));
  sources.pose_publishers =
      config_.pose_from_tf
          ? 1
          : std::max(pose_source_.count(steady), static_cast<int>(pose_sub_.getNumPublishers()));
  sources.clock_stalled = step_clock_.stalled();
  sources.parameters_changed = !changed_parameters_.empty();
  return sources;
}

void RectifierNode::bindSources(const SupervisedStep& step) {
  if (step.just_armed) {
    joy_source_.bind();
    pose_source_.bind();
  } else if (step.decision->mode == FlightMode::kDisarmed) {
    joy_source_.unbind();
    pose_source_.unbind();
  }
}

void RectifierNode::publishZeroOnExit() {
  timer_.stop();
  if (training_recorder_) training_recorder_->stop(ros::WallTime::now().toSec());
  if (feedback_pub_) publishRumble(0.0);
  ROS_INFO("rectifier_node: shutting down: zero thrust on %s for %.2f s",
           cmd_pub_.getTopic().c_str(), config_.shutdown_zero_s);
  const geometry_msgs::Twist zero;
  ros::WallRate rate(config_.rate_hz);
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(config_.shutdown_zero_s);
  while (ros::WallTime::now() < end) {
    cmd_pub_.publish(zero);
    rate.sleep();
  }
}

void RectifierNode::timerCallback(const ros::TimerEvent& event) {
  const double period_s = 1.0 / config_.rate_hz;
  if (event.profile.last_duration.toSec() > period_s) ++overruns_;
  const ros::Time clock = ros::Time::now();
  // With trigger: pose the poses step the node and the timer is the heartbeat: it steps only
  // when no step has run for 1.5 periods (mocap late or lost), so that stale input still fails
  // safe on time, without a second step for every pose (1.5: a pose a little late under load
  // is not stepped twice; a clock that went back, e.g. simulated time restarted, steps).
  const bool pose_steps = config_.trigger_on_pose && !config_.pose_from_tf;
  if (!pose_steps || clock < last_step_clock_ ||
      (clock - last_step_clock_).toSec() >= 1.5 * period_s) {
    step(clock);
  }
}

void RectifierNode::steadyTimerCallback(const ros::SteadyTimerEvent& /*event*/) {
  const double steady = steadyNowS();
  // ROS time stalled: no ROS timer fires, and poses may stop too; the steady clock steps.
  if (step_clock_.stalled() && steady - last_step_steady_s_ >= 1.5 / config_.rate_hz) {
    step(ros::Time::now());
  }
  if (steady - last_diagnostics_steady_s_ >= kDiagnosticsPeriodS) {
    last_diagnostics_steady_s_ = steady;
    diagnostics_.force_update();
  }
}

void RectifierNode::logClockStall() {
  if (step_clock_.stalls() != clock_stalls_logged_ && step_clock_.stalled()) {
    clock_stalls_logged_ = step_clock_.stalls();
    ROS_ERROR(
        "rectifier_node: ROS time stands still at %.3f s while poses keep arriving (%s); the "
        "step clock runs on the steady clock, arming is refused and a flight descends",
        step_clock_.lastClockS(),
        !ros::Time::isSimTime()           ? "the wall clock stopped?"
        : step_clock_.lastClockS() == 0.0 ? "/use_sim_time is true and nothing publishes /clock"
                                          : "/use_sim_time is true and /clock stopped");
  }
}

void RectifierNode::lookupTfPose() {
  geometry_msgs::TransformStamped tf;
  try {
    tf = tf_buffer_->lookupTransform(config_.world_frame, config_.vehicle_frame, ros::Time(0));
  } catch (const tf2::TransformException& e) {
    ROS_WARN_THROTTLE(1.0, "rectifier_node: no pose from tf (%s -> %s): %s",
                      config_.world_frame.c_str(), config_.vehicle_frame.c_str(), e.what());
    return;
  }
  if (tf.header.stamp <= last_tf_stamp_) return;
  last_tf_stamp_ = tf.header.stamp;
  const auto& t = tf.transform.translation;
  pending_poses_[0] = PendingPose{tf.header.stamp, 0, Eigen::Vector3d(t.x, t.y, t.z),
                                  toEigen(tf.transform.rotation)};
  num_pending_poses_ = 1;
  pose_rate_->tick();
}

void RectifierNode::fusePendingPoses(double clock_s, double steady_s, double t_s) {
  for (int i = 0; i < num_pending_poses_; ++i) {
    const PendingPose& p = pending_poses_[i];
    const PoseCheck check =
        core_.addPose(step_clock_.toStepTime(p.stamp.toSec()), p.position_m, p.orientation, t_s);
    step_clock_.notePose(clock_s, steady_s, check == PoseCheck::kAccepted);
    ++poses_fused_;
    last_pose_seq_ = p.seq;
    if (check == PoseCheck::kAccepted) {
      last_pose_stamp_ = p.stamp;
    } else {
      ++rejected_poses_;
      ROS_WARN_THROTTLE(1.0, "rectifier_node: pose rejected: %s", toString(check));
    }
  }
  num_pending_poses_ = 0;
}

void RectifierNode::step(const ros::Time& clock) {
  // The node's clock, kept running through backward jumps (StepClock); no message moves it. A
  // pose stamped more than max_stamp_lead_s after it is rejected (a wrong mocap clock), so one
  // bad stamp can neither freeze the failsafes' timers nor age every later pose. The step is
  // timed at the clock or, when the clock is late, at the newest pose (at most the lead ahead).
  const double steady = steadyNowS();
  const double t_clock_s = step_clock_.update(clock.toSec(), steady);
  last_step_steady_s_ = steady;
  if (step_clock_.backwardJumps() != clock_jumps_logged_) {
    clock_jumps_logged_ = step_clock_.backwardJumps();
    ROS_WARN_THROTTLE(1.0,
                      "rectifier_node: ROS time jumped backwards (%ld times so far); the step "
                      "clock runs on, %.3f s ahead of it",
                      clock_jumps_logged_, step_clock_.offsetS());
  }
  if (config_.pose_from_tf) lookupTfPose();
  fusePendingPoses(clock.toSec(), steady, t_clock_s);

  logClockStall();
  link_ = observeLink(clock);
  core_.setLink(link_);
  core_.setSources(observeSources());
  const auto start = std::chrono::steady_clock::now();
  const SupervisedStep& step = core_.step(t_clock_s);
  const double step_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  max_step_time_s_ = std::max(max_step_time_s_, step_time_s);
  const SupervisorDecision& out = *step.decision;
  bindSources(step);

  cmd_pub_.publish(toTwist(out.command, config_.trim));

  relaxed_steps_ += out.qp_relaxed ? 1 : 0;
  failed_steps_ += out.rectifier_failed ? 1 : 0;
  logEvents(out);
  // The zero thrust is already published; the call runs on its own thread.
  if (out.mode == FlightMode::kEmergency && emergency_) emergency_->request();
  logLinkAndEmergency(out);
  trainStep(step);
  const ros::Time now = rosStamp(clock, step.t_s);
  last_step_stamp_ = now;
  publishStatus(now, step, step_time_s);
  markers_->update(now, step.state, step.result, out, core_.expertise().value());
  last_step_clock_ = clock;
  ++tick_;
  joy_received_this_tick_ = 0;
}

ros::Time RectifierNode::rosStamp(const ros::Time& clock, double t_s) const {
  // The stamp t_s came from (the clock, the newest pose or the previous step) while no backward
  // jump has offset the step clock, so a replay reads back the very double the step used;
  // otherwise t_s itself.
  if (step_clock_.offsetS() == 0.0) {
    for (const ros::Time& source : {clock, last_pose_stamp_, last_step_stamp_}) {
      if (source.toSec() == t_s) return source;
    }
  }
  return ros::Time(t_s);
}

void RectifierNode::logEvents(const SupervisorDecision& decision) {
  for (int i = 0; i < decision.num_events; ++i) {
    const SupervisorEventRecord& e = decision.events[i];
    switch (e.event) {
      case SupervisorEvent::kArmed:
      case SupervisorEvent::kJoystickRecovered:
      case SupervisorEvent::kDisarmedByButton:
      case SupervisorEvent::kLanded:
      case SupervisorEvent::kDescentFinished:
        ROS_INFO("rectifier_node: %s", e.message);
        break;
      case SupervisorEvent::kEmergency:
        ROS_ERROR("rectifier_node: %s", e.message);
        break;
      default:
        ROS_WARN("rectifier_node: %s", e.message);
        break;
    }
  }
}

void RectifierNode::logLinkAndEmergency(const SupervisorDecision& decision) {
  if (!link_logged_ || decision.link != link_state_) {
    if (linkPresent(decision.link)) {
      if (link_logged_)
        ROS_INFO("rectifier_node: link to the vehicle: %s", toString(decision.link));
    } else {
      ROS_WARN("rectifier_node: no link to the vehicle: %s; arming is refused",
               toString(decision.link));
    }
    link_state_ = decision.link;
    link_logged_ = true;
  }
  if (!emergency_) return;
  const BackgroundServiceCall::State state = emergency_->state();
  if (state != emergency_logged_) {
    if (state == BackgroundServiceCall::State::kAnswered) {
      ROS_INFO("rectifier_node: EMERGENCY: %s answered", emergency_->name().c_str());
    } else if (state != BackgroundServiceCall::State::kCalling) {
      ROS_ERROR("rectifier_node: EMERGENCY: zero thrust latched; %s: %s",
                emergency_->name().c_str(), toString(state));
    }
    emergency_logged_ = state;
  }
  if (state == BackgroundServiceCall::State::kCalling && !emergency_timeout_logged_ &&
      emergency_->secondsSinceRequest() > config_.emergency_timeout_s) {
    ROS_ERROR(
        "rectifier_node: EMERGENCY: zero thrust latched; %s has not answered within %.1f s "
        "(emergency_timeout_s); the call goes on beside the loop",
        emergency_->name().c_str(), config_.emergency_timeout_s);
    emergency_timeout_logged_ = true;
  }
}

namespace {

// The publishers heard, and how many are connected when more are than were heard.
std::string publishersText(const std::vector<std::string>& heard, int connected) {
  std::string text = joinNames(heard);
  if (connected > static_cast<int>(heard.size())) {
    text += (heard.empty() ? "" : "; ") + std::to_string(connected) +
            " connected (rostopic info names them)";
  }
  return text;
}

}  // namespace

void RectifierNode::publishStatus(const ros::Time& now, const SupervisedStep& step,
                                  double step_time_s) {
  const SupervisorDecision& d = *step.decision;
  if (status_pub_.getNumSubscribers() == 0) return;
  // A refused arm request shows for a while, so nobody has to catch the one tick it happened.
  if (d.arm_refusal != ArmRefusal::kNone) {
    last_refusal_ = d.arm_refusal;
    last_refusal_time_ = now;
  }
  StatusContext c;
  c.stamp = now;
  if (last_refusal_ != ArmRefusal::kNone && d.mode == FlightMode::kDisarmed &&
      (now - last_refusal_time_).toSec() < 3.0) {
    c.shown_refusal = last_refusal_;
  }
  c.joy_stamp = joy_stamp_;
  c.joy_receive_stamp = joy_receive_time_;
  c.pose_stamp = last_pose_stamp_;
  c.tick = tick_;
  c.poses_fused = poses_fused_;
  c.pose_seq = last_pose_seq_;
  c.joy_received = joy_received_;
  c.joy_received_this_tick = joy_received_this_tick_;
  c.joy_seq = last_joy_seq_;
  c.step_time_s = step_time_s;
  c.expertise = core_.expertise().value();
  c.link = link_;
  if (training_log_) {
    c.training.log_state = training_log_->state();
    c.training.round = training_recorder_->tracker().stats().round;
    c.training.round_running = training_recorder_->tracker().running();
    c.training.log_dropped = training_log_->dropped();
    c.training.log_write_errors = training_log_->writeErrors();
  }
  c.training.rumble_intensity = rumble_.sent();
  if (emergency_) c.emergency_call = toString(emergency_->state());
  if (emergency_ && emergency_->state() == BackgroundServiceCall::State::kCalling &&
      emergency_->secondsSinceRequest() > config_.emergency_timeout_s) {
    c.emergency_call = "no answer within emergency_timeout_s";
  }
  cbf_teleop::RectifierStatus s = toStatusMsg(config_, step, core_.rectifier().barriers(), c);
  addSourceStatus(&s);
  const ArmRefusal shown = c.shown_refusal != ArmRefusal::kNone ? c.shown_refusal : d.not_ready;
  if (shown == ArmRefusal::kSeveralJoyPublishers) {
    s.reason += ": " + publishersText(s.joy_publishers, s.joy_publishers_connected);
  }
  if (shown == ArmRefusal::kSeveralPosePublishers) {
    s.reason += ": " + publishersText(s.pose_publishers, s.pose_publishers_connected);
  }
  if (shown == ArmRefusal::kParametersChanged) {
    s.reason += ": " + joinNames(s.changed_parameters);
  }
  if (!s.ignored_publishers.empty()) {
    s.reason += "; ERROR: ignoring other publishers (" + joinNames(s.ignored_publishers) +
                "), flying on " + joy_source_.boundTo() + " (joy) and " +
                (config_.pose_from_tf ? std::string("tf") : pose_source_.boundTo()) + " (pose)";
  }
  status_pub_.publish(s);
}

void RectifierNode::diagnose(diagnostic_updater::DiagnosticStatusWrapper& status) {
  const FlightMode mode = core_.supervisor().mode();
  if (mode == FlightMode::kEmergency) {
    status.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "EMERGENCY (zero thrust latched)");
  } else if (mode == FlightMode::kFailsafe) {
    status.summary(diagnostic_msgs::DiagnosticStatus::ERROR, core_.supervisor().decision().reason);
  } else if (failed_steps_ > 0 || overruns_ > 0) {
    status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "QP failures or loop overruns");
  } else {
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, toString(mode));
  }
  status.add("mode", toString(mode));
  status.add("relaxed (infeasible) steps", relaxed_steps_);
  status.add("failed rectifier steps", failed_steps_);
  status.add("loop overruns", overruns_);
  status.add("rejected poses", rejected_poses_);
  status.add("dropped poses", dropped_poses_);
  status.add("rejected joystick messages", rejected_joy_);
  status.add("max step time [s]", max_step_time_s_);
  status.add("backward jumps of ROS time", step_clock_.backwardJumps());
}

void RectifierNode::diagnoseFlightDay(diagnostic_updater::DiagnosticStatusWrapper& status) {
  const SupervisorDecision& d = core_.supervisor().decision();
  std::string problems;
  auto add = [&problems](const std::string& p) { problems += (problems.empty() ? "" : "; ") + p; };
  if (!linkPresent(d.link)) add(std::string("no link: ") + toString(d.link));
  if (emergency_ && config_.link_check && emergency_->checked() && !emergency_->exists()) {
    add("no service " + emergency_->name());
  }
  if (!d.joystick_fresh) {
    add("gamepad: no valid joy message within joy_timeout_s");
  } else if (!d.thrust_stick_seen_low && d.mode == FlightMode::kDisarmed) {
    add("gamepad: no real reading yet (thrust stick never at its bottom; joy reports 0 until a "
        "stick moves)");
  }
  if (problems.empty()) {
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, "driver linked, gamepad live");
  } else {
    status.summary(diagnostic_msgs::DiagnosticStatus::ERROR, problems);
  }
  status.add("link", toString(d.link));
  status.add("cmd_vel subscribers", link_.cmd_subscribers);
  status.add("link topic", config_.link_topic.empty() ? "(none)" : config_.link_topic);
  status.add("link topic age [s]", link_.message_age_s);
  status.add("emergency service", emergency_ ? emergency_->name() : "(none)");
  status.add("emergency service exists", emergency_ && emergency_->exists());
  status.add("emergency call", emergency_ ? toString(emergency_->state()) : "");
  status.add("thrust stick seen low", d.thrust_stick_seen_low);
}

void RectifierNode::trainStep(const SupervisedStep& step) {
  if (training_recorder_) {
    training_recorder_->add(step, ros::WallTime::now().toSec());
    // Said once per change of state (the text takes the log's lock; a change is rare).
    const training::LogState state = training_log_->state();
    if (state != training_log_state_) {
      training_log_state_ = state;
      if (training::logHealthy(state)) {
        ROS_INFO("rectifier_node: training log: %s", toString(state));
      } else {
        ROS_WARN("rectifier_node: training log: %s (%s); the rounds wait and it is tried again",
                 toString(state), training_log_->status().message.c_str());
      }
    }
  }
  if (!feedback_pub_) return;
  const double deviation_mps2 =
      step.rectified ? (step.result->u_hat_mps2 - step.result->u_mps2).norm() : 0.0;
  const training::RumbleCommand cue = rumble_.update(step.t_s, step.decision->mode, deviation_mps2);
  if (cue.send) publishRumble(cue.intensity);
}

void RectifierNode::publishRumble(double intensity) {
  // joy: id 0 is the strong (low-frequency) motor, id 1 the weak one; both carry the cue.
  sensor_msgs::JoyFeedbackArray msg;
  msg.array.resize(2);
  for (int id = 0; id < 2; ++id) {
    msg.array[id].type = sensor_msgs::JoyFeedback::TYPE_RUMBLE;
    msg.array[id].id = static_cast<uint8_t>(id);
    msg.array[id].intensity = static_cast<float>(intensity);
  }
  feedback_pub_.publish(msg);
}

void RectifierNode::diagnoseTraining(diagnostic_updater::DiagnosticStatusWrapper& status) {
  const training::LogStatus log = training_log_->status();
  if (training::logHealthy(log.state)) {
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, toString(log.state));
  } else {
    status.summary(diagnostic_msgs::DiagnosticStatus::WARN,
                   std::string("training log: ") + toString(log.state) +
                       (log.message.empty() ? "" : " (" + log.message + ")"));
  }
  status.add("database", config_.training.log.path);
  status.add("pilot", config_.training.pilot_name);
  status.add("vehicle", config_.training.vehicle_name);
  status.add("round", training_recorder_->tracker().stats().round);
  status.add("round running", training_recorder_->tracker().running());
  status.add("updates handed over", log.updates_posted);
  status.add("updates dropped (queue full)", log.dropped);
  status.add("failed writes (retried)", log.write_errors);
  status.add("rounds written", log.rounds_written);
  status.add("rounds waiting to be written", log.rounds_waiting);
  status.add("rounds of dead processes marked interrupted", log.interrupted_marked);
}

void RectifierNode::addSourceStatus(cbf_teleop::RectifierStatus* s) const {
  const double steady = steadyNowS();
  s->joy_publishers = joy_source_.present(steady);
  s->joy_publishers_connected = static_cast<int>(joy_sub_.getNumPublishers());
  if (!config_.pose_from_tf) {
    s->pose_publishers = pose_source_.present(steady);
    s->pose_publishers_connected = static_cast<int>(pose_sub_.getNumPublishers());
  }
  s->joy_source = joy_source_.boundTo();
  s->pose_source = pose_source_.boundTo();
  s->ignored_publishers = joy_source_.intruders(steady);
  for (const std::string& p : pose_source_.intruders(steady)) s->ignored_publishers.push_back(p);
  s->clock_stalled = step_clock_.stalled();
  s->clock_still_s = step_clock_.stillForS();
  for (const YamlDifference& d : changed_parameters_) s->changed_parameters.push_back(d.key);
}

void RectifierNode::diagnoseSources(diagnostic_updater::DiagnosticStatusWrapper& status) {
  cbf_teleop::RectifierStatus s;
  addSourceStatus(&s);
  std::string problems;
  auto add = [&problems](const std::string& p) { problems += (problems.empty() ? "" : "; ") + p; };
  if (!s.ignored_publishers.empty()) {
    add("other publishers during the flight, ignored: " + joinNames(s.ignored_publishers));
  } else if (!joy_source_.bound()) {
    const auto several = [&add](const char* topic, const std::vector<std::string>& heard,
                                int connected) {
      if (std::max(static_cast<int>(heard.size()), connected) > 1) {
        add(std::string("several publishers on ") + topic + ": " +
            publishersText(heard, connected));
      }
    };
    several("joy", s.joy_publishers, s.joy_publishers_connected);
    several("pose", s.pose_publishers, s.pose_publishers_connected);
  }
  if (ros::Time::isSimTime() && ros::Time::now().isZero()) {
    add("/use_sim_time is true and nothing publishes /clock (ROS time is 0)");
  } else if (s.clock_stalled) {
    add("ROS time stands still while poses arrive (/clock stopped?)");
  }
  if (!s.changed_parameters.empty()) {
    add("parameters changed since the launch (arming refused, restart the launch): " +
        joinNames(s.changed_parameters));
  }
  if (problems.empty()) {
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, "one source per input, clock running");
  } else {
    status.summary(diagnostic_msgs::DiagnosticStatus::ERROR, problems);
  }
  status.add("joy publishers", joinNames(s.joy_publishers));
  status.add("pose publishers",
             config_.pose_from_tf ? std::string("(tf)") : joinNames(s.pose_publishers));
  status.add("flying on (joy)", s.joy_source);
  status.add("flying on (pose)", s.pose_source);
  status.add("ignored messages", joy_source_.ignored() + pose_source_.ignored());
  status.add("ROS time stands still [s]", s.clock_still_s);
  status.add("ROS time stalls", step_clock_.stalls());
  status.add("changed parameters", joinNames(s.changed_parameters));
}

}  // namespace wrapper
}  // namespace cbf_teleop
