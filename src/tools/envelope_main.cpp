// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// envelope: the safety envelope run — thousands of lock-step closed-loop flights over the
// scenarios x pilots (the scripted profiles, bang_bang and the falsifier's worst flights) x
// perturbations drawn per flight (sim/envelope.h) with the package's configuration files;
// prints the table by perturbation bin and the envelope edges, and writes them to a file.
// scripts/envelope.sh runs it (doc/adversaries.md). Exit code 0: done, 1: error.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "cbf_teleop/sim/envelope.h"
#include "cbf_teleop/sim/envelope_report.h"
#include "cbf_teleop/wrapper/flight/config/yaml_files.h"
#include "cbf_teleop/wrapper/flight/config/yaml_reader.h"
#include "cbf_teleop/wrapper/sim/config/closed_loop_config.h"
#include "cbf_teleop/wrapper/sim/config/harness_yaml.h"
#include "cbf_teleop/wrapper/sim/text_file.h"

namespace {

using namespace cbf_teleop;

constexpr char kUsage[] =
    "usage: envelope [--flights N] [--flight-s T] [--seed S] [--threads N] [--nominal]\n"
    "                [--single-axis FRACTION] [--ranges target|safety]\n"
    "                [--scenarios box,tube,obstacle] [--scripts A.yaml,B.yaml,...]\n"
    "                [--out TABLE.txt] [--csv FLIGHTS.csv] [--config-dir DIR]\n"
    "Flies N lock-step flights (default 10000 of 30 s) over the scenarios x pilots (wall_pusher,\n"
    "novice, circler, rammer, expert, trimming_expert, bang_bang, yawing_slammer and each\n"
    "--scripts file, a falsify --out file, in its own scenario) x a perturbation drawn per\n"
    "flight (--nominal: none) from --ranges (target, the default: the target envelope exactly;\n"
    "safety: the safety envelope's, to 60 ms of mocap latency and 0.5 m/s^2 of wind), on\n"
    "--threads threads (default 2), with the configuration in DIR (default: this package's\n"
    "config/). --single-axis (default 0.5) of the flights perturb one axis at a time (the\n"
    "envelope edges), the rest every axis at once. Prints and writes the table; --csv writes\n"
    "one row per flight.\n";

/// The run flown without options (kUsage): 10000 flights of 30 s on 2 threads over the target
/// ranges, half of them one axis at a time.
EnvelopeSpec defaultSpec() {
  EnvelopeSpec spec;
  spec.flights = 10000;
  spec.flight_s = 30.0;
  spec.threads = 2;
  spec.single_axis_fraction = 0.5;
  spec.ranges = targetEnvelopeRanges();
  return spec;
}

/// The command line (kUsage).
struct Options {
  EnvelopeSpec spec = defaultSpec();  ///< All but its scenarios (addScenarios(), addScripts()).
  std::string ranges_name = "target";
  std::vector<std::string> scenarios = {"box", "tube", "obstacle"};
  std::vector<std::string> scripts;
  std::string out;
  std::string csv;
  std::string config_dir = CBF_TELEOP_CONFIG_DIR;
};

/// Reads the command line; false (message printed) on --help, an unknown option, an option
/// without its value, or --ranges other than target and safety. Numbers are checked later, by
/// EnvelopeSpec::validate().
bool parseOptions(int argc, char** argv, Options* o) {
  EnvelopeSpec& spec = o->spec;
  for (int i = 1; i < argc; ++i) {
    const std::string key = argv[i];
    if (key == "--nominal") {
      spec.perturb = false;
      continue;
    }
    if (key == "-h" || key == "--help" || i + 1 >= argc) {
      std::fprintf(stderr, "%s", kUsage);
      return false;
    }
    const std::string v = argv[++i];
    if (key == "--flights") {
      spec.flights = std::atoi(v.c_str());
    } else if (key == "--flight-s") {
      spec.flight_s = std::atof(v.c_str());
    } else if (key == "--seed") {
      spec.seed = std::strtoull(v.c_str(), nullptr, 10);
    } else if (key == "--threads") {
      spec.threads = std::atoi(v.c_str());
    } else if (key == "--single-axis") {
      spec.single_axis_fraction = std::atof(v.c_str());
    } else if (key == "--ranges") {
      if (v != "target" && v != "safety") {
        std::fprintf(stderr, "envelope: --ranges must be target or safety, not %s\n", v.c_str());
        return false;
      }
      spec.ranges = v == "safety" ? safetyEnvelopeRanges() : targetEnvelopeRanges();
      o->ranges_name = v;
    } else if (key == "--scenarios") {
      o->scenarios = wrapper::splitCommaList(v);
    } else if (key == "--scripts") {
      o->scripts = wrapper::splitCommaList(v);
    } else if (key == "--out") {
      o->out = v;
    } else if (key == "--csv") {
      o->csv = v;
    } else if (key == "--config-dir") {
      o->config_dir = v;
    } else {
      std::fprintf(stderr, "envelope: unknown option %s\n%s", key.c_str(), kUsage);
      return false;
    }
  }
  return true;
}

/// Prints each error; true when there is none.
bool noErrors(const std::vector<std::string>& errors) {
  for (const std::string& e : errors) std::fprintf(stderr, "envelope: %s\n", e.c_str());
  return errors.empty();
}

/// Each scene named (--scenarios) with its nominal flight from the configuration files in
/// `config_dir` and every pilot profile; false (message printed) at the first that does not load.
bool addScenarios(const std::string& config_dir, const std::vector<std::string>& names,
                  EnvelopeSpec* spec) {
  for (const std::string& name : names) {
    EnvelopeScenario s;
    s.name = name;
    if (!noErrors(wrapper::loadClosedLoopConfig(config_dir, name, PilotProfile::kExpert, 1,
                                                &s.nominal))) {
      return false;
    }
    for (PilotProfile p :
         {PilotProfile::kWallPusher, PilotProfile::kNovice, PilotProfile::kCircler,
          PilotProfile::kRammer, PilotProfile::kExpert, PilotProfile::kTrimmingExpert,
          PilotProfile::kBangBang, PilotProfile::kYawingSlammer}) {
      s.pilots.push_back(EnvelopePilot{toString(p), p, {}, {}});
    }
    spec->scenarios.push_back(s);
  }
  return true;
}

/// Each --scripts file (a falsify --out file) as one more pilot of the scenario it was found in;
/// a file for a scenario not flown is named and left out. False (message printed) at the first
/// file that does not read.
bool addScripts(const std::vector<std::string>& scripts, EnvelopeSpec* spec) {
  for (const std::string& path : scripts) {
    wrapper::FalsifierFlightFile file;
    if (!noErrors(wrapper::readFalsifierFlightFile(path, &file))) return false;
    bool placed = false;
    for (EnvelopeScenario& s : spec->scenarios) {
      if (s.name != file.scenario) continue;
      const std::string base = path.substr(path.find_last_of('/') + 1);
      s.pilots.push_back(EnvelopePilot{
          "falsifier " + base,
          file.attack.wall_relative ? PilotProfile::kWallScript : PilotProfile::kScript,
          file.attack.script, file.attack.outages});
      placed = true;
    }
    if (!placed) {
      std::fprintf(stderr, "envelope: %s is for %s, not flown\n", path.c_str(),
                   file.scenario.c_str());
    }
  }
  return true;
}

/// The run about to be flown, on stdout.
void announce(const Options& o) {
  const EnvelopeSpec& spec = o.spec;
  std::printf(
      "envelope: %d flights of %.0f s, seed %llu, %s, %d threads\n", spec.flights, spec.flight_s,
      static_cast<unsigned long long>(spec.seed),
      !spec.perturb ? "nominal" : ("perturbations of the " + o.ranges_name + " ranges").c_str(),
      spec.threads);
  std::fflush(stdout);
}

/// Flies the run, its progress every 100 flights on stderr; the wall time it took in *wall_s.
std::vector<EnvelopeFlight> flyWithProgress(const EnvelopeSpec& spec, double* wall_s) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<EnvelopeFlight> flights = runEnvelope(spec, [&](int done) {
    if (done % 100 == 0 || done == spec.flights) {
      const double s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::fprintf(stderr, "\r%6d / %d flights, %.1f flights/s   ", done, spec.flights, done / s);
    }
  });
  *wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(stderr, "\n");
  return flights;
}

