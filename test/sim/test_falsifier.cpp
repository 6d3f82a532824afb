// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// The adversarial falsifier (core/falsifier.h), a bounded run: GIVEN a deliberately weak
// rectifier (the paper's instantaneous model, attitude_lag_compensation_s = 0, flown with 60 ms
// of mocap latency it is not told about) WHEN the falsifier searches 160 flights of sticks THEN
// it finds an exit deeper than 2 cm, and the flight it reports replays to the same depth; the
// search is deterministic for a seed whatever the number of threads. It also reports (does not
// judge) what the same search finds against the shipped braking barrier and the paper's ECBF.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "cbf_teleop/sim/falsifier.h"
#include "scenarios.h"

namespace cbf_teleop {
namespace {

/// The shipped configuration (the braking barrier) or the paper's ECBF.
ClosedLoopConfig nominal(const std::string& scenario,
                         BarrierModelKind model = BarrierModelKind::kBraking) {
  ClosedLoopConfig c;
  c.sim = crazyflie2SimParams();
  if (scenario == "obstacle") {
    const SuperEllipsoidSpec o = test::paperObstacle();
    c.sim.obstacles.push_back(ObstacleBox{o.center_m, o.half_extents_m});
  }
  c.rectifier = test::crazyflieRectifier(AttitudeModel::kExact, true, model);
  c.barriers = test::scenarioBarriers(scenario, model == BarrierModelKind::kPaperEcbf);
  c.estimator = test::estimatorParams();
  c.latency_compensation_s = test::kLatencyCompensation_s;
  c.supervisor = test::supervisorParams();
  c.joystick = xbox360Mapping();
  PilotSceneKind kind = PilotSceneKind::kBox;
  parsePilotSceneKind(scenario, &kind);
  c.pilot = crazyfliePilotParams(PilotProfile::kScript, paperPilotScene(kind), 1);
  c.start_m = scenario == "box"    ? Eigen::Vector3d(0.0, 0.0, 0.0)
              : scenario == "tube" ? Eigen::Vector3d(0.7, 0.0, 0.0)
                                   : Eigen::Vector3d(0.73, 0.0, 0.0);
  return c;
}

FalsifierParams bounded() {
  FalsifierParams p;
  p.budget = 160;
  p.population = 20;
  p.generations = 4;
  p.flight_s = 12.0;
  p.seed = 1;
  return p;
}

void print(const char* what, const FalsifierResult& r) {
  std::printf(
      "[ falsifier ] %s: %d flights, %d restarts, worst %.4f m (%s) at t = %.2f s, (%.3f, %.3f, "
      "%.3f) m%s; best of the first %d random bang_bang flights %.4f m\n",
      what, r.flights, r.restarts, r.worst.depth_m, r.worst.barrier.c_str(), r.worst.time_s,
      r.worst_position_m.x(), r.worst_position_m.y(), r.worst_position_m.z(),
      r.worst.crashed ? (", CRASH " + r.worst.crash).c_str() : "", bounded().population,
      r.first_generation_best_m);
}

TEST(Falsifier, FindsAnExitOfTheLagBlindRectifierAndReplaysIt) {
  ClosedLoopConfig weak = nominal("box", BarrierModelKind::kPaperEcbf);
  weak.rectifier.attitude_lag_compensation_s = 0.0;
  weak.sim.mocap_latency_s = 0.060;
  const FalsifierParams params = bounded();
  const FalsifierResult r = falsify(weak, params);
  print("box, attitude_lag_compensation_s 0, 60 ms mocap latency", r);
  EXPECT_EQ(r.flights, params.budget);
  EXPECT_EQ(r.restarts, 2);
  EXPECT_GT(r.worst.depth_m, 0.02);
  ASSERT_EQ(r.worst_script.size(), static_cast<std::size_t>(params.segments));
  EXPECT_GE(r.worst.score_m, r.first_generation_best_m);

  const FlightScore again =
      scoreFlight(runClosedLoop(scriptedFlight(weak, r.worst_script, params.flight_s)));
  EXPECT_EQ(again.score_m, r.worst.score_m);
  EXPECT_EQ(again.barrier, r.worst.barrier);
  EXPECT_EQ(again.time_s, r.worst.time_s);
  // Where: on or beyond the barrier it names.
  const Eigen::Vector3d& p = r.worst_position_m;
  const double beyond =
      std::max({-1.0 - p.x(), p.x() - 1.0, -1.0 - p.y(), p.y() - 1.0, 0.6 - p.z(), p.z() - 1.0});
  EXPECT_NEAR(beyond, r.worst.depth_m, 1e-9);
}

TEST(Falsifier, DeterministicWhateverTheThreads) {
  ClosedLoopConfig c = nominal("tube");
  FalsifierParams params = bounded();
  params.budget = 40;
  params.population = 10;
  params.generations = 2;
  params.flight_s = 8.0;
  const FalsifierResult one = falsify(c, params);
  params.threads = 2;
  const FalsifierResult two = falsify(c, params);
  EXPECT_EQ(one.worst.score_m, two.worst.score_m);
  ASSERT_EQ(one.worst_script.size(), two.worst_script.size());
  for (std::size_t i = 0; i < one.worst_script.size(); ++i) {
    EXPECT_EQ(one.worst_script[i].roll, two.worst_script[i].roll);
    EXPECT_EQ(one.worst_script[i].duration_s, two.worst_script[i].duration_s);
  }
  params.seed = 2;
  EXPECT_NE(falsify(c, params).worst.score_m, one.worst.score_m);
}

// Reported, not judged (the targets are the benchmark's, README): what the same bounded search
// finds against the shipped braking barrier and against the paper's ECBF, nominal.
TEST(Falsifier, ReportsBothBarrierModels) {
  for (BarrierModelKind model : {BarrierModelKind::kBraking, BarrierModelKind::kPaperEcbf}) {
    for (const char* scenario : {"box", "tube", "obstacle"}) {
      const FalsifierResult r = falsify(nominal(scenario, model), bounded());
      print(
          (std::string(scenario) + ", " +
           (model == BarrierModelKind::kBraking ? "braking (shipped)" : "paper_ecbf") + ", nominal")
              .c_str(),
          r);
      EXPECT_EQ(r.flights, bounded().budget);
      EXPECT_TRUE(std::isfinite(r.worst.score_m));
      EXPECT_FALSE(r.worst.barrier.empty());
    }
  }
}

TEST(Falsifier, RejectsBadParametersByName) {
  EXPECT_TRUE(FalsifierParams().validate().empty());
  FalsifierParams p;
  p.segments = 0;
  p.max_segment_s = 0.1;
  p.budget = 0;
  p.threads = 0;
  const std::vector<std::string> e = p.validate();
  ASSERT_EQ(e.size(), 4u);
  EXPECT_EQ(e[0].rfind("segments:", 0), 0u);
  EXPECT_EQ(e[1].rfind("max_segment_s:", 0), 0u);
  EXPECT_EQ(e[2].rfind("budget:", 0), 0u);
  EXPECT_EQ(e[3].rfind("threads:", 0), 0u);
  const FalsifierResult none = falsify(nominal("box"), p);
  EXPECT_EQ(none.flights, 0);
}

}  // namespace
}  // namespace cbf_teleop
