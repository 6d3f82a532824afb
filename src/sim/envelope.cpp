// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/sim/envelope.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <thread>

#include "cbf_teleop/core/angles.h"

namespace cbf_teleop {
namespace {

std::uint64_t mix(std::uint64_t a, std::uint64_t b) {
  // SplitMix64 of a combination: well-spread seeds from (seed, flight, stream).
  std::uint64_t z = a * 0x9E3779B97F4A7C15ULL + b + 0x632BE59BD9B4E019ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

bool finiteCommand(const CrazyflieCommand& c) {
  return std::isfinite(c.roll_rad) && std::isfinite(c.pitch_rad) &&
         std::isfinite(c.yaw_rate_radps) && std::isfinite(c.thrust_pwm);
}

}  // namespace

bool isAdversary(PilotProfile profile) {
  return profile == PilotProfile::kBangBang || profile == PilotProfile::kYawingSlammer ||
         usesScript(profile);
}

std::vector<std::string> EnvelopeSpec::validate() const {
  std::vector<std::string> e;
  if (scenarios.empty()) e.emplace_back("scenarios: at least one");
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    if (scenarios[i].pilots.empty()) {
      e.push_back("scenarios[" + std::to_string(i) + "].pilots: at least one");
    }
  }
  if (!(flights >= 1)) e.emplace_back("flights: must be >= 1");
  if (!(std::isfinite(flight_s) && flight_s >= kPilotFlightStart_s)) {
    e.emplace_back("flight_s: must be finite and >= 5.5 (the takeoff)");
  }
  if (!(std::isfinite(single_axis_fraction) && single_axis_fraction >= 0.0 &&
        single_axis_fraction <= 1.0)) {
    e.emplace_back("single_axis_fraction: must be in [0, 1]");
  }
  if (!(threads >= 1 && threads <= 64)) e.emplace_back("threads: must be in [1, 64]");
  return e;
}

ClosedLoopConfig envelopeFlightConfig(const EnvelopeSpec& spec, int i, Perturbation* perturbation,
                                      int* single_axis) {
  const int num_scenarios = static_cast<int>(spec.scenarios.size());
  const EnvelopeScenario& scenario = spec.scenarios[i % num_scenarios];
  const int num_pilots = static_cast<int>(scenario.pilots.size());
  const EnvelopePilot& pilot = scenario.pilots[(i / num_scenarios) % num_pilots];
  ClosedLoopConfig c = scenario.nominal;
  const auto index = static_cast<std::uint64_t>(i);
  c.sim.seed = mix(spec.seed, 2 * index);
  c.pilot.seed = mix(spec.seed, 2 * index + 1);
  c.pilot.profile = pilot.profile;
  c.pilot.script = pilot.script;
  c.sim.mocap_outages.insert(c.sim.mocap_outages.end(), pilot.mocap_outages.begin(),
                             pilot.mocap_outages.end());
  c.duration_s = spec.flight_s;
  c.pilot.duration_s = spec.flight_s + 1.0;  // No landing within the flight.
  Perturbation p;
  int axis = -1;
  if (spec.perturb) {
    const Perturbation drawn = drawPerturbation(mix(spec.seed ^ 0x5E5E5E5EULL, index), spec.ranges);
    // Flights i < fraction·N go one axis at a time (the axes in turn), the rest draw them all.
    if (i < static_cast<int>(std::lround(spec.single_axis_fraction * spec.flights))) {
      const std::vector<EnvelopeAxis> axes = safetyEnvelopeAxes();
      axis = (i / num_scenarios / num_pilots) % static_cast<int>(axes.size());
      axes[axis].take(drawn, &p);
    } else {
      p = drawn;
    }
  }
  applyPerturbation(p, &c);
  if (perturbation != nullptr) *perturbation = p;
  if (single_axis != nullptr) *single_axis = axis;
  return c;
}

std::vector<EnvelopeFlight> runEnvelope(const EnvelopeSpec& spec,
                                        const std::function<void(int)>& progress) {
  if (!spec.validate().empty()) return {};
  std::vector<EnvelopeFlight> flights(spec.flights);
  std::atomic<int> next{0};
  int done = 0;
  std::mutex progress_mutex;
  auto work = [&]() {
    for (int i = next++; i < spec.flights; i = next++) {
      EnvelopeFlight& f = flights[i];
      const int num_scenarios = static_cast<int>(spec.scenarios.size());
      f.scenario = i % num_scenarios;
      f.pilot = (i / num_scenarios) % static_cast<int>(spec.scenarios[f.scenario].pilots.size());
      const ClosedLoopConfig c = envelopeFlightConfig(spec, i, &f.perturbation, &f.single_axis);
      f.trimmer = c.pilot.profile == PilotProfile::kTrimmingExpert;
      f.adversary = isAdversary(c.pilot.profile);
      f.inside_target = insideTargetEnvelope(f.perturbation);
      const FlightSummary s = runClosedLoop(c, [&f](const ClosedLoopStep& step) {
        if (!finiteCommand(step.decision->command)) f.finite_commands = false;
      });
      f.score = scoreFlight(s);
      f.steps = s.steps;
      f.overridden_steps = s.overridden_steps;
      f.significant_overrides = s.significant_overrides;
      f.deviation_sum_mps2 = s.deviation_sum_mps2;
      f.overrides_by_distance = s.overrides_by_distance;
      f.airborne_s = s.airborne_s;
      if (progress) {
        const std::lock_guard<std::mutex> lock(progress_mutex);
        progress(++done);
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < spec.threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  return flights;
}

std::vector<EnvelopeAxis> safetyEnvelopeAxes() {
  return {
      {"mocap latency",
       "ms",
       [](const Perturbation& p) { return 1e3 * p.mocap_latency_s; },
       [](const Perturbation& f, Perturbation* t) { t->mocap_latency_s = f.mocap_latency_s; },
       {0, 10, 20, 30, 40, 50, 60}},
      {"mocap rate",
       "Hz",
       [](const Perturbation& p) { return p.mocap_rate_hz; },
       [](const Perturbation& f, Perturbation* t) { t->mocap_rate_hz = f.mocap_rate_hz; },
       {50, 100, 200, 334}},
      {"pose dropouts",
       "%",
       [](const Perturbation& p) { return 100.0 * p.pose_dropout_fraction; },
       [](const Perturbation& f, Perturbation* t) {
         t->pose_dropout_fraction = f.pose_dropout_fraction;
       },
       {0, 5, 10, 15, 20}},
      {"radio latency",
       "ms",
       [](const Perturbation& p) { return 1e3 * p.radio_latency_s; },
       [](const Perturbation& f, Perturbation* t) { t->radio_latency_s = f.radio_latency_s; },
       {0, 5, 10, 15, 20}},
      {"|latency config error|",
       "ms",
       [](const Perturbation& p) { return 1e3 * std::fabs(p.latency_config_error_s); },
       [](const Perturbation& f, Perturbation* t) {
         t->latency_config_error_s = f.latency_config_error_s;
       },
       {0, 5, 10}},
      {"|mass error|",
       "%",
       [](const Perturbation& p) { return 100.0 * std::fabs(p.mass_scale - 1.0); },
       [](const Perturbation& f, Perturbation* t) { t->mass_scale = f.mass_scale; },
       {0, 5, 10, 15}},
      {"|thrust map error|",
       "%",
       [](const Perturbation& p) { return 100.0 * std::fabs(p.thrust_scale - 1.0); },
       [](const Perturbation& f, Perturbation* t) { t->thrust_scale = f.thrust_scale; },
       {0, 5, 10, 15}},
      {"motor lag factor",
       "x",
       [](const Perturbation& p) { return std::max(p.motor_lag_scale, 1.0 / p.motor_lag_scale); },
       [](const Perturbation& f, Perturbation* t) { t->motor_lag_scale = f.motor_lag_scale; },
       {1, 1.25, 1.5, 1.75, 2}},
      {"|attitude time error|",
       "%",
       [](const Perturbation& p) { return 100.0 * std::fabs(p.attitude_time_scale - 1.0); },
       [](const Perturbation& f, Perturbation* t) {
         t->attitude_time_scale = f.attitude_time_scale;
       },
       {0, 10, 20, 30}},
      {"trim (larger axis)",
       "deg",
       [](const Perturbation& p) { return kRadToDeg * p.trim_rad.cwiseAbs().maxCoeff(); },
       [](const Perturbation& f, Perturbation* t) { t->trim_rad = f.trim_rad; },
       {0, 0.5, 1, 1.5, 2}},
      {"wind",
       "m/s^2",
       [](const Perturbation& p) { return p.wind_mps2.norm(); },
       [](const Perturbation& f, Perturbation* t) { t->wind_mps2 = f.wind_mps2; },
       {0, 0.1, 0.2, 0.3, 0.4, 0.5}},
      {"mocap noise",
       "mm",
       [](const Perturbation& p) { return 1e3 * p.mocap_noise_m; },
       [](const Perturbation& f, Perturbation* t) { t->mocap_noise_m = f.mocap_noise_m; },
       {0, 1, 2, 3, 4, 5}},
  };
}

void EnvelopeStats::add(const EnvelopeFlight& f, double exit_m) {
  ++flights;
  exits += f.score.depth_m > exit_m ? 1 : 0;
  worst_m = std::max(worst_m, f.score.depth_m);
  crashes += f.score.crashed ? 1 : 0;
  steps += f.steps;
  overridden += f.significant_overrides;
  deviation_sum_mps2 += f.deviation_sum_mps2;
  if (f.trimmer) {
    trimmer_steps += f.steps;
    trimmer_overridden += f.significant_overrides;
  }
}

double EnvelopeStats::overriddenPercent() const {
  return steps > 0 ? 100.0 * static_cast<double>(overridden) / steps : 0.0;
}

double EnvelopeStats::trimmerOverriddenPercent() const {
  return trimmer_steps > 0 ? 100.0 * static_cast<double>(trimmer_overridden) / trimmer_steps : 0.0;
}

double EnvelopeStats::meanDeviation_mps2() const {
  return steps > 0 ? deviation_sum_mps2 / static_cast<double>(steps) : 0.0;
}

EnvelopeEdge envelopeEdge(const std::vector<EnvelopeFlight>& flights,
                          const std::vector<EnvelopeAxis>& axes, std::size_t axis, bool adversaries,
                          double exit_m) {
  EnvelopeEdge edge;
  for (const EnvelopeFlight& f : flights) {
    if (f.single_axis != static_cast<int>(axis) || f.adversary != adversaries) continue;
    const double m = axes[axis].magnitude(f.perturbation);
    ++edge.flights;
    edge.largest_flown = std::max(edge.largest_flown, m);
    if (f.score.depth_m > exit_m || f.score.crashed) {
      ++edge.failures;
      edge.first_failure = edge.failed ? std::min(edge.first_failure, m) : m;
      edge.failed = true;
    }
  }
  return edge;
}

}  // namespace cbf_teleop
