// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// The envelope run (sim/envelope.h) and its table (sim/envelope_report.h), CI-sized: GIVEN the
// three scenarios and every pilot WHEN 100 nominal flights fly THEN every command is finite and
// nothing crashes; perturbed flights are the same whatever the threads and each can be flown again
// alone; the table's edges are where the failures are. The ≥ 10,000-flight run is
// scripts/envelope.sh (doc/adversaries.md).
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "cbf_teleop/sim/envelope.h"
#include "cbf_teleop/sim/envelope_report.h"
#include "flight_day.h"

namespace cbf_teleop {
namespace {

EnvelopeSpec spec(int flights, bool perturb) {
  EnvelopeSpec s;
  for (const char* name : {"box", "tube", "obstacle"}) {
    EnvelopeScenario sc;
    sc.name = name;
    sc.nominal = test::flightDayConfig(name, PilotProfile::kExpert, 1);  // As shipped.
    for (PilotProfile p :
         {PilotProfile::kWallPusher, PilotProfile::kNovice, PilotProfile::kCircler,
          PilotProfile::kRammer, PilotProfile::kExpert, PilotProfile::kTrimmingExpert,
          PilotProfile::kBangBang, PilotProfile::kYawingSlammer}) {
      sc.pilots.push_back(EnvelopePilot{toString(p), p, {}, {}});
    }
    sc.pilots.push_back(
        EnvelopePilot{"script", PilotProfile::kScript, bangBangScript(9, 20.0), {}});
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
  int pilots_seen[3][9] = {};
  for (const EnvelopeFlight& f : flights) {
    const std::string what =
        s.scenarios[f.scenario].name + " " + s.scenarios[f.scenario].pilots[f.pilot].name;
    EXPECT_TRUE(f.finite_commands) << what;
    EXPECT_FALSE(f.score.crashed) << what << ": " << f.score.crash;
    EXPECT_GT(f.airborne_s, 12.0) << what;
    EXPECT_GT(f.steps, 1000) << what;
    EXPECT_TRUE(f.inside_target) << what;
    long binned = 0;
    for (const OverrideBin& b : f.overrides_by_distance) binned += b.steps;
    EXPECT_EQ(binned, f.steps) << what;
    EXPECT_LE(f.significant_overrides, f.overridden_steps) << what;
    ++pilots_seen[f.scenario][f.pilot];
  }
  for (int sc = 0; sc < 3; ++sc) {
    for (int p = 0; p < 9; ++p) EXPECT_GT(pilots_seen[sc][p], 0) << sc << " " << p;
  }
  const std::string table = formatEnvelopeTable(s, flights);
  std::printf("%s", table.c_str());
  EXPECT_NE(table.find("pilot bang_bang"), std::string::npos);
  // The override curve: a row for the experts, none for the adversaries.
  const std::size_t curve = table.find("against the distance to the nearest wall");
  ASSERT_NE(curve, std::string::npos);
  EXPECT_NE(table.find("\nexpert ", curve), std::string::npos);
  EXPECT_NE(table.find("\ntrimming_expert ", curve), std::string::npos);
  EXPECT_EQ(table.find("\nbang_bang ", curve), std::string::npos);
  EXPECT_EQ(table.find("\nyawing_slammer ", curve), std::string::npos);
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

// GIVEN hand-made one-axis flights THEN the edge along an axis is the smallest magnitude of a
// failed flight of that axis, for the adversaries and the other pilots apart.
TEST(Envelope, EdgesAreTheFirstOneAxisFailure) {
  const std::vector<EnvelopeAxis> axes = safetyEnvelopeAxes();
  EXPECT_EQ(std::string(axes[0].name), "mocap latency");
  EXPECT_EQ(std::string(axes[10].name), "wind");
  auto flight = [](int axis, double latency_s, double wind_mps2, double depth_m, bool adversary) {
    EnvelopeFlight f;
    f.single_axis = axis;
    f.adversary = adversary;
    f.perturbation.mocap_latency_s = latency_s;
    f.perturbation.wind_mps2 = Eigen::Vector2d(wind_mps2, 0.0);
    f.score.depth_m = depth_m;
    return f;
  };
  const std::vector<EnvelopeFlight> flights = {
      flight(0, 0.005, 0.0, 0.001, false), flight(0, 0.025, 0.0, 0.019, false),
      flight(0, 0.045, 0.0, 0.05, false),  flight(0, 0.035, 0.0, 0.03, false),
      flight(0, 0.015, 0.0, 0.2, true),    flight(10, 0.010, 0.45, 0.2, false),
      flight(-1, 0.001, 0.0, 0.5, false),  // Every axis drawn: not an edge's.
  };
  const EnvelopeEdge latency = envelopeEdge(flights, axes, 0, false, 0.02);
  EXPECT_TRUE(latency.failed);
  EXPECT_NEAR(latency.first_failure, 35.0, 1e-9);
  EXPECT_EQ(latency.flights, 4);
  EXPECT_EQ(latency.failures, 2);
  EXPECT_NEAR(latency.largest_flown, 45.0, 1e-9);
  const EnvelopeEdge adversary = envelopeEdge(flights, axes, 0, true, 0.02);
  EXPECT_EQ(adversary.flights, 1);
  EXPECT_NEAR(adversary.first_failure, 15.0, 1e-9);
  const EnvelopeEdge wind = envelopeEdge(flights, axes, 10, false, 0.02);
  EXPECT_EQ(wind.flights, 1);
  EXPECT_NEAR(wind.first_failure, 0.45, 1e-9);
  const EnvelopeEdge noise = envelopeEdge(flights, axes, 11, false, 0.02);
  EXPECT_EQ(noise.flights, 0);
  EXPECT_FALSE(noise.failed);
  const std::string table = formatEnvelopeTable(spec(1, false), flights);
  EXPECT_NE(table.find("first failure at 35 ms (2/4 failed)"), std::string::npos) << table;
}

// GIVEN half of the flights one axis at a time THEN those perturb only their axis, the
// axes in turn, and the others draw every axis.
TEST(Envelope, OneAxisFlightsPerturbOnlyTheirAxis) {
  EnvelopeSpec s = spec(2 * 12 * 3 * 9, true);  // 3 scenarios x 9 pilots per axis.
  s.single_axis_fraction = 0.5;
  const std::vector<EnvelopeAxis> axes = safetyEnvelopeAxes();
  std::vector<int> per_axis(axes.size(), 0);
  for (int i = 0; i < s.flights; ++i) {
    Perturbation p;
    int axis = -2;
    envelopeFlightConfig(s, i, &p, &axis);
    if (i < s.flights / 2) {
      ASSERT_GE(axis, 0) << i;
      ++per_axis[axis];
      for (std::size_t a = 0; a < axes.size(); ++a) {
        if (static_cast<int>(a) == axis) continue;
        EXPECT_EQ(axes[a].magnitude(p), axes[a].magnitude(Perturbation())) << i << " " << a;
      }
    } else {
      EXPECT_EQ(axis, -1) << i;
    }
  }
  for (int n : per_axis) EXPECT_EQ(n, s.flights / 2 / static_cast<int>(axes.size()));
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
