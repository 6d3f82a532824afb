// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// The adversarial falsifier (core/falsifier.h), a bounded run: GIVEN a deliberately weak
// rectifier (the paper's instantaneous model, attitude_lag_compensation_s = 0, flown with 60 ms
// of mocap latency it is not told about) WHEN the falsifier searches 160 flights of sticks THEN
// it finds an exit deeper than 2 cm, and the flight it reports replays to the same depth; the
// search is deterministic for a seed whatever the number of threads. It also reports (does not
// judge) what the same search finds against the shipped braking barrier and the paper's ECBF.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "cbf_teleop/sim/falsifier.h"
#include "flight_day.h"

namespace cbf_teleop {
namespace {

/// The shipped configuration (the braking barrier) or the paper's ECBF.
ClosedLoopConfig nominal(const std::string& scenario,
                         BarrierModelKind model = BarrierModelKind::kBraking) {
  return test::flightDayConfig(scenario, PilotProfile::kScript, 1, model);
}

/// `budget` flights of `flight_s` each, `population` a generation for `generations`, seed 1.
FalsifierParams search(int budget, int population, int generations, double flight_s) {
  FalsifierParams p;
  p.budget = budget;
  p.population = population;
  p.generations = generations;
  p.flight_s = flight_s;
  p.seed = 1;
  return p;
}

/// The search whose findings the tests report.
FalsifierParams bounded() { return search(160, 20, 4, 12.0); }

/// A few short flights: for what a search does, not for what it finds.
FalsifierParams quick() { return search(40, 10, 2, 8.0); }

/// The search's worst attack, flown again on `c`, scores and ends as the search said.
void expectReplays(const ClosedLoopConfig& c, const FalsifierResult& r, double flight_s) {
  const FlightScore again = scoreFlight(runClosedLoop(attackFlight(c, r.worst_attack, flight_s)));
  EXPECT_EQ(again.score_m, r.worst.score_m);
  EXPECT_EQ(again.crashed, r.worst.crashed);
  EXPECT_EQ(again.crash, r.worst.crash);
  EXPECT_EQ(again.barrier, r.worst.barrier);
  EXPECT_EQ(again.time_s, r.worst.time_s);
}

void print(const char* what, const FalsifierResult& r) {
  std::printf(
      "[ falsifier ] %s: %d flights, %d restarts, worst %.4f m (%s) at t = %.2f s, (%.3f, %.3f, "
      "%.3f) m%s; the first %d random bang_bang flights: %s\n",
      what, r.flights, r.restarts, r.worst.depth_m, r.worst.barrier.c_str(), r.worst.time_s,
      r.worst_position_m.x(), r.worst_position_m.y(), r.worst_position_m.z(),
      r.worst.crashed ? (", CRASH " + r.worst.crash).c_str() : "", bounded().population,
      formatFlightScore(r.first_generation_worst).c_str());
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
  ASSERT_EQ(r.worst_attack.script.size(), static_cast<std::size_t>(params.segments));
  EXPECT_FALSE(worseFlight(r.first_generation_worst, r.worst));

  expectReplays(weak, r, params.flight_s);
  // Where: on or beyond the barrier it names.
  const Eigen::Vector3d& p = r.worst_position_m;
  const double beyond =
      std::max({-1.0 - p.x(), p.x() - 1.0, -1.0 - p.y(), p.y() - 1.0, 0.6 - p.z(), p.z() - 1.0});
  EXPECT_NEAR(beyond, r.worst.depth_m, 1e-9);
}

TEST(Falsifier, DeterministicWhateverTheThreads) {
  ClosedLoopConfig c = nominal("tube");
  FalsifierParams params = quick();
  const FalsifierResult one = falsify(c, params);
  params.threads = 2;
  const FalsifierResult two = falsify(c, params);
  EXPECT_EQ(one.worst.score_m, two.worst.score_m);
  ASSERT_EQ(one.worst_attack.script.size(), two.worst_attack.script.size());
  for (std::size_t i = 0; i < one.worst_attack.script.size(); ++i) {
    EXPECT_EQ(one.worst_attack.script[i].roll, two.worst_attack.script[i].roll);
    EXPECT_EQ(one.worst_attack.script[i].duration_s, two.worst_attack.script[i].duration_s);
  }
  ASSERT_EQ(one.worst_attack.outages.size(), two.worst_attack.outages.size());
  for (std::size_t i = 0; i < one.worst_attack.outages.size(); ++i) {
    EXPECT_EQ(one.worst_attack.outages[i].start_s, two.worst_attack.outages[i].start_s);
    EXPECT_EQ(one.worst_attack.outages[i].duration_s, two.worst_attack.outages[i].duration_s);
  }
  params.seed = 2;
  EXPECT_NE(falsify(c, params).worst.score_m, one.worst.score_m);
}

// The outages are part of the attack: GIVEN a search with up to three of 0.1–0.3 s THEN the worst
// flight's outages lie in the flight and in that range, and the flight replays with them.
TEST(Falsifier, SearchesMocapOutagesAndReplaysThem) {
  ClosedLoopConfig c = nominal("obstacle");
  FalsifierParams params = quick();
  params.outages = 3;
  params.max_outage_s = 0.3;
  const FalsifierResult r = falsify(c, params);
  print("obstacle, three outages of 0.1-0.3 s", r);
  EXPECT_LE(r.worst_attack.outages.size(), 3u);
  for (const MocapOutage& o : r.worst_attack.outages) {
    EXPECT_GE(o.start_s, kPilotFlightStart_s);
    EXPECT_LE(o.start_s, kPilotFlightStart_s + params.flight_s);
    EXPECT_GE(o.duration_s, params.min_outage_s);
    EXPECT_LE(o.duration_s, params.max_outage_s);
  }
  expectReplays(c, r, params.flight_s);
  params.max_outage_s = 9.0;  // Longer than the flight.
  EXPECT_EQ(params.validate().size(), 1u);
}

// Reported, not judged (the targets are the envelope's, doc/adversaries.md): what the same bounded
// search finds against the shipped braking barrier and against the paper's ECBF, nominal.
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

FlightSummary summaryOf(double min_h_m, const std::string& crash) {
  FlightSummary s;
  BarrierRecord r;
  r.name = "box/x_max";
  r.engaged = true;
  r.min_h_m = min_h_m;
  r.min_h_time_s = 7.0;
  s.barriers.push_back(r);
  s.crashed = !crash.empty();
  s.crash = crash;
  return s;
}

TEST(Falsifier, RanksACrashAboveEveryExitAndSaysSoFirst) {
  const FlightScore crash = scoreFlight(summaryOf(0.0819, "floor impact too fast at t = 7.2 s"));
  const FlightScore deep = scoreFlight(summaryOf(-1.5, ""));
  const FlightScore shallow = scoreFlight(summaryOf(-0.01, ""));
  // The crash's score is the barrier's alone: 8.19 cm inside.
  EXPECT_DOUBLE_EQ(crash.score_m, -0.0819);
  EXPECT_EQ(crash.depth_m, 0.0);
  EXPECT_TRUE(worseFlight(crash, deep));  // However deep the exit without a crash.
  EXPECT_FALSE(worseFlight(deep, crash));
  EXPECT_TRUE(worseFlight(deep, shallow));
  EXPECT_FALSE(worseFlight(crash, crash));
  EXPECT_EQ(
      formatFlightScore(crash).rfind("CRASH: floor impact too fast at t = 7.2 s; deepest 8.19 cm "
                                     "inside box/x_max",
                                     0),
      0u);
  EXPECT_EQ(formatFlightScore(deep), "150.00 cm outside box/x_max at t = 7.00 s; no crash");
  EXPECT_EQ(formatFlightScore(FlightScore()), "no barrier satisfied; no crash");
}

// A wall inside the box that the rectifier is not told about: flights that push +x hit it, well
// inside the box's barrier. The summary, every restart and the replay must all call it a crash.
TEST(Falsifier, ACrashInsideTheSetIsTheWorstFlightOfTheSummaryAndOfEveryRestart) {
  ClosedLoopConfig c = nominal("box");
  c.sim.obstacles.push_back(
      ObstacleBox{Eigen::Vector3d(0.55, 0.0, 1.0), Eigen::Vector3d(0.05, 2.0, 1.0)});
  FalsifierParams params = bounded();
  params.outages = 0;  // The crash is the wall's, not the pose-lost failsafe's.
  const FalsifierResult r = falsify(c, params);
  print("box with a wall at x = 0.5 m the rectifier does not know", r);
  EXPECT_TRUE(r.worst_attack.outages.empty());
  ASSERT_TRUE(r.worst.crashed);
  EXPECT_NE(r.worst.crash.find("obstacle"), std::string::npos) << r.worst.crash;
  EXPECT_EQ(formatFlightScore(r.worst).rfind("CRASH: ", 0), 0u);
  ASSERT_EQ(r.restart_worst.size(), static_cast<std::size_t>(r.restarts));
  bool worst_is_a_restart = false;
  for (const FlightScore& s : r.restart_worst) {
    EXPECT_TRUE(s.crashed);
    EXPECT_FALSE(worseFlight(s, r.worst));
    worst_is_a_restart |= s.score_m == r.worst.score_m && s.crash == r.worst.crash;
  }
  EXPECT_TRUE(worst_is_a_restart);
  const FlightSummary again = runClosedLoop(attackFlight(c, r.worst_attack, params.flight_s));
  EXPECT_TRUE(again.crashed);
  EXPECT_EQ(again.crash, r.worst.crash);
  // The score is the barriers' alone, the crash adds nothing to it.
  double deepest = -1e9;
  for (const BarrierRecord& b : again.barriers) {
    if (b.engaged) deepest = std::max(deepest, -b.min_h_m);
  }
  EXPECT_EQ(r.worst.score_m, deepest);
  EXPECT_LT(r.worst.score_m, 0.1);
}

// GIVEN the wall-relative search THEN the worst attack is flown as a wall script and replays to
// the same score; its first generation's yawing members push full into the wall.
TEST(Falsifier, SearchesSlidesAlongTheNearestWallAndReplaysThem) {
  ClosedLoopConfig c = nominal("box");
  FalsifierParams params = quick();
  params.wall_relative = true;
  const FalsifierResult r = falsify(c, params);
  print("box, wall-relative sticks", r);
  EXPECT_TRUE(r.worst_attack.wall_relative);
  EXPECT_EQ(attackFlight(c, r.worst_attack, params.flight_s).pilot.profile,
            PilotProfile::kWallScript);
  expectReplays(c, r, params.flight_s);
}

TEST(Falsifier, RejectsBadParametersByName) {
  EXPECT_TRUE(FalsifierParams().validate().empty());
  FalsifierParams p;
  p.segments = 0;
  p.max_segment_s = 0.1;
  p.budget = 0;
  p.outages = 9;
  p.min_outage_s = 0.0;
  p.threads = 0;
  const std::vector<std::string> e = p.validate();
  ASSERT_EQ(e.size(), 6u);
  EXPECT_EQ(e[0].rfind("segments:", 0), 0u);
  EXPECT_EQ(e[1].rfind("max_segment_s:", 0), 0u);
  EXPECT_EQ(e[2].rfind("budget:", 0), 0u);
  EXPECT_EQ(e[3].rfind("outages:", 0), 0u);
  EXPECT_EQ(e[4].rfind("min_outage_s:", 0), 0u);
  EXPECT_EQ(e[5].rfind("threads:", 0), 0u);
  const FalsifierResult none = falsify(nominal("box"), p);
  EXPECT_EQ(none.flights, 0);
}

}  // namespace
}  // namespace cbf_teleop
