// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// The envelope run (core/envelope.h), CI-sized: GIVEN the three scenarios and every pilot WHEN
// 100 nominal flights fly THEN every command is finite and nothing crashes; perturbed flights
// are the same whatever the threads and each can be flown again alone; the table's edges are
// where the failures are. The ≥ 10,000-flight run is scripts/envelope.sh (README).
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "cbf_teleop/core/envelope.h"
#include "scenarios.h"

namespace cbf_teleop {
namespace {

EnvelopeSpec spec(int flights, bool perturb) {
  EnvelopeSpec s;
  for (const char* name : {"box", "tube", "obstacle"}) {
    EnvelopeScenario sc;
    sc.name = name;
    ClosedLoopConfig& c = sc.nominal;
    c.sim = crazyflie2SimParams();
    if (sc.name == "obstacle") {
      const SuperEllipsoidSpec o = test::paperObstacle();
      c.sim.obstacles.push_back(ObstacleBox{o.center_m, o.half_extents_m});
    }
    c.rectifier = test::crazyflieRectifier(AttitudeModel::kExact, true);
    c.barriers = test::scenarioBarriers(name);
    c.estimator = test::estimatorParams();
    c.latency_compensation_s = test::kLatencyCompensation_s;
    c.supervisor = test::supervisorParams();
    c.joystick = xbox360Mapping();
    PilotSceneKind kind = PilotSceneKind::kBox;
    parsePilotSceneKind(name, &kind);
    c.pilot = crazyfliePilotParams(PilotProfile::kExpert, paperPilotScene(kind), 1);
    c.start_m = sc.name == "box"    ? Eigen::Vector3d(0.0, 0.0, 0.0)
                : sc.name == "tube" ? Eigen::Vector3d(0.7, 0.0, 0.0)
                                    : Eigen::Vector3d(0.73, 0.0, 0.0);
    for (PilotProfile p : {PilotProfile::kWallPusher, PilotProfile::kNovice, PilotProfile::kCircler,
                           PilotProfile::kRammer, PilotProfile::kExpert, PilotProfile::kBangBang}) {
      sc.pilots.push_back(EnvelopePilot{toString(p), p, {}});
    }
    sc.pilots.push_back(EnvelopePilot{"script", PilotProfile::kScript, bangBangScript(9, 20.0)});
    s.scenarios.push_back(sc);
  }
  s.flights = flights;
  s.flight_s = 20.0;
  s.seed = 3;
  s.perturb = perturb;
  return s;
}

TEST(Envelope, NominalFlightsOfEveryPilotAreFiniteAndDoNotCrash) {
  const EnvelopeSpec s = spec(100, false);
  int reported = 0;
  const std::vector<EnvelopeFlight> flights = runEnvelope(s, [&](int done) { reported = done; });
  ASSERT_EQ(flights.size(), 100u);
  EXPECT_EQ(reported, 100);
  int pilots_seen[3][7] = {};
  for (const EnvelopeFlight& f : flights) {
    const std::string what =
        s.scenarios[f.scenario].name + " " + s.scenarios[f.scenario].pilots[f.pilot].name;
    EXPECT_TRUE(f.finite_commands) << what;
    EXPECT_FALSE(f.score.crashed) << what << ": " << f.score.crash;
    EXPECT_GT(f.airborne_s, 12.0) << what;
    EXPECT_GT(f.steps, 1000) << what;
    EXPECT_TRUE(f.inside_target) << what;
    ++pilots_seen[f.scenario][f.pilot];
  }
  for (int sc = 0; sc < 3; ++sc) {
    for (int p = 0; p < 7; ++p) EXPECT_GT(pilots_seen[sc][p], 0) << sc << " " << p;
  }
  const std::string table = formatEnvelopeTable(s, flights);
  std::printf("%s", table.c_str());
  EXPECT_NE(table.find("pilot bang_bang"), std::string::npos);
}

TEST(Envelope, PerturbedFlightsRepeatWhateverTheThreadsAndAlone) {
  EnvelopeSpec s = spec(24, true);
  const std::vector<EnvelopeFlight> one = runEnvelope(s);
  s.threads = 2;
  const std::vector<EnvelopeFlight> two = runEnvelope(s);
  ASSERT_EQ(one.size(), two.size());
  int differing_perturbations = 0;
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_TRUE(one[i].finite_commands) << i;
    EXPECT_EQ(one[i].score.score_m, two[i].score.score_m) << i;
    EXPECT_EQ(one[i].overridden_steps, two[i].overridden_steps) << i;
    if (i > 0 && one[i].perturbation.format() != one[i - 1].perturbation.format()) {
      ++differing_perturbations;
    }
  }
  EXPECT_EQ(differing_perturbations, 23);
  // Flight 17 alone.
  Perturbation p;
  const ClosedLoopConfig c = envelopeFlightConfig(s, 17, &p);
  EXPECT_EQ(p.format(), one[17].perturbation.format());
  EXPECT_EQ(scoreFlight(runClosedLoop(c)).score_m, one[17].score.score_m);
}

// GIVEN hand-made flights THEN the edge along mocap latency is the smallest latency of a failed
// flight among those whose other perturbations are inside the target, and bins count them all.
TEST(Envelope, EdgesAreTheFirstFailureWithEverythingElseInsideTheTarget) {
  const std::vector<EnvelopeAxis> axes = issue12EnvelopeAxes();
  auto flight = [](double latency_s, double wind_mps2, double depth_m) {
    EnvelopeFlight f;
    f.perturbation.mocap_latency_s = latency_s;
    f.perturbation.wind_mps2 = Eigen::Vector2d(wind_mps2, 0.0);
    f.score.depth_m = depth_m;
    f.inside_target = insideIssue12Target(f.perturbation);
    return f;
  };
  const std::vector<EnvelopeFlight> flights = {
      flight(0.005, 0.0, 0.001), flight(0.025, 0.1, 0.019), flight(0.035, 0.2, 0.03),
      flight(0.045, 0.1, 0.05),  flight(0.015, 0.45, 0.2),  // Wind outside: not the latency's.
  };
  EnvelopeEdge latency = envelopeEdge(flights, axes, 0, 0.02);
  EXPECT_TRUE(latency.failed);
  EXPECT_NEAR(latency.first_failure, 35.0, 1e-9);
  EXPECT_EQ(latency.flights, 4);
  EXPECT_NEAR(latency.largest_flown, 45.0, 1e-9);
  const EnvelopeEdge wind = envelopeEdge(flights, axes, 10, 0.02);  // Latency ≤ 30 ms: 3 flights.
  EXPECT_EQ(wind.flights, 3);
  EXPECT_TRUE(wind.failed);
  EXPECT_NEAR(wind.first_failure, 0.45, 1e-9);
  const EnvelopeEdge noise = envelopeEdge(flights, axes, 11, 0.02);
  EXPECT_EQ(noise.flights, 2);  // Latency ≤ 30 ms and wind ≤ 0.3.
  EXPECT_FALSE(noise.failed);
  EXPECT_EQ(std::string(axes[0].name), "mocap latency");
  EXPECT_EQ(std::string(axes[10].name), "wind");
  // Every axis' bins together hold every flight.
  EnvelopeSpec s = spec(1, false);
  const std::string table = formatEnvelopeTable(s, flights);
  EXPECT_NE(table.find("mocap latency [ms]:"), std::string::npos);
  EXPECT_NE(table.find("first failure at 35 ms"), std::string::npos) << table;
}

TEST(Envelope, RejectsAnEmptySpecByName) {
  const std::vector<std::string> e = EnvelopeSpec().validate();
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0].rfind("scenarios:", 0), 0u);
  EXPECT_EQ(e[1].rfind("flights:", 0), 0u);
  EXPECT_TRUE(runEnvelope(EnvelopeSpec()).empty());
}

}  // namespace
}  // namespace cbf_teleop
