// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/sim/soak.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "cbf_teleop/core/step_clock.h"
#include "cbf_teleop/core/supervised_rectifier.h"
#include "cbf_teleop/sim/quadrotor_sim.h"

namespace cbf_teleop {
namespace {

static_assert(static_cast<std::size_t>(FailsafeCause::kLinkLost) + 1 == kNumFailsafeCauses,
              "a count per FailsafeCause");

/// The node's side of a soak, with the bookkeeping of what it did.
class SoakNode {
 public:
  SoakNode(const SoakParams& params, SoakReport* report)
      : config_(params.flight),
        supervised_(config_.rectifier, config_.barriers, config_.estimator, config_.supervisor,
                    config_.latency_compensation_s),
        report_(report),
        dt_(1.0 / config_.control_rate_hz),
        num_axes_(config_.joystick.requiredAxes()),
        num_buttons_(config_.joystick.requiredButtons()),
        axes_(num_axes_, 0.0f),
        buttons_(num_buttons_, 0) {}

  /// The clock reading clock_s [s] as the step time, as RectifierNode does.
  double stepTime(double clock_s) { return clock_.update(clock_s); }
  /// A pose delivered at clock_s [s] (its stamp: vrpn_client_ros stamps at arrival).
  void pose(double clock_s, const MocapSample& sample, double t_s) {
    supervised_.addPose(clock_.toStepTime(clock_s), sample.position_m, sample.orientation, t_s);
  }
  /// A gamepad sample, through its axes as a `joy` message carries it.
  void gamepad(const PilotOutput& out, double t_s) {
    encodeJoystick(config_.joystick, out.command, out.arm, out.disarm, out.emergency, axes_.data(),
                   num_axes_, buttons_.data(), num_buttons_);
    supervised_.receiveJoystick(mapJoystick(config_.joystick, axes_, buttons_), t_s);
  }
  /// One step at t_s; counts what it did into the report and `sortie` (may be null: carrying).
  const SupervisedStep& step(double t_s, SortieRecord* sortie) {
    const SupervisedStep& s = supervised_.step(t_s);
    const SupervisorDecision& d = *s.decision;
    ++report_->steps;
    report_->simulated_s += dt_;
    const CrazyflieCommand& c = d.command;
    const bool valid = std::isfinite(c.roll_rad) && std::isfinite(c.pitch_rad) &&
                       std::isfinite(c.yaw_rate_radps) && std::isfinite(c.thrust_pwm) &&
                       c.thrust_pwm >= 0.0 && c.thrust_pwm <= config_.rectifier.thrust_map.pwm_max;
    report_->commands_valid = report_->commands_valid && valid;
    if (d.mode == FlightMode::kArmed) {
      report_->armed_s += dt_;
      if (mode_ != FlightMode::kArmed) {
        if (ever_armed_) ++report_->re_arms;
        ever_armed_ = true;
      }
    }
    const bool new_failsafe =
        d.mode == FlightMode::kFailsafe && (mode_ != FlightMode::kFailsafe || cause_ != d.cause);
    if (new_failsafe) ++report_->failsafes[static_cast<std::size_t>(d.cause)];
    if (sortie != nullptr) {
      sortie->armed = sortie->armed || d.mode == FlightMode::kArmed;
      if (new_failsafe) ++sortie->failsafes[static_cast<std::size_t>(d.cause)];
      sortie->commands_valid = sortie->commands_valid && valid;
      sortie->final_mode = d.mode;
    }
    mode_ = d.mode;
    cause_ = d.cause;
    report_->clock_backward_jumps = clock_.backwardJumps();
    return s;
  }
  Expertise expertise() const { return supervised_.expertise().value(); }

