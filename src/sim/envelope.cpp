// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/sim/envelope.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdarg>
#include <cstdio>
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

void appendf(std::string* out, const char* format, ...) {
  char line[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(line, sizeof(line), format, args);
  va_end(args);
  *out += line;
}

// The pilots that slam the sticks without regard for the vehicle: bang_bang, the yawing slammer and
// stick scripts (the falsifier's flights).
bool isAdversary(PilotProfile profile) {
  return profile == PilotProfile::kBangBang || profile == PilotProfile::kYawingSlammer ||
         usesScript(profile);
}

// The flights that draw every axis at once (not the one-at-a-time sweeps).
bool joint(const EnvelopeFlight& f) { return f.single_axis < 0; }

// The override share against the distance to the nearest wall, one row per pilot other than the
// adversaries, over the flights that draw every axis inside the target.
void appendOverrideCurves(const EnvelopeSpec& spec, const std::vector<EnvelopeFlight>& flights,
                          const std::vector<std::string>& names, std::string* out_text) {
  std::string& out = *out_text;
  appendf(&out,
          "override share (|u_hat - u| > %.1f m/s^2) against the distance to the nearest wall, "
          "every axis drawn, inside the target [%% of the steps there (steps)]:\n%-24s %14s",
          kOverrideThreshold_mps2, "pilot", "outside");
  double lower = 0.0;
  for (double edge : kOverrideDistanceEdges_m) {
    appendf(&out, " %14s",
            (std::to_string(static_cast<int>(std::lround(100 * lower))) + "-" +
             std::to_string(static_cast<int>(std::lround(100 * edge))) + " cm")
                .c_str());
    lower = edge;
  }
  appendf(&out, " %14s\n",
          ("> " + std::to_string(static_cast<int>(std::lround(100 * lower))) + " cm").c_str());
  for (const std::string& name : names) {
    // The adversaries by profile (bang_bang, the yawing slammer, stick scripts), flown or not.
    bool adversary = false;
    for (const EnvelopeScenario& sc : spec.scenarios) {
      for (const EnvelopePilot& p : sc.pilots) {
        adversary |= p.name == name && isAdversary(p.profile);
      }
    }
    if (adversary) continue;
    std::array<OverrideBin, kOverrideDistanceBins> bins{};
    for (const EnvelopeFlight& f : flights) {
      if (!joint(f) || !f.inside_target ||
          spec.scenarios[f.scenario].pilots[f.pilot].name != name) {
        continue;
      }
      for (std::size_t b = 0; b < bins.size(); ++b) {
        bins[b].steps += f.overrides_by_distance[b].steps;
        bins[b].overridden += f.overrides_by_distance[b].overridden;
      }
    }
    appendf(&out, "%-24s", name.c_str());
    for (const OverrideBin& b : bins) {
      char cell[32];
      std::snprintf(cell, sizeof(cell), "%.2f (%ld)",
                    b.steps > 0 ? 100.0 * static_cast<double>(b.overridden) / b.steps : 0.0,
                    b.steps);
      appendf(&out, " %14s", cell);
    }
    appendf(&out, "\n");
  }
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

std::string formatEnvelopeTable(const EnvelopeSpec& spec,
                                const std::vector<EnvelopeFlight>& flights, double exit_m) {
  std::string out;
  auto header = [&](const char* title) {
    appendf(&out, "%-40s %8s %8s %9s %7s %7s %9s %9s\n", title, "flights", "exits", "worst cm",
            "crashes", "ovr %", "trimmer %", "|du| m/s2");
  };
  auto row = [&](const std::string& label, const EnvelopeStats& s) {
    appendf(&out, "%-40s %8d %8d %9.2f %7d %7.2f %9.2f %9.3f\n", label.c_str(), s.flights, s.exits,
            100.0 * s.worst_m, s.crashes, s.overriddenPercent(), s.trimmerOverriddenPercent(),
            s.meanDeviation_mps2());
  };
  // Stats over the flights that pass `keep`.
  auto stats = [&](const std::function<bool(const EnvelopeFlight&)>& keep) {
    EnvelopeStats st;
    for (const EnvelopeFlight& f : flights) {
      if (keep(f)) st.add(f, exit_m);
    }
    return st;
  };
  const std::vector<EnvelopeAxis> axes = safetyEnvelopeAxes();
  auto binRows = [&](const EnvelopeAxis& axis,
                     const std::function<bool(const EnvelopeFlight&)>& keep) {
    for (std::size_t b = 0; b + 1 < axis.bin_edges.size(); ++b) {
      const double lo = axis.bin_edges[b], hi = axis.bin_edges[b + 1];
      const bool last = b + 2 == axis.bin_edges.size();
      char label[64];
      std::snprintf(label, sizeof(label), "  %g-%g", lo, hi);
      row(label, stats([&](const EnvelopeFlight& f) {
            const double m = axis.magnitude(f.perturbation);
            return keep(f) && m >= lo && (m < hi || last);
          }));
    }
  };

  header("every axis drawn at once");
  row("all", stats(joint));
  row("inside the target envelope",
      stats([&](const EnvelopeFlight& f) { return joint(f) && f.inside_target; }));
  row("outside it", stats([&](const EnvelopeFlight& f) { return joint(f) && !f.inside_target; }));
  row("pilots other than the adversaries, inside target",
      stats([&](const EnvelopeFlight& f) { return joint(f) && f.inside_target && !f.adversary; }));
  for (std::size_t s = 0; s < spec.scenarios.size(); ++s) {
    const int si = static_cast<int>(s);
    row("scenario " + spec.scenarios[s].name,
        stats([&](const EnvelopeFlight& f) { return joint(f) && f.scenario == si; }));
    row("scenario " + spec.scenarios[s].name + ", inside target",
        stats([&](const EnvelopeFlight& f) {
          return joint(f) && f.scenario == si && f.inside_target;
        }));
  }
  // Pilots by name across scenarios (the falsifier's scripts each under their own name).
  std::vector<std::string> names;
  for (const EnvelopeScenario& s : spec.scenarios) {
    for (const EnvelopePilot& p : s.pilots) {
      if (std::find(names.begin(), names.end(), p.name) == names.end()) names.push_back(p.name);
    }
  }
  for (const std::string& name : names) {
    row("pilot " + name, stats([&](const EnvelopeFlight& f) {
          return joint(f) && spec.scenarios[f.scenario].pilots[f.pilot].name == name;
        }));
    row("pilot " + name + ", inside target", stats([&](const EnvelopeFlight& f) {
          return joint(f) && f.inside_target &&
                 spec.scenarios[f.scenario].pilots[f.pilot].name == name;
        }));
  }
  for (const EnvelopeAxis& axis : axes) {
    appendf(&out, "%s [%s], every axis drawn:\n", axis.name, axis.unit);
    binRows(axis, joint);
  }
  appendOverrideCurves(spec, flights, names, &out);

  if (stats([](const EnvelopeFlight& f) { return f.single_axis >= 0; }).flights == 0) return out;
  header("one axis at a time (the others nominal)");
  for (std::size_t a = 0; a < axes.size(); ++a) {
    const int ai = static_cast<int>(a);
    for (bool adversaries : {false, true}) {
      appendf(&out, "%s [%s], %s:\n", axes[a].name, axes[a].unit,
              adversaries ? "bang_bang and the falsifier's flights" : "the other pilots");
      binRows(axes[a], [&](const EnvelopeFlight& f) {
        return f.single_axis == ai && f.adversary == adversaries;
      });
    }
  }
  appendf(&out,
          "envelope edges, one axis at a time (failure = exit > %.0f cm or crash):\n"
          "  %-24s %-40s %s\n",
          100.0 * exit_m, "axis", "the other pilots", "bang_bang and the falsifier's flights");
  for (std::size_t a = 0; a < axes.size(); ++a) {
    std::string cells[2];
    for (bool adversaries : {false, true}) {
      const EnvelopeEdge e = envelopeEdge(flights, axes, a, adversaries, exit_m);
      char cell[96];
      if (e.failed) {
        std::snprintf(cell, sizeof(cell), "first failure at %.3g %s (%d/%d failed)",
                      e.first_failure, axes[a].unit, e.failures, e.flights);
      } else {
        std::snprintf(cell, sizeof(cell), "holds to %.3g %s (%d flights)", e.largest_flown,
                      axes[a].unit, e.flights);
      }
      cells[adversaries ? 1 : 0] = cell;
    }
    appendf(&out, "  %-24s %-40s %s\n", axes[a].name, cells[0].c_str(), cells[1].c_str());
  }
  return out;
}

}  // namespace cbf_teleop