/// The table's first line: what was flown, in how much wall time.
std::string timingLine(const EnvelopeSpec& spec, double wall_s) {
  char line[256];
  std::snprintf(line, sizeof(line),
                "%d flights of %.0f s (%.1f h simulated) in %.0f s wall on %d threads: %.1f "
                "flights/s\n",
                spec.flights, spec.flight_s, spec.flights * spec.flight_s / 3600.0, wall_s,
                spec.threads, spec.flights / wall_s);
  return line;
}

/// --csv: a header, then one row per flight in the order flown.
std::string flightsCsv(const EnvelopeSpec& spec, const std::vector<EnvelopeFlight>& flights) {
  std::string csv =
      "flight,scenario,pilot,single_axis,inside_target,score_m,depth_m,barrier,time_s,crashed,"
      "steps,overridden_steps,airborne_s,finite_commands,perturbation,crash\n";
  for (std::size_t i = 0; i < flights.size(); ++i) {
    const EnvelopeFlight& fl = flights[i];
    const EnvelopeScenario& s = spec.scenarios[fl.scenario];
    char row[768];
    std::snprintf(
        row, sizeof(row), "%zu,%s,%s,%d,%d,%.6f,%.6f,%s,%.2f,%d,%ld,%ld,%.2f,%d,\"%s\",\"%s\"\n", i,
        s.name.c_str(), s.pilots[fl.pilot].name.c_str(), fl.single_axis, fl.inside_target ? 1 : 0,
        fl.score.score_m, fl.score.depth_m, fl.score.barrier.c_str(), fl.score.time_s,
        fl.score.crashed ? 1 : 0, fl.steps, fl.overridden_steps, fl.airborne_s,
        fl.finite_commands ? 1 : 0, fl.perturbation.format().c_str(), fl.score.crash.c_str());
    csv += row;
  }
  return csv;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (!parseOptions(argc, argv, &o)) return 1;
  EnvelopeSpec& spec = o.spec;
  if (!addScenarios(o.config_dir, o.scenarios, &spec) || !addScripts(o.scripts, &spec) ||
      !noErrors(spec.validate())) {
    return 1;
  }
  announce(o);
  double wall_s = 0.0;
  const std::vector<EnvelopeFlight> flights = flyWithProgress(spec, &wall_s);
  const std::string table = timingLine(spec, wall_s) + formatEnvelopeTable(spec, flights);
  std::printf("%s", table.c_str());
  if (!o.out.empty()) {
    if (!noErrors(wrapper::writeTextFile(o.out, table))) return 1;
    std::printf("wrote %s\n", o.out.c_str());
  }
  if (!o.csv.empty() && !noErrors(wrapper::writeTextFile(o.csv, flightsCsv(spec, flights)))) {
    return 1;
  }
  return 0;
}
