// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// error_budget: flies falsifier worst flights (falsify --out files) and envelope flights on the
// lock-step core closed loop and splits the rectifier's prediction error along the nearest
// barrier's normal by source (sim/error_budget.h), with the ablations: yaw stick held at zero,
// disturbance observer off, braking rate α doubled. Prints markdown tables (doc/error_budget.md).
//   Exit code 0: done, 1: error.
#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "cbf_teleop/sim/envelope.h"
#include "cbf_teleop/sim/error_budget.h"
#include "cbf_teleop/sim/falsifier.h"
#include "cbf_teleop/wrapper/sim/config/closed_loop_config.h"
#include "cbf_teleop/wrapper/sim/config/harness_yaml.h"
#include "cbf_teleop/wrapper/sim/text_file.h"

namespace {

using namespace cbf_teleop;

constexpr char kUsage[] =
    "usage: error_budget [--worst A.yaml,B.yaml,...] [--ablations]\n"
    "                    [--envelope N] [--seed S] [--flight-s T] [--top K]\n"
    "                    [--threads N] [--out FILE.md] [--config-dir DIR]\n"
    "Flies each falsify --out file (its scenario, perturbation and sticks) and, with --envelope,\n"
    "the first N flights of an envelope run (seed S, every axis drawn at once, default 30 s)\n"
    "whose perturbation is inside the target, and splits the mean acceleration the rectifier's\n"
    "prediction left out along the nearest barrier's outward normal by source [m/s^2]: over the\n"
    "second before each flight's deepest point, and over every step within 0.1 m of a barrier.\n"
    "--ablations flies each --worst flight again with the yaw stick at zero, the observer off\n"
    "and the braking rate alpha doubled. --top K (default 10) lists the K deepest envelope "
    "exits.\n";

/// The command line (kUsage).
struct Options {
  std::vector<std::string> worst_files;
  std::string out;
  std::string config_dir = CBF_TELEOP_CONFIG_DIR;
  bool ablations = false;
  int envelope_flights = 0;
  int top = 10;
  int threads = 1;
  double flight_s = 30.0;
  std::uint64_t seed = 1;
};

/// Reads the command line; false (usage printed) on --help, an unknown option, an option without
/// its value, or nothing to fly.
bool parseOptions(int argc, char** argv, Options* o) {
  for (int i = 1; i < argc; ++i) {
    const std::string key = argv[i];
    if (key == "--ablations") {
      o->ablations = true;
      continue;
    }
    if (key == "-h" || key == "--help" || i + 1 >= argc) {
      std::fprintf(stderr, "%s", kUsage);
      return false;
    }
    const std::string v = argv[++i];
    if (key == "--worst") {
      o->worst_files = wrapper::splitCommaList(v);
    } else if (key == "--envelope") {
      o->envelope_flights = std::atoi(v.c_str());
    } else if (key == "--seed") {
      o->seed = std::strtoull(v.c_str(), nullptr, 10);
    } else if (key == "--flight-s") {
      o->flight_s = std::atof(v.c_str());
    } else if (key == "--top") {
      o->top = std::atoi(v.c_str());
    } else if (key == "--threads") {
      o->threads = std::max(1, std::min(64, std::atoi(v.c_str())));
    } else if (key == "--out") {
      o->out = v;
    } else if (key == "--config-dir") {
      o->config_dir = v;
    } else {
      std::fprintf(stderr, "error_budget: unknown option %s\n%s", key.c_str(), kUsage);
      return false;
    }
  }
  if (o->worst_files.empty() && o->envelope_flights <= 0) {
    std::fprintf(stderr, "%s", kUsage);
    return false;
  }
  return true;
}

struct Flight {
  std::string name;
  ClosedLoopConfig config;
};

/// A falsify --out file as the flight it describes; false (message printed) on an error.
bool readWorst(const std::string& dir, const std::string& path, Flight* flight) {
  wrapper::FalsifierFlightFile file;
  std::vector<std::string> errors = wrapper::readFalsifierFlightFile(path, &file);
  if (errors.empty()) {
    errors = wrapper::loadClosedLoopConfig(dir, file.scenario, PilotProfile::kScript, 1,
                                           &flight->config);
  }
  for (const std::string& e : errors) std::fprintf(stderr, "error_budget: %s\n", e.c_str());
  if (!errors.empty()) return false;
  applyPerturbation(file.perturbation, &flight->config);
  flight->config = attackFlight(flight->config, file.attack, file.flight_s);
  flight->name = path.substr(path.find_last_of('/') + 1);
  return true;
}

/// Every --worst file as its flight; false (message printed) at the first that does not read.
bool readWorstFlights(const Options& o, std::vector<Flight>* worst) {
  for (const std::string& path : o.worst_files) {
    Flight f;
    if (!readWorst(o.config_dir, path, &f)) return false;
    worst->push_back(f);
  }
  return true;
}

/// Each worst flight again with the yaw stick held at zero, with the disturbance observer off,
/// and with the braking rate α doubled.
std::vector<Flight> ablationVariants(const std::vector<Flight>& worst) {
  std::vector<Flight> variants;
  for (const Flight& f : worst) {
    Flight yaw = f;
    yaw.name = f.name + ", yaw stick 0";
    for (StickSegment& s : yaw.config.pilot.script) s.yaw = 0.0;
    Flight observer = f;
    observer.name = f.name + ", observer off";
    observer.config.rectifier.braking.observer.time_constant_s = 0.0;
    Flight alpha = f;
    alpha.name = f.name + ", alpha x2";
    alpha.config.rectifier.braking.horizontal_rate_per_s *= 2.0;
    alpha.config.rectifier.braking.vertical_rate_per_s *= 2.0;
    variants.push_back(yaw);
    variants.push_back(observer);
    variants.push_back(alpha);
  }
  return variants;
}

/// The envelope run --envelope takes its flights from: every axis drawn at once in the box, tube
/// and obstacle scenes with every pilot; false (message printed) when a scene does not load.
bool envelopeSpec(const Options& o, EnvelopeSpec* spec) {
  spec->flights = o.envelope_flights;
  spec->flight_s = o.flight_s;
  spec->seed = o.seed;
  for (const std::string name : {"box", "tube", "obstacle"}) {
    EnvelopeScenario s;
    s.name = name;
    const std::vector<std::string> errors =
        wrapper::loadClosedLoopConfig(o.config_dir, name, PilotProfile::kExpert, 1, &s.nominal);
    for (const std::string& e : errors) std::fprintf(stderr, "error_budget: %s\n", e.c_str());
    if (!errors.empty()) return false;
    for (PilotProfile p : {PilotProfile::kWallPusher, PilotProfile::kNovice, PilotProfile::kCircler,
                           PilotProfile::kRammer, PilotProfile::kExpert, PilotProfile::kBangBang}) {
      s.pilots.push_back(EnvelopePilot{toString(p), p, {}, {}});
    }
    spec->scenarios.push_back(s);
  }
  return true;
}

/// The run's flights whose perturbation is inside the target envelope, named by their index,
/// scene and pilot.
std::vector<Flight> insideTargetFlights(const EnvelopeSpec& spec) {
  std::vector<Flight> flights;
  for (int i = 0; i < spec.flights; ++i) {
    Perturbation p;
    Flight f;
    f.config = envelopeFlightConfig(spec, i, &p);
    if (!insideTargetEnvelope(p)) continue;
    const EnvelopeScenario& s = spec.scenarios[i % spec.scenarios.size()];
    f.name =
        "envelope " + std::to_string(i) + " " + s.name + " " + toString(f.config.pilot.profile);
    flights.push_back(f);
  }
  return flights;
}

std::vector<FlightBudget> measureAll(const std::vector<Flight>& flights, int threads) {
  std::vector<FlightBudget> out(flights.size());
  std::atomic<std::size_t> next{0};
  std::atomic<int> done{0};
  std::mutex print;
  auto work = [&]() {
    for (std::size_t i = next++; i < flights.size(); i = next++) {
      out[i] = measureFlightBudget(flights[i].config);
      const int d = ++done;
      const std::lock_guard<std::mutex> lock(print);
      std::fprintf(stderr, "\r%5d / %zu flights   ", d, flights.size());
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  std::fprintf(stderr, "\n");
  return out;
}

/// A table's header: `head` and `rule` for its leading columns, then a column per source and δv.
std::string tableHeader(std::string head, std::string rule) {
  for (int c = 0; c < kBudgetSources; ++c) {
    head += std::string(" ") + budgetSourceName(static_cast<BudgetSource>(c)) + " |";
    rule += "---|";
  }
  return head + " δv [m/s] |\n" + rule + "---|\n";
}

/// The cells that close a row: each source, then δv (BudgetStats' column order).
std::string sourceCells(const std::array<double, kBudgetSources + 2>& values) {
  char cell[64];
  std::string cells;
  for (int c = 0; c < kBudgetSources; ++c) {
    std::snprintf(cell, sizeof(cell), " %+.2f |", values[c]);
    cells += cell;
  }
  std::snprintf(cell, sizeof(cell), " %+.3f |\n", values[kBudgetSources + 1]);
  return cells + cell;
}

/// A table of `flights` in the order `which` lists them: the depth of each one's deepest exit,
/// its ISSf estimate and the budget of the second before it.
std::string flightTable(const std::vector<Flight>& flights,
                        const std::vector<FlightBudget>& budgets, const std::vector<int>& which) {
  std::string t =
      tableHeader("| flight | depth [cm] | (e/α + δv)/k [cm] | e |", "|---|---|---|---|");
  for (int i : which) {
    const FlightBudget& b = budgets[i];
    char cell[64];
    std::snprintf(cell, sizeof(cell), "%.2f%s | %.2f | %+.2f |", 100.0 * b.deepest_m,
                  b.summary.crashed ? " CRASH" : "", 100.0 * b.predicted_depth_m,
                  b.before_deepest.mean[kBudgetSources]);
    t += "| " + flights[i].name + " (" + b.summary.deepest_barrier + ") | " + cell +
         sourceCells(b.before_deepest.mean);
  }
  return t;
}

/// 0, 1, …, n − 1.
std::vector<int> indicesUpTo(std::size_t n) {
  std::vector<int> indices(n);
  for (std::size_t i = 0; i < n; ++i) indices[i] = static_cast<int>(i);
  return indices;
}

/// `title`, then the table of every flight.
std::string flightSection(const std::string& title, const std::vector<Flight>& flights,
                          const std::vector<FlightBudget>& budgets) {
  return title + "\n\n" + flightTable(flights, budgets, indicesUpTo(flights.size())) + "\n";
}

/// Near-wall statistics over many flights' steps: mean, rms and 95th percentile per source.
std::string nearTable(const std::vector<const FlightBudget*>& flights, double near_m) {
  std::vector<BudgetStep> steps;
  std::vector<int> which;
  for (const FlightBudget* b : flights) {
    for (const BudgetStep& s : b->steps) {
      if (s.h_m < near_m) {
        which.push_back(static_cast<int>(steps.size()));
        steps.push_back(s);
      }
    }
  }
  const BudgetStats st = budgetStats(steps, which);
  std::string t = tableHeader("| within " + std::to_string(static_cast<int>(100 * near_m)) +
                                  " cm (" + std::to_string(st.steps) + " steps) | e |",
                              "|---|---|");
  const char* names[3] = {"mean", "rms", "p95"};
  const std::array<double, kBudgetSources + 2>* values[3] = {&st.mean, &st.rms, &st.p95};
  for (int r = 0; r < 3; ++r) {
    char cell[64];
    std::snprintf(cell, sizeof(cell), "| %s | %+.2f |", names[r], (*values[r])[kBudgetSources]);
    t += cell + sourceCells(*values[r]);
  }
  return t;
}

/// The envelope's section: how many flights exit by more than 2 cm and crash, the `top` deepest,
/// and the near-wall statistics of those exits.
std::string envelopeSection(const Options& o, const std::vector<Flight>& envelope,
                            const std::vector<FlightBudget>& budgets) {
  std::vector<int> order = indicesUpTo(envelope.size());
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return budgets[a].deepest_m > budgets[b].deepest_m; });
  const int shown = std::min<int>(o.top, static_cast<int>(envelope.size()));
  order.resize(std::max(0, shown));
  int crashes = 0;
  std::vector<const FlightBudget*> exits;
  for (const FlightBudget& b : budgets) {
    crashes += b.summary.crashed;
    if (b.deepest_m > 0.02) exits.push_back(&b);
  }
  char line[256];
  std::snprintf(line, sizeof(line),
                "Envelope seed %llu, the %zu of the first %d flights inside the target: %d exit "
                "by more than 2 cm, %d crash. The %d deepest:\n\n",
                static_cast<unsigned long long>(o.seed), envelope.size(), o.envelope_flights,
                static_cast<int>(exits.size()), crashes, shown);
  return line + flightTable(envelope, budgets, order) +
         "\nThe envelope's exits by more than 2 cm, near the barriers [m/s^2, outward]\n\n" +
         nearTable(exits, 0.1) + "\n";
}

/// Where the box scene's rectifier starts braking at 1 m/s; nothing when that scene does not load.
std::string brakingOnsetLine(const std::string& config_dir) {
  ClosedLoopConfig nominal;
  if (!wrapper::loadClosedLoopConfig(config_dir, "box", PilotProfile::kExpert, 1, &nominal)
           .empty()) {
    return "";
  }
  char line[128];
  std::snprintf(line, sizeof(line), "\nBraking onset at 1 m/s (%s): %.3f m before the wall\n",
                toString(nominal.rectifier.barrier_model), brakingOnset_m(nominal.rectifier, 1.0));
  return line;
}

/// Writes the report to `path` when one is given; false (message printed) when it cannot.
bool writeReport(const std::string& path, const std::string& report) {
  if (path.empty()) return true;
  const std::vector<std::string> errors = wrapper::writeTextFile(path, report);
  for (const std::string& e : errors) std::fprintf(stderr, "error_budget: %s\n", e.c_str());
  return errors.empty();
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (!parseOptions(argc, argv, &o)) return 1;
  std::vector<Flight> worst;
  if (!readWorstFlights(o, &worst)) return 1;

  std::string report;
  std::vector<const FlightBudget*> all;  // the worst and the envelope flights, not the ablations
  const std::vector<FlightBudget> worst_budget = measureAll(worst, o.threads);
  for (const FlightBudget& b : worst_budget) all.push_back(&b);
  if (!worst.empty()) {
    report += flightSection(
        "Falsifier worst flights: the mean of each source over the second before the deepest "
        "point [m/s^2, outward]",
        worst, worst_budget);
  }
  if (o.ablations && !worst.empty()) {
    const std::vector<Flight> variants = ablationVariants(worst);
    report += flightSection("Ablations of the falsifier's worst flights (the same sticks)",
                            variants, measureAll(variants, o.threads));
  }
  std::vector<FlightBudget> envelope_budget;
  if (o.envelope_flights > 0) {
    EnvelopeSpec spec;
    if (!envelopeSpec(o, &spec)) return 1;
    const std::vector<Flight> envelope = insideTargetFlights(spec);
    envelope_budget = measureAll(envelope, o.threads);
    for (const FlightBudget& b : envelope_budget) all.push_back(&b);
    report += envelopeSection(o, envelope, envelope_budget);
  }
  report += "Every flight above, near the barriers [m/s^2, outward]\n\n" + nearTable(all, 0.1);
  report += brakingOnsetLine(o.config_dir);

  std::printf("%s", report.c_str());
  return writeReport(o.out, report) ? 0 : 1;
}
