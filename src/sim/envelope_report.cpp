// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/sim/envelope_report.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <functional>

namespace cbf_teleop {
namespace {

void appendf(std::string* out, const char* format, ...) {
  char line[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(line, sizeof(line), format, args);
  va_end(args);
  *out += line;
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

using FlightFilter = std::function<bool(const EnvelopeFlight&)>;

// The table being written: the run, its flights, the exit depth that counts as a failure, the
// axes, and the text so far.
struct Table {
  const EnvelopeSpec& spec;
  const std::vector<EnvelopeFlight>& flights;
  double exit_m;
  std::vector<EnvelopeAxis> axes;
  std::string out;

  // The column heads, under `title`.
  void header(const char* title) {
    appendf(&out, "%-40s %8s %8s %9s %7s %7s %9s %9s\n", title, "flights", "exits", "worst cm",
            "crashes", "ovr %", "trimmer %", "|du| m/s2");
  }
  void row(const std::string& label, const EnvelopeStats& s) {
    appendf(&out, "%-40s %8d %8d %9.2f %7d %7.2f %9.2f %9.3f\n", label.c_str(), s.flights, s.exits,
            100.0 * s.worst_m, s.crashes, s.overriddenPercent(), s.trimmerOverriddenPercent(),
            s.meanDeviation_mps2());
  }
  // Stats over the flights that pass `keep`.
  EnvelopeStats stats(const FlightFilter& keep) const {
    EnvelopeStats st;
    for (const EnvelopeFlight& f : flights) {
      if (keep(f)) st.add(f, exit_m);
    }
    return st;
  }
  // A row per bin of `axis` over the flights that pass `keep` (the last bin takes what lies past
  // its upper edge).
  void binRows(const EnvelopeAxis& axis, const FlightFilter& keep) {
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
  }
};

// Pilots by name across scenarios, in the order first flown (the falsifier's scripts each under
// their own name).
std::vector<std::string> pilotNames(const EnvelopeSpec& spec) {
  std::vector<std::string> names;
  for (const EnvelopeScenario& s : spec.scenarios) {
    for (const EnvelopePilot& p : s.pilots) {
      if (std::find(names.begin(), names.end(), p.name) == names.end()) names.push_back(p.name);
    }
  }
  return names;
}

// The flights that draw every axis at once: all, inside and outside the target, by scenario, by
// pilot and by bin of every axis.
void appendJointRows(const std::vector<std::string>& names, Table* table) {
  Table& t = *table;
  const EnvelopeSpec& spec = t.spec;
  t.header("every axis drawn at once");
  t.row("all", t.stats(joint));
  t.row("inside the target envelope",
        t.stats([&](const EnvelopeFlight& f) { return joint(f) && f.inside_target; }));
  t.row("outside it",
        t.stats([&](const EnvelopeFlight& f) { return joint(f) && !f.inside_target; }));
  t.row("pilots other than the adversaries, inside target", t.stats([&](const EnvelopeFlight& f) {
    return joint(f) && f.inside_target && !f.adversary;
  }));
  for (std::size_t s = 0; s < spec.scenarios.size(); ++s) {
    const int si = static_cast<int>(s);
    t.row("scenario " + spec.scenarios[s].name,
          t.stats([&](const EnvelopeFlight& f) { return joint(f) && f.scenario == si; }));
    t.row("scenario " + spec.scenarios[s].name + ", inside target",
          t.stats([&](const EnvelopeFlight& f) {
            return joint(f) && f.scenario == si && f.inside_target;
          }));
  }
  for (const std::string& name : names) {
    t.row("pilot " + name, t.stats([&](const EnvelopeFlight& f) {
      return joint(f) && spec.scenarios[f.scenario].pilots[f.pilot].name == name;
    }));
    t.row("pilot " + name + ", inside target", t.stats([&](const EnvelopeFlight& f) {
      return joint(f) && f.inside_target && spec.scenarios[f.scenario].pilots[f.pilot].name == name;
    }));
  }
  for (const EnvelopeAxis& axis : t.axes) {
    appendf(&t.out, "%s [%s], every axis drawn:\n", axis.name, axis.unit);
    t.binRows(axis, joint);
  }
}

// The one-at-a-time flights by bin of their axis, the other pilots and the adversaries apart.
void appendOneAxisRows(Table* table) {
  Table& t = *table;
  t.header("one axis at a time (the others nominal)");
  for (std::size_t a = 0; a < t.axes.size(); ++a) {
    const int ai = static_cast<int>(a);
    for (bool adversaries : {false, true}) {
      appendf(&t.out, "%s [%s], %s:\n", t.axes[a].name, t.axes[a].unit,
              adversaries ? "bang_bang and the falsifier's flights" : "the other pilots");
      t.binRows(t.axes[a], [&](const EnvelopeFlight& f) {
        return f.single_axis == ai && f.adversary == adversaries;
      });
    }
  }
}

// Where the envelope ends along each axis (envelopeEdge()), the other pilots and the adversaries.
void appendEdges(Table* table) {
  Table& t = *table;
  appendf(&t.out,
          "envelope edges, one axis at a time (failure = exit > %.0f cm or crash):\n"
          "  %-24s %-40s %s\n",
          100.0 * t.exit_m, "axis", "the other pilots", "bang_bang and the falsifier's flights");
  for (std::size_t a = 0; a < t.axes.size(); ++a) {
    std::string cells[2];
    for (bool adversaries : {false, true}) {
      const EnvelopeEdge e = envelopeEdge(t.flights, t.axes, a, adversaries, t.exit_m);
      char cell[96];
      if (e.failed) {
        std::snprintf(cell, sizeof(cell), "first failure at %.3g %s (%d/%d failed)",
                      e.first_failure, t.axes[a].unit, e.failures, e.flights);
      } else {
        std::snprintf(cell, sizeof(cell), "holds to %.3g %s (%d flights)", e.largest_flown,
                      t.axes[a].unit, e.flights);
      }
      cells[adversaries ? 1 : 0] = cell;
    }
    appendf(&t.out, "  %-24s %-40s %s\n", t.axes[a].name, cells[0].c_str(), cells[1].c_str());
  }
}

}  // namespace

std::string formatEnvelopeTable(const EnvelopeSpec& spec,
                                const std::vector<EnvelopeFlight>& flights, double exit_m) {
  Table t{spec, flights, exit_m, safetyEnvelopeAxes(), {}};
  const std::vector<std::string> names = pilotNames(spec);
  appendJointRows(names, &t);
  appendOverrideCurves(spec, flights, names, &t.out);
  if (t.stats([](const EnvelopeFlight& f) { return f.single_axis >= 0; }).flights == 0) {
    return t.out;
  }
  appendOneAxisRows(&t);
  appendEdges(&t);
  return t.out;
}

}  // namespace cbf_teleop
