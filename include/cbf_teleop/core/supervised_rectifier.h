// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <limits>
#include <vector>

#include "cbf_teleop/core/command_history.h"
#include "cbf_teleop/core/expertise.h"
#include "cbf_teleop/core/flight_supervisor.h"
#include "cbf_teleop/core/joystick_map.h"
#include "cbf_teleop/core/learned_vehicle.h"
#include "cbf_teleop/core/rectifier.h"
#include "cbf_teleop/core/state_estimator.h"

namespace cbf_teleop {

/// An estimate taken as given instead of the estimator's (a replay on the recorded estimate).
struct GivenEstimate {
  bool initialized = false;
  double pose_age_s = std::numeric_limits<double>::infinity();
  VehicleState state;
  /// state.coasting and state.barrier_margin_m are what the node flew (a recording that has
  /// them): taken as they are. Otherwise they are worked out from pose_age_s, as the estimator
  /// would, which may differ in the last bits from the estimator's own sum of the same times.
  bool coast_given = false;
};

/// What one SupervisedRectifier::step() did. The pointers are into the SupervisedRectifier; what
/// they point to changes at its next step() or resetSupervision().
struct SupervisedStep {
  double t_s = 0.0;
  bool estimator_initialized = false;  ///< What the supervisor was given.
  double pose_age_s = std::numeric_limits<double>::infinity();
  /// The estimate at t_s + latency compensation whenever the estimator has a pose (zero before).
  VehicleState state;
  /// What the coast and a landing fly (SupervisorInputs::disturbance_mps2) [m/s², world].
  Eigen::Vector3d learned_disturbance_mps2 = Eigen::Vector3d::Zero();
  bool just_armed = false;           ///< Armed at this step (rectifier and expertise were reset).
  bool rectified = false;            ///< The rectifier ran; `result` is this step's.
  CrazyflieCommand rectifier_input;  ///< What the supervisor gave the rectifier (pilot + yaw hold).
  const SupervisorDecision* decision = nullptr;  ///< Final (after postStep()); never null.
  const RectifierResult* result = nullptr;       ///< Null unless `rectified`.
};

/// rectifier_node's pipeline without ROS: mocap poses into the state estimator, the gamepad's
/// latest reading, and one step estimator → supervisor → rectifier → supervisor, with the
/// expertise of eq. (21) over the ARMED steps. rectifier_node, the bag replay
/// (rectifier_replay) and the lock-step closed loop all fly through this one object, so what is
/// replayed and what is simulated is what flies.
///
/// Between two steps any number of poses (all fused, in order) and joystick readings (the latest
/// is used, with the arm, disarm and emergency buttons ORed over the readings it replaced, so a
/// press shorter than a step is not lost) may arrive.
///
/// The vehicle model the estimator coasts on through mocap gaps: every command sent while flying
/// (ARMED or FAILSAFE; at rest otherwise) is taken to produce, once it arrives, the acceleration
/// and yaw rate of the vehicle the observer learned (LearnedVehicle of VehicleLearning over the
/// rectifier's d̂ since arming, which the supervisor gets as SupervisorInputs::disturbance_mps2),
/// after the rectifier's delays (BrakingModelParams::horizontalDelayS() for x, y and the yaw rate,
/// verticalDelayS() for z, both braking models; attitude_lag_compensation_s and none for
/// BarrierModelKind::kPaperEcbf).
class SupervisedRectifier {
 public:
  /// Preconditions: every parameter struct validates, barriers from buildBarriers(), and
  /// rectifier.thrust_map reaches m·g (as FlightSupervisor requires).
  SupervisedRectifier(const RectifierParams& rectifier, std::vector<NamedBarrier> barriers,
                      const StateEstimatorParams& estimator, const SupervisorParams& supervisor,
                      double latency_compensation_s);

