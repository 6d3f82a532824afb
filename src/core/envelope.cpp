// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/envelope.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>
#include <mutex>
#include <thread>

namespace cbf_teleop {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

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

void appendf(std::string* out, const char* format, ...) {
  char line[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(line, sizeof(line), format, args);
  va_end(args);
  *out += line;
}

}  // namespace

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
  if (!(threads >= 1 && threads <= 64)) e.emplace_back("threads: must be in [1, 64]");
  return e;
}

ClosedLoopConfig envelopeFlightConfig(const EnvelopeSpec& spec, int i, Perturbation* perturbation) {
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
  c.duration_s = spec.flight_s;
  c.pilot.duration_s = spec.flight_s + 1.0;  // No landing within the flight.
  const Perturbation p = spec.perturb
                             ? drawPerturbation(mix(spec.seed ^ 0x5E5E5E5EULL, index), spec.ranges)
                             : Perturbation();
  applyPerturbation(p, &c);
  if (perturbation != nullptr) *perturbation = p;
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
      const ClosedLoopConfig c = envelopeFlightConfig(spec, i, &f.perturbation);
      f.expert = c.pilot.profile == PilotProfile::kExpert;
      f.inside_target = insideIssue12Target(f.perturbation);
      const FlightSummary s = runClosedLoop(c, [&f](const ClosedLoopStep& step) {
        if (!finiteCommand(step.decision->command)) f.finite_commands = false;
      });
      f.score = scoreFlight(s);
      f.steps = s.steps;
      f.overridden_steps = s.overridden_steps;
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

std::vector<EnvelopeAxis> issue12EnvelopeAxes() {
  return {
      {"mocap latency",
       "ms",
       [](const Perturbation& p) { return 1e3 * p.mocap_latency_s; },
       {0, 10, 20, 30, 40, 50, 60},
       30.0},
      {"mocap rate",
       "Hz",
       [](const Perturbation& p) { return p.mocap_rate_hz; },
       {50, 100, 200, 334},
       kInf},
      {"pose dropouts",
       "%",
       [](const Perturbation& p) { return 100.0 * p.pose_dropout_fraction; },
       {0, 5, 10, 15, 20},
       kInf},
      {"radio latency",
       "ms",
       [](const Perturbation& p) { return 1e3 * p.radio_latency_s; },
       {0, 5, 10, 15, 20},
       kInf},
      {"|latency config error|",
       "ms",
       [](const Perturbation& p) { return 1e3 * std::fabs(p.latency_config_error_s); },
       {0, 5, 10},
       10.0},
      {"|mass error|",
       "%",
       [](const Perturbation& p) { return 100.0 * std::fabs(p.mass_scale - 1.0); },
       {0, 5, 10, 15},
       15.0},
      {"|thrust map error|",
       "%",
       [](const Perturbation& p) { return 100.0 * std::fabs(p.thrust_scale - 1.0); },
       {0, 5, 10, 15},
       15.0},
      {"motor lag factor",
       "x (max(s,1/s))",
       [](const Perturbation& p) { return std::max(p.motor_lag_scale, 1.0 / p.motor_lag_scale); },
       {1, 1.25, 1.5, 1.75, 2},
       2.0},
      {"|attitude time error|",
       "%",
       [](const Perturbation& p) { return 100.0 * std::fabs(p.attitude_time_scale - 1.0); },
       {0, 10, 20, 30},
       30.0},
      {"trim (larger axis)",
       "deg",
       [](const Perturbation& p) { return kRadToDeg * p.trim_rad.cwiseAbs().maxCoeff(); },
       {0, 0.5, 1, 1.5, 2},
       2.0},
      {"wind",
       "m/s^2",
       [](const Perturbation& p) { return p.wind_mps2.norm(); },
       {0, 0.1, 0.2, 0.3, 0.4, 0.5},
       0.3},
      {"mocap noise",
       "mm",
       [](const Perturbation& p) { return 1e3 * p.mocap_noise_m; },
       {0, 1, 2, 3, 4, 5},
       kInf},
  };
}

void EnvelopeStats::add(const EnvelopeFlight& f, double exit_m) {
  ++flights;
  exits += f.score.depth_m > exit_m ? 1 : 0;
  worst_m = std::max(worst_m, f.score.depth_m);
  crashes += f.score.crashed ? 1 : 0;
  if (f.expert) {
    expert_steps += f.steps;
    expert_overridden += f.overridden_steps;
  }
}

double EnvelopeStats::expertOverriddenPercent() const {
  return expert_steps > 0 ? 100.0 * static_cast<double>(expert_overridden) / expert_steps : 0.0;
}

EnvelopeEdge envelopeEdge(const std::vector<EnvelopeFlight>& flights,
                          const std::vector<EnvelopeAxis>& axes, std::size_t axis, double exit_m) {
  EnvelopeEdge edge;
  // The target's bounds are stated to the unit's precision; 1e-9 keeps a value drawn exactly at
  // a bound inside.
  const double tol = 1e-9;
  for (const EnvelopeFlight& f : flights) {
    bool others_inside = true;
    for (std::size_t a = 0; a < axes.size() && others_inside; ++a) {
      if (a != axis && axes[a].magnitude(f.perturbation) > axes[a].target_max + tol) {
        others_inside = false;
      }
    }
    if (!others_inside) continue;
    const double m = axes[axis].magnitude(f.perturbation);
    ++edge.flights;
    edge.largest_flown = std::max(edge.largest_flown, m);
    if (f.score.depth_m > exit_m || f.score.crashed) {
      edge.first_failure = edge.failed ? std::min(edge.first_failure, m) : m;
      edge.failed = true;
    }
  }
  return edge;
}

std::string formatEnvelopeTable(const EnvelopeSpec& spec,
                                const std::vector<EnvelopeFlight>& flights, double exit_m) {
  std::string out;
  appendf(&out, "%-34s %8s %8s %9s %7s %9s\n", "flights by", "flights", "exits", "worst cm",
          "crashes", "expert %");
  auto row = [&](const std::string& label, const EnvelopeStats& s) {
    appendf(&out, "%-34s %8d %8d %9.2f %7d %9.2f\n", label.c_str(), s.flights, s.exits,
            100.0 * s.worst_m, s.crashes, s.expertOverriddenPercent());
  };
  EnvelopeStats all, inside, outside;
  for (const EnvelopeFlight& f : flights) {
    all.add(f, exit_m);
    (f.inside_target ? inside : outside).add(f, exit_m);
  }
  row("all", all);
  row("inside issue 12's target", inside);
  row("outside it", outside);
  for (std::size_t s = 0; s < spec.scenarios.size(); ++s) {
    EnvelopeStats in_scenario, in_scenario_target;
    for (const EnvelopeFlight& f : flights) {
      if (f.scenario != static_cast<int>(s)) continue;
      in_scenario.add(f, exit_m);
      if (f.inside_target) in_scenario_target.add(f, exit_m);
    }
    row("scenario " + spec.scenarios[s].name, in_scenario);
    row("scenario " + spec.scenarios[s].name + ", inside target", in_scenario_target);
  }
  // Pilots by name across scenarios (the falsifier's scripts each under their own name).
  std::vector<std::string> names;
  for (const EnvelopeScenario& s : spec.scenarios) {
    for (const EnvelopePilot& p : s.pilots) {
      if (std::find(names.begin(), names.end(), p.name) == names.end()) names.push_back(p.name);
    }
  }
  for (const std::string& name : names) {
    EnvelopeStats st;
    for (const EnvelopeFlight& f : flights) {
      if (spec.scenarios[f.scenario].pilots[f.pilot].name == name) st.add(f, exit_m);
    }
    row("pilot " + name, st);
  }
  const std::vector<EnvelopeAxis> axes = issue12EnvelopeAxes();
  for (const EnvelopeAxis& axis : axes) {
    appendf(&out, "%s [%s]:\n", axis.name, axis.unit);
    for (std::size_t b = 0; b + 1 < axis.bin_edges.size(); ++b) {
      const double lo = axis.bin_edges[b], hi = axis.bin_edges[b + 1];
      const bool last = b + 2 == axis.bin_edges.size();
      EnvelopeStats st;
      for (const EnvelopeFlight& f : flights) {
        const double m = axis.magnitude(f.perturbation);
        if (m >= lo && (m < hi || last)) st.add(f, exit_m);
      }
      char label[64];
      std::snprintf(label, sizeof(label), "  %g-%g", lo, hi);
      row(label, st);
    }
  }
  appendf(&out,
          "envelope edges (flights whose other perturbations are inside the target; failure = "
          "exit > %.0f cm or crash):\n",
          100.0 * exit_m);
  for (std::size_t a = 0; a < axes.size(); ++a) {
    const EnvelopeEdge e = envelopeEdge(flights, axes, a, exit_m);
    if (e.failed) {
      appendf(&out, "  %-24s first failure at %.3g %s (%d flights, up to %.3g)\n", axes[a].name,
              e.first_failure, axes[a].unit, e.flights, e.largest_flown);
    } else {
      appendf(&out, "  %-24s holds up to %.3g %s, the largest flown (%d flights)\n", axes[a].name,
              e.largest_flown, axes[a].unit, e.flights);
    }
  }
  return out;
}

}  // namespace cbf_teleop
