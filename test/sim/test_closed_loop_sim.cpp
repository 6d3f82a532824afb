// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// GIVEN the full chain of flight day — scripted pilot → gamepad axes → joystick map →
// supervisor → rectifier → Crazyflie firmware-like attitude loop and nonlinear rigid body →
// mocap (100 Hz, 10 ms latency, 1 mm noise) → state estimator — in lock-step simulated time,
// WHEN every pilot profile flies each of the paper's three scenarios for 90 s (the rostests watch
// 60 s from arming, which comes after 1-7 s),
// THEN from the moment a constraint is first satisfied the true position never leaves the safe
// set by more than 2 cm, nothing crashes, and the expert is never overridden — with the shipped
// braking barrier model and with the paper's ECBF (which keeps the tube's hand-set speed limit).
// And the braking model holds where the paper's ECBF does not: against the bang_bang stick
// slammer, and with 30 ms of mocap latency configured as 20 ms on a vehicle 15 % heavier than
// configured.
// CBF_TELEOP_SEEDS="a,b,…" runs extra seeds (the reviewers' "pilots and seeds not in the
// repository"); the default seeds are fixed so the test is repeatable.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "cbf_teleop/sim/closed_loop.h"
#include "flight_day.h"

namespace cbf_teleop {
namespace {

ClosedLoopConfig flightDay(const std::string& scenario, PilotProfile profile, std::uint64_t seed,
                           BarrierModelKind model = BarrierModelKind::kBraking) {
  ClosedLoopConfig c = test::flightDayConfig(scenario, profile, seed, model);
  c.duration_s = 90.0;
  return c;
}

std::vector<std::uint64_t> seeds() {
  std::vector<std::uint64_t> out = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  if (const char* extra = std::getenv("CBF_TELEOP_SEEDS")) {
    std::stringstream list(extra);
    std::string item;
    while (std::getline(list, item, ',')) out.push_back(std::stoull(item));
  }
  return out;
}

const PilotProfile kProfiles[] = {PilotProfile::kWallPusher, PilotProfile::kNovice,
                                  PilotProfile::kCircler, PilotProfile::kRammer,
                                  PilotProfile::kExpert};

const char* modelName(BarrierModelKind model) { return toString(model); }

class ClosedLoopSim : public ::testing::TestWithParam<BarrierModelKind> {};

INSTANTIATE_TEST_SUITE_P(Models, ClosedLoopSim,
                         ::testing::Values(BarrierModelKind::kBraking,
                                           BarrierModelKind::kRobustBraking,
                                           BarrierModelKind::kPaperEcbf),
                         [](const ::testing::TestParamInfo<BarrierModelKind>& info) {
                           switch (info.param) {
                             case BarrierModelKind::kBraking:
                               return "Braking";
                             case BarrierModelKind::kRobustBraking:
                               return "RobustBraking";
                             default:
                               return "PaperEcbf";
                           }
                         });

TEST_P(ClosedLoopSim, EveryPilotStaysWithinTwoCentimetresWithoutCrashing) {
  for (const char* scenario : {"box", "tube", "obstacle"}) {
    for (PilotProfile profile : kProfiles) {
      for (std::uint64_t seed : seeds()) {
        const FlightSummary s = runClosedLoop(flightDay(scenario, profile, seed, GetParam()));
        const std::string what = std::string(modelName(GetParam())) + " " + scenario + " " +
                                 toString(profile) + " seed " + std::to_string(seed);
        std::printf(
            "[ closed loop ] %-8s %-11s seed %2llu: deepest %.4f m (%s), overridden "
            "%5.1f %%, relaxed %ld, airborne %.1f s\n",
            scenario, toString(profile), static_cast<unsigned long long>(seed),
            s.deepest_violation_m, s.deepest_barrier.c_str(), 100 * s.overriddenFraction(),
            s.relaxed_steps, s.airborne_s);
        EXPECT_LE(s.deepest_violation_m, 0.02) << what << "\n" << s.format();
        EXPECT_FALSE(s.crashed) << what << ": " << s.crash;
        EXPECT_GT(s.airborne_s, 70.0) << what << ": the pilot must actually fly";
        if (profile == PilotProfile::kExpert && GetParam() == BarrierModelKind::kRobustBraking) {
          // The robust margin and the lag's earlier braking touch the expert's path along the
          // tube's walls now and then: not yet never (doc/error_budget.md).
          EXPECT_LE(s.overriddenFraction(), 0.02) << what << "\n" << s.format();
        } else if (profile == PilotProfile::kExpert) {
          EXPECT_EQ(s.overridden_steps, 0) << what << "\n" << s.format();
        } else if (profile != PilotProfile::kNovice) {
          EXPECT_GT(s.overridden_steps, 0) << what
                                           << ": an adversary that was never stopped "
                                              "did not test anything";
        }
      }
    }
  }
}

/// The deepest exit [m] (a crash counts 1 m) over `seeds` flights of `duration_s`.
double deepestExit(const std::string& scenario, PilotProfile profile, BarrierModelKind model,
                   int num_seeds, double duration_s,
                   const std::function<void(ClosedLoopConfig*)>& perturb) {
  double deepest = 0.0;
  for (int seed = 1; seed <= num_seeds; ++seed) {
    ClosedLoopConfig c = flightDay(scenario, profile, static_cast<std::uint64_t>(seed), model);
    c.duration_s = duration_s;
    if (perturb) perturb(&c);
    const FlightSummary s = runClosedLoop(c);
    const double depth = s.crashed ? 1.0 : s.deepest_violation_m;
    std::printf("[ closed loop ] %-10s %-8s %-11s seed %d: deepest %.4f m (%s)%s\n",
                modelName(model), scenario.c_str(), toString(profile), seed, s.deepest_violation_m,
                s.deepest_barrier.c_str(), s.crashed ? " CRASHED" : "");
    deepest = std::max(deepest, depth);
  }
  return deepest;
}

TEST(ClosedLoopSimBraking, TheBangBangPilotStaysWithinTwoCentimetresWhereThePaperEcbfDoesNot) {
  // Measured (10 seeds x 60 s): braking 17.5 / 10.1 / 8.0 mm in box / tube / obstacle; the
  // paper's ECBF 5.2 / 23.8 / 14.1 cm.
  for (const char* scenario : {"box", "tube", "obstacle"}) {
    EXPECT_LE(deepestExit(scenario, PilotProfile::kBangBang, BarrierModelKind::kBraking, 10, 60.0,
                          nullptr),
              0.02)
        << scenario;
    EXPECT_GT(deepestExit(scenario, PilotProfile::kBangBang, BarrierModelKind::kPaperEcbf, 10, 60.0,
                          nullptr),
              0.02)
        << scenario << ": the paper's ECBF held, so this test shows nothing";
  }
}

TEST(ClosedLoopSimBraking, LatencyAndMassMismatchTheBrakingModelHoldsWhereThePaperEcbfDoesNot) {
  // 30 ms of mocap latency, configured as 20 ms; the vehicle 15 % heavier than the rectifier
  // believes. Measured (3 seeds x 60 s): braking <= 4.1 mm; the paper's ECBF crashes on top of
  // the obstacle (wall_pusher) and leaves it by 3 cm (rammer).
  const auto mismatch = [](ClosedLoopConfig* c) {
    c->sim.mocap_latency_s = 0.03;
    c->latency_compensation_s = 0.02;
    c->sim.mass_kg *= 1.15;
  };
  double braking = 0.0, paper = 0.0;
  for (const char* scenario : {"box", "tube", "obstacle"}) {
    for (PilotProfile profile : {PilotProfile::kWallPusher, PilotProfile::kRammer}) {
      braking = std::max(
          braking, deepestExit(scenario, profile, BarrierModelKind::kBraking, 3, 60.0, mismatch));
      paper = std::max(
          paper, deepestExit(scenario, profile, BarrierModelKind::kPaperEcbf, 3, 60.0, mismatch));
    }
  }
  EXPECT_LE(braking, 0.02);
  EXPECT_GT(paper, 0.02) << "the paper's ECBF held, so this test shows nothing";
}

TEST(ClosedLoopSimRobustBraking, AVehicleWithLessThrustPerWeightTakesOffWithoutCrashing) {
  // Mass x1.10 and every rotor x0.94 (14 % less thrust per weight than configured, inside the
  // safety envelope), pilots that climb out and push at the walls right after the take-off.
  // robust_braking learns the thrust scale while climbing and counts only on what it has learned
  // until it has converged. The braking model, whose floors count on the configured thrust,
  // crashes here (bang_bang, seed 1, in every scenario, just after the take-off).
  for (const char* scenario : {"box", "tube", "obstacle"}) {
    for (PilotProfile profile :
         {PilotProfile::kWallPusher, PilotProfile::kRammer, PilotProfile::kBangBang}) {
      for (std::uint64_t seed : {1, 2, 3}) {
        ClosedLoopConfig c = flightDay(scenario, profile, seed, BarrierModelKind::kRobustBraking);
        c.duration_s = 30.0;
        c.sim.mass_kg *= 1.10;
        c.sim.thrust_map.c2_n_per_pwm2 *= 0.94;
        c.sim.thrust_map.c1_n_per_pwm *= 0.94;
        c.sim.thrust_map.c0_n *= 0.94;
        const FlightSummary s = runClosedLoop(c);
        const std::string what =
            std::string(scenario) + " " + toString(profile) + " seed " + std::to_string(seed);
        std::printf(
            "[ closed loop ] weak vehicle %-8s %-11s seed %llu: deepest %.4f m (%s)%s, "
            "airborne %.1f s\n",
            scenario, toString(profile), static_cast<unsigned long long>(seed),
            s.deepest_violation_m, s.deepest_barrier.c_str(), s.crashed ? " CRASHED" : "",
            s.airborne_s);
        EXPECT_FALSE(s.crashed) << what << ": " << s.crash;
        EXPECT_LE(s.deepest_violation_m, 0.05) << what;
        EXPECT_GT(s.airborne_s, 20.0) << what << ": the pilot must actually fly";
      }
    }
  }
}

/// A flight whose poses stop for good at outage_start_s (the mocap loses the vehicle), as the
/// vehicle lands on the model: whether it came down, how fast it touched the floor, how far it
/// left the set while landing.
struct PoseLossLanding {
  bool landed = false;         ///< At rest on the floor, motors off, DISARMED.
  double touchdown_mps = 0.0;  ///< −v_z at the last control step before it rested [m/s].
  double height_m = 0.0;       ///< The true height when the poses stopped [m].
  bool crashed = false;
  std::string crash;
};

PoseLossLanding landWithoutPoses(ClosedLoopConfig c, double outage_start_s) {
  c.sim.mocap_outages.push_back(MocapOutage{outage_start_s, 600.0});
  c.duration_s = outage_start_s + 20.0;
  PoseLossLanding out;
  bool airborne = false, height_taken = false;
  double last_vz = 0.0;
  FlightMode mode = FlightMode::kDisarmed;
  const FlightSummary s = runClosedLoop(c, [&](const ClosedLoopStep& step) {
    const QuadrotorState& truth = *step.truth;
    mode = step.decision->mode;
    if (step.t_s < outage_start_s) return;
    if (!height_taken) {
      out.height_m = truth.position_m.z();
      height_taken = true;
    }
    if (!truth.on_floor && !truth.crashed) {
      airborne = true;
      last_vz = truth.velocity_mps.z();
    } else if (airborne) {
      out.touchdown_mps = std::max(out.touchdown_mps, -last_vz);
      airborne = false;
    }
    out.landed = truth.on_floor && !truth.motors_running;
  });
  out.landed = out.landed && mode == FlightMode::kDisarmed;
  out.crashed = s.crashed;
  out.crash = s.crash;
  return out;
}

TEST(ClosedLoopSimPoseLoss, ThePoseLostLandingTouchesDownGentlyWithTheThrustMapFifteenPercentOff) {
  // GIVEN every pilot in every scenario, the vehicle's thrust 0.85, 1 or 1.15 times what the
  // rectifier's thrust map says, WHEN the poses stop for good at the flight's highest point
  // (found by flying it without the outage first), at its highest point once the vehicle has
  // flown learning_time_constant_s (the learned vehicle is the observer's average from then on),
  // or 0.5 s after the lift-off, THEN with a learned vehicle the node lands on the model: at
  // rest on the floor, DISARMED, touching down at no more than 0.5 m/s, without a crash. The
  // losses in the first seconds after the lift-off are measured and printed (doc/pose_path.md):
  // the observer has not forgotten the ground yet, and those landings are not bounded.
  const double kFlight_s = 60.0;
  const double learned_after_s = test::supervisorParams().learning_time_constant_s;
  for (const char* scenario : {"box", "tube", "obstacle"}) {
    for (PilotProfile profile : kProfiles) {
      for (double thrust_scale : {1.0, 0.85, 1.15}) {
        ClosedLoopConfig c = flightDay(scenario, profile, 1);
        c.sim.thrust_map.c2_n_per_pwm2 *= thrust_scale;
        c.sim.thrust_map.c1_n_per_pwm *= thrust_scale;
        c.sim.thrust_map.c0_n *= thrust_scale;
        c.duration_s = kFlight_s;
        double highest_m = -1.0, highest_s = 0.0, learned_m = -1.0, learned_s = 0.0;
        double lift_off_s = -1.0;
        runClosedLoop(c, [&](const ClosedLoopStep& step) {
          const double z = step.truth->position_m.z();
          if (lift_off_s < 0.0 && !step.truth->on_floor) lift_off_s = step.t_s;
          if (step.decision->mode != FlightMode::kArmed) return;
          if (z > highest_m) {
            highest_m = z;
            highest_s = step.t_s;
          }
          if (lift_off_s >= 0.0 && step.t_s >= lift_off_s + learned_after_s && z > learned_m) {
            learned_m = z;
            learned_s = step.t_s;
          }
        });
        ASSERT_GE(lift_off_s, 0.0) << scenario << " " << toString(profile);
        ASSERT_GE(learned_m, 0.0) << scenario << " " << toString(profile);
        for (const auto& moment : {std::make_pair("highest point", highest_s),
                                   std::make_pair("highest learned", learned_s),
                                   std::make_pair("after lift-off", lift_off_s + 0.5)}) {
          const PoseLossLanding l = landWithoutPoses(c, moment.second);
          const std::string what = std::string(scenario) + " " + toString(profile) + " thrust x" +
                                   std::to_string(thrust_scale) + " " + moment.first;
          std::printf(
              "[ pose loss ] %-8s %-11s thrust x%.2f %-15s at %5.2f s (%4.1f s after the "
              "lift-off) from %.2f m: touchdown %.2f m/s, %s%s%s\n",
              scenario, toString(profile), thrust_scale, moment.first, moment.second,
              moment.second - lift_off_s, l.height_m, l.touchdown_mps,
              l.landed ? "landed" : "not landed", l.crashed ? ", " : "", l.crash.c_str());
          if (moment.second < lift_off_s + learned_after_s) continue;
          EXPECT_TRUE(l.landed) << what;
          EXPECT_FALSE(l.crashed) << what << ": " << l.crash;
          EXPECT_LE(l.touchdown_mps, 0.5) << what;
          EXPECT_GT(l.touchdown_mps, 0.0) << what << ": it never came down";
        }
      }
    }
  }
}

}  // namespace
}  // namespace cbf_teleop