 private:
  const ClosedLoopConfig& config_;
  StepClock clock_;
  SupervisedRectifier supervised_;
  SoakReport* report_;
  double dt_;
  int num_axes_, num_buttons_;
  std::vector<float> axes_;
  std::vector<std::int32_t> buttons_;
  FlightMode mode_ = FlightMode::kDisarmed;
  FailsafeCause cause_ = FailsafeCause::kNone;
  bool ever_armed_ = false;
};

}  // namespace

const char* toString(SortieFault fault) {
  switch (fault) {
    case SortieFault::kNone:
      return "none";
    case SortieFault::kPoseOutage:
      return "pose outage";
    case SortieFault::kJoystickOutage:
      return "joystick outage";
  }
  return "unknown";
}

SoakReport runSoak(const SoakParams& params,
                   const std::function<void(const SortieRecord&, const SoakReport&)>& on_sortie) {
  SoakReport report;
  const ClosedLoopConfig& f = params.flight;
  SoakNode node(params, &report);
  QuadrotorSim sim(f.sim);
  std::vector<Pilot> pilots;
  pilots.reserve(params.cycle.size());
  for (const SoakSortie& s : params.cycle) pilots.emplace_back(s.pilot);
  const FlightMonitor fresh_monitor(f.barriers);
  FlightMonitor monitor = fresh_monitor;
  report.first_of_slot.reserve(params.cycle.size());
  SortieRecord record;
  record.summary = fresh_monitor.summary();
  std::string crash_text;
  crash_text.reserve(160);

  const double dt = 1.0 / f.control_rate_hz;
  const long sortie_steps = std::lround(params.sortie_s * f.control_rate_hz);
  const long carry_steps = std::lround(params.carry_s * f.control_rate_hz);
  const double span_s = static_cast<double>(sortie_steps + carry_steps + 1) * dt;
  double clock_offset_s = params.clock_start_s;  // clock = offset + soak time
  bool jumped = false;
  for (long index = 0; (static_cast<double>(index) + 1.0) * span_s <= params.duration_s; ++index) {
    const double start_s = static_cast<double>(index) * span_s;
    const std::size_t slot = static_cast<std::size_t>(index) % params.cycle.size();
    const SoakSortie& sortie = params.cycle[slot];
    Pilot& pilot = pilots[slot];
    sim.reset(sortie.start_m, f.start_yaw_rad, 0.0);
    pilot.reset();
    monitor = fresh_monitor;
    record.index = index;
    record.slot = static_cast<int>(slot);
    record.start_s = start_s;
    record.armed = false;
    record.failsafes.fill(0);
    record.commands_valid = true;
    bool crash_noted = false;

    // The sortie, on its own time tau from 0 (sim and pilot) and on the node's clock.
    const double clock0_s = clock_offset_s + start_s;
    for (long k = 0; k <= sortie_steps; ++k) {
      const double tau = static_cast<double>(k) * dt;
      const double t = node.stepTime(clock0_s + tau);
      sim.stepTo(tau);
      MocapSample sample;
      while (sim.popMocap(tau, &sample)) {
        const double since_fault_s = sample.delivery_time_s - sortie.fault_start_s;
        const bool lost = sortie.fault == SortieFault::kPoseOutage && since_fault_s >= 0.0 &&
                          since_fault_s < sortie.fault_duration_s;
        if (!lost) node.pose(clock0_s + sample.delivery_time_s, sample, t);
      }
      const QuadrotorState& truth = sim.state();
      PilotOutput out = pilot.update(
          tau, observeVehicle(truth.position_m, truth.velocity_mps, truth.orientation));
      const double since_arm_press_s = tau - kPilotArmPressTimes_s[0];
      if (since_arm_press_s >= 0.0 && since_arm_press_s < sortie.arm_stick_s) {
        const double max_tilt_rad = sortie.pilot.max_tilt_rad;
        out.command.roll_rad += sortie.arm_roll_stick * max_tilt_rad;
        out.command.pitch_rad += sortie.arm_pitch_stick * max_tilt_rad;
      }
      const bool gamepad_lost =
          sortie.fault == SortieFault::kJoystickOutage && tau >= sortie.fault_start_s;
      if (out.new_sample && !gamepad_lost) node.gamepad(out, t);
      const SupervisedStep& step = node.step(t, &record);
      sim.setCommand(step.decision->command, tau);
      // The flight proper: the landing at the end leaves the set through its floor on purpose.
      if (out.phase == PilotPhase::kTakeoff || out.phase == PilotPhase::kFlying) {
        monitor.addTruth(tau, truth.position_m);
      }
      if (step.rectified && step.decision->mode == FlightMode::kArmed) {
        monitor.addRectifierStep(
            step.result->overridden, step.result->qp.status == QpStatus::kRelaxed,
            (step.result->u_hat_mps2 - step.result->u_mps2).norm(), node.expertise());
      }
      if (sim.crash().crashed && !crash_noted) {
        crash_noted = true;
        const CrashReport& c = sim.crash();
        char text[160];
        std::snprintf(text, sizeof(text), "%s at t = %.2f s, (%.2f, %.2f, %.2f) m, %.2f m/s",
                      crashReasonName(c.reason), c.time_s, c.position_m.x(), c.position_m.y(),
                      c.position_m.z(), c.speed_mps);
        crash_text.assign(text);  // into reserved storage: no allocation
        monitor.setCrash(crash_text);
      }
    }
    record.summary = monitor.summary();

    // Carried back: no pose, no gamepad; the node keeps stepping. Once, after the middle of the
    // soak, the clock jumps back.
    if (!jumped && params.clock_jump_back_s > 0.0 && start_s >= 0.5 * params.duration_s) {
      jumped = true;
      clock_offset_s -= params.clock_jump_back_s;
    }
    for (long k = 1; k <= carry_steps; ++k) {
      const double soak_s = start_s + static_cast<double>(sortie_steps + k) * dt;
      node.step(node.stepTime(clock_offset_s + soak_s), nullptr);
    }

    ++report.sorties;
    if (report.first_of_slot.size() == slot) report.first_of_slot.push_back(record);
    if (on_sortie) on_sortie(record, report);
  }
  return report;
}

}  // namespace cbf_teleop
