// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/sim/closed_loop.h"

#include <cmath>
#include <cstdio>

namespace cbf_teleop {

FlightSummary runClosedLoop(const ClosedLoopConfig& config,
                            const std::function<void(const ClosedLoopStep&)>& on_step) {
  QuadrotorSim sim(config.sim);
  SupervisedRectifier supervised(config.rectifier, config.barriers, config.estimator,
                                 config.supervisor, config.latency_compensation_s);
  Pilot pilot(config.pilot);
  FlightMonitor monitor(config.barriers);

  sim.reset(config.start_m, config.start_yaw_rad, 0.0);
  const int num_axes = config.joystick.requiredAxes();
  const int num_buttons = config.joystick.requiredButtons();
  std::vector<float> axes(num_axes, 0.0f);
  std::vector<std::int32_t> buttons(num_buttons, 0);

  const double dt = 1.0 / config.control_rate_hz;
  const long steps = std::lround(config.duration_s * config.control_rate_hz);
  // Commands on their way over the radio, oldest first (a ring: no allocation in the loop).
  struct InFlight {
    double arrival_s;
    CrazyflieCommand command;
  };
  std::vector<InFlight> radio(
      static_cast<std::size_t>(std::ceil(config.radio_latency_s * config.control_rate_hz)) + 2);
  std::size_t radio_head = 0, radio_count = 0;
  bool failsafe_landing = false;  // from a failsafe descent to the next arming
  for (long k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    while (radio_count > 0 && radio[radio_head].arrival_s <= t + 1e-9) {
      sim.setCommand(radio[radio_head].command, radio[radio_head].arrival_s);
      radio_head = (radio_head + 1) % radio.size();
      --radio_count;
    }
    sim.stepTo(t);
    MocapSample sample;
    while (sim.popMocap(t, &sample)) {
      supervised.addPose(sample.delivery_time_s, sample.position_m, sample.orientation, t);
    }

    const QuadrotorState& truth = sim.state();
    const PilotOutput out =
        pilot.update(t, observeVehicle(truth.position_m, truth.velocity_mps, truth.orientation));
    if (out.new_sample) {
      // Through the gamepad's axes, as rectifier_node sees a `joy` message.
      const bool disarm = out.disarm || t >= config.disarm_at_s;
      encodeJoystick(config.joystick, out.command, out.arm, disarm, out.emergency, axes.data(),
                     num_axes, buttons.data(), num_buttons);
      supervised.receiveJoystick(
          mapJoystick(config.joystick, axes.data(), num_axes, buttons.data(), num_buttons), t);
    }

    const SupervisedStep& step = supervised.step(t);
    const SupervisorDecision& decision = *step.decision;
    if (config.radio_latency_s > 0.0 && radio_count < radio.size()) {
      radio[(radio_head + radio_count) % radio.size()] = {t + config.radio_latency_s,
                                                          decision.command};
      ++radio_count;
    } else {
      sim.setCommand(decision.command, t);
    }

    // A failsafe descent lands the vehicle on purpose, through the set's floor: from its start
    // until the next arming the floors are not judged (FlightMonitor::addTruth()).
    if (decision.mode == FlightMode::kArmed) {
      failsafe_landing = false;
    } else if (decision.mode == FlightMode::kFailsafe &&
               decision.phase == FailsafePhase::kDescent) {
      failsafe_landing = true;
    }
    monitor.addTruth(t, truth.position_m, failsafe_landing);
    if (step.rectified && decision.mode == FlightMode::kArmed) {
      monitor.addRectifierStep(
          step.result->overridden, step.result->qp.status == QpStatus::kRelaxed,
          (step.result->u_hat_mps2 - step.result->u_mps2).norm(), supervised.expertise().value());
    }
    if (sim.crash().crashed) {
      const CrashReport& c = sim.crash();
      char text[160];
      std::snprintf(text, sizeof(text), "%s at t = %.2f s, (%.2f, %.2f, %.2f) m, %.2f m/s",
                    crashReasonName(c.reason), c.time_s, c.position_m.x(), c.position_m.y(),
                    c.position_m.z(), c.speed_mps);
      monitor.setCrash(text);
    }
    if (on_step) {
      ClosedLoopStep s;
      s.t_s = t;
      s.truth = &truth;
      s.pilot = &out;
      s.decision = &decision;
      s.result = step.result;
      s.estimate = &step.state;
      s.supervised = &step;
      on_step(s);
    }
  }
  return monitor.summary();
}

}  // namespace cbf_teleop