  /// Fuses a pose stamped stamp_s [s] before the step at clock_s [s] (StateEstimator::addPose()
  /// with the clock: a stamp more than max_stamp_lead_s ahead of clock_s is rejected). Stamps
  /// and clock_s are on the time base of step().
  PoseCheck addPose(double stamp_s, const Eigen::Vector3d& position_m,
                    const Eigen::Quaterniond& orientation, double clock_s);

  /// Takes a decoded joystick message received at receive_s [s] (the clock of step()) for the
  /// next step. Returns false when it is invalid (reading.valid false): then only its emergency
  /// and disarm buttons are kept for the next step, so an emergency request is never dropped.
  bool receiveJoystick(const JoystickReading& reading, double receive_s);

  /// One control step at the clock t_s [s]. The step is timed at max(t_s, the previous step,
  /// the newest accepted pose's stamp), reported in SupervisedStep::t_s: a pose may lead the
  /// clock by up to max_stamp_lead_s when the clock is late (simulated time on its own
  /// connection), and a step timed before its own input would give it a negative age. No
  /// message moves it further (addPose() rejects stamps beyond the lead). With `given`, the
  /// supervisor and rectifier get that estimate instead of the estimator's prediction (marked
  /// coasting, with its margin, as given or from its pose age: GivenEstimate::coast_given). The
  /// supervisor gets the estimator's state whenever it has a pose (initialised or not);
  /// SupervisedStep::state too.
  const SupervisedStep& step(double t_s, const GivenEstimate* given = nullptr);

  /// A fresh supervisor, rectifier and expertise, no pending joystick reading (the state of a
  /// DISARMED step as far as anything later depends on it, bar the button baseline: preRoll()).
  /// The estimator is kept.
  void resetSupervision();

  /// Gives the supervisor `reading` (received at receive_s) as the previous message, so that an
  /// arm press after it is judged as an edge from it, without a step's other effects.
  void preRoll(double t_s, const JoystickReading& reading, double receive_s);

  /// The link observation for the next steps (FlightSupervisor policy (e)); until called, the
  /// link is not checked and counts as present.
  void setLink(const LinkObservation& link) { link_ = link; }

  /// Publishers, clock and parameters for the next steps (FlightSupervisor policy (h)); until
  /// called, they raise nothing.
  void setSources(const InputSources& sources) { sources_ = sources; }

  /// Sets the receive time of the last joystick reading [s] (a replay starting mid-flight).
  void setJoystickReceiveTime(double receive_s) { joystick_receive_s_ = receive_s; }

  const StateEstimator& estimator() const { return estimator_; }
  const Rectifier& rectifier() const { return rectifier_; }
  const FlightSupervisor& supervisor() const { return supervisor_; }
  const ExpertiseAccumulator& expertise() const { return expertise_; }

 private:
  Rectifier rectifier_;
  StateEstimator estimator_;
  SupervisorParams supervisor_params_;
  FlightSupervisor supervisor_;
  ExpertiseAccumulator expertise_;
  double latency_compensation_s_;
  double last_t_s_ = -std::numeric_limits<double>::infinity();

  bool joystick_pending_ = false;
  JoystickReading joystick_;
  double joystick_receive_s_ = 0.0;
  PoseCheck last_pose_check_ = PoseCheck::kAccepted;
  LinkObservation link_;
  InputSources sources_;

  /// The model's input to the estimator after a step at t_s whose final command is `command`
  /// in `mode`, at the yaw the command was mapped with.
  void recordModelInput(double t_s, FlightMode mode, const CrazyflieCommand& command,
                        double yaw_rad);

  RectifierResult result_;
  SupervisedStep step_;

  /// Accelerations of the commands sent [m/s², world] and their yaw rates [rad/s] (in x), as
  /// the learned vehicle (LearnedVehicle) produces them.
  CommandHistory sent_;
  CommandHistory yaw_rates_;
  double delay_xy_s_ = 0.0;
  double delay_z_s_ = 0.0;
  /// The rectifier's d̂ since arming, learned for the coast and the landing.
  VehicleLearning learning_;
};

}  // namespace cbf_teleop
