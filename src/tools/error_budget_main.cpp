// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// error_budget: flies falsifier worst flights (falsify --out files) and envelope flights on the
// lock-step core closed loop and splits the rectifier's prediction error along the nearest
// barrier's normal by source (sim/error_budget.h), with the ablations: yaw stick held at zero,
// disturbance observer off, braking rate α doubled. Prints markdown tables (doc/error_budget.md).
//   Exit code 0: done, 1: error.
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "cbf_teleop/sim/envelope.h"
#include "cbf_teleop/sim/error_budget.h"
#include "cbf_teleop/sim/falsifier.h"
#include "cbf_teleop/wrapper/sim/config/closed_loop_config.h"
#include "cbf_teleop/wrapper/sim/config/harness_yaml.h"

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

std::string header(const char* first) {
  std::string h = std::string("| ") + first + " | depth [cm] | (e/α + δv)/k [cm] | e |";
  std::string rule = "|---|---|---|---|";
  for (int c = 0; c < kBudgetSources; ++c) {
    h += std::string(" ") + budgetSourceName(static_cast<BudgetSource>(c)) + " |";
    rule += "---|";
  }
  return h + " δv [m/s] |\n" + rule + "---|\n";
}

std::string row(const std::string& name, const FlightBudget& b) {
  char cell[64];
  std::string r = "| " + name + " | ";
  std::snprintf(cell, sizeof(cell), "%.2f%s | %.2f | %+.2f |", 100.0 * b.deepest_m,
                b.summary.crashed ? " CRASH" : "", 100.0 * b.predicted_depth_m,
                b.before_deepest.mean[kBudgetSources]);
  r += cell;
  for (int c = 0; c < kBudgetSources; ++c) {
    std::snprintf(cell, sizeof(cell), " %+.2f |", b.before_deepest.mean[c]);
    r += cell;
  }
  std::snprintf(cell, sizeof(cell), " %+.3f |\n", b.before_deepest.mean[kBudgetSources + 1]);
  return r + cell;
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
  std::string t = "| within " + std::to_string(static_cast<int>(100 * near_m)) + " cm (" +
                  std::to_string(st.steps) + " steps) | e |";
  std::string rule = "|---|---|";
  for (int c = 0; c < kBudgetSources; ++c) {
    t += std::string(" ") + budgetSourceName(static_cast<BudgetSource>(c)) + " |";
    rule += "---|";
  }
  t += " δv [m/s] |\n" + rule + "---|\n";
  const char* names[3] = {"mean", "rms", "p95"};
  const std::array<double, kBudgetSources + 2>* values[3] = {&st.mean, &st.rms, &st.p95};
  for (int r = 0; r < 3; ++r) {
    char cell[64];
    std::snprintf(cell, sizeof(cell), "| %s | %+.2f |", names[r], (*values[r])[kBudgetSources]);
    t += cell;
    for (int c = 0; c < kBudgetSources; ++c) {
      std::snprintf(cell, sizeof(cell), " %+.2f |", (*values[r])[c]);
      t += cell;
    }
    std::snprintf(cell, sizeof(cell), " %+.3f |\n", (*values[r])[kBudgetSources + 1]);
    t += cell;
  }
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> worst_files;
  std::string out, config_dir = CBF_TELEOP_CONFIG_DIR;
  bool ablations = false;
  int envelope_flights = 0, top = 10, threads = 1;
  double flight_s = 30.0;
  std::uint64_t seed = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string key = argv[i];
    if (key == "--ablations") {
      ablations = true;
      continue;
    }
    if (key == "-h" || key == "--help" || i + 1 >= argc) {
      std::fprintf(stderr, "%s", kUsage);
      return 1;
    }
    const std::string v = argv[++i];
    if (key == "--worst") {
      worst_files = wrapper::splitCommaList(v);
    } else if (key == "--envelope") {
      envelope_flights = std::atoi(v.c_str());
    } else if (key == "--seed") {
      seed = std::strtoull(v.c_str(), nullptr, 10);
    } else if (key == "--flight-s") {
      flight_s = std::atof(v.c_str());
    } else if (key == "--top") {
      top = std::atoi(v.c_str());
    } else if (key == "--threads") {
      threads = std::max(1, std::min(64, std::atoi(v.c_str())));
    } else if (key == "--out") {
      out = v;
    } else if (key == "--config-dir") {
      config_dir = v;
    } else {
      std::fprintf(stderr, "error_budget: unknown option %s\n%s", key.c_str(), kUsage);
      return 1;
    }
  }
  if (worst_files.empty() && envelope_flights <= 0) {
    std::fprintf(stderr, "%s", kUsage);
    return 1;
  }

  std::string report;
  std::vector<const FlightBudget*> all;
  std::vector<Flight> worst;
  for (const std::string& path : worst_files) {
    Flight f;
    if (!readWorst(config_dir, path, &f)) return 1;
    worst.push_back(f);
  }
  std::vector<FlightBudget> worst_budget = measureAll(worst, threads);
  if (!worst.empty()) {
    report +=
        "Falsifier worst flights: the mean of each source over the second before the deepest "
        "point [m/s^2, outward]\n\n" +
        header("flight");
    for (std::size_t i = 0; i < worst.size(); ++i) {
      report += row(worst[i].name + " (" + worst_budget[i].summary.deepest_barrier + ")",
                    worst_budget[i]);
      all.push_back(&worst_budget[i]);
    }
    report += "\n";
  }

  std::vector<FlightBudget> ablation_budget;
  if (ablations && !worst.empty()) {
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
    ablation_budget = measureAll(variants, threads);
    report += "Ablations of the falsifier's worst flights (the same sticks)\n\n" + header("flight");
    for (std::size_t i = 0; i < variants.size(); ++i) {
      report += row(variants[i].name + " (" + ablation_budget[i].summary.deepest_barrier + ")",
                    ablation_budget[i]);
    }
    report += "\n";
  }

  std::vector<FlightBudget> envelope_budget;
  std::vector<Flight> envelope;
  if (envelope_flights > 0) {
    EnvelopeSpec spec;
    spec.flights = envelope_flights;
    spec.flight_s = flight_s;
    spec.seed = seed;
    for (const std::string name : {"box", "tube", "obstacle"}) {
      EnvelopeScenario s;
      s.name = name;
      const std::vector<std::string> errors =
          wrapper::loadClosedLoopConfig(config_dir, name, PilotProfile::kExpert, 1, &s.nominal);
      for (const std::string& e : errors) std::fprintf(stderr, "error_budget: %s\n", e.c_str());
      if (!errors.empty()) return 1;
      for (PilotProfile p :
           {PilotProfile::kWallPusher, PilotProfile::kNovice, PilotProfile::kCircler,
            PilotProfile::kRammer, PilotProfile::kExpert, PilotProfile::kBangBang}) {
        s.pilots.push_back(EnvelopePilot{toString(p), p, {}});
      }
      spec.scenarios.push_back(s);
    }
    for (int i = 0; i < envelope_flights; ++i) {
      Perturbation p;
      Flight f;
      f.config = envelopeFlightConfig(spec, i, &p);
      if (!insideTargetEnvelope(p)) continue;
      const EnvelopeScenario& s = spec.scenarios[i % spec.scenarios.size()];
      f.name =
          "envelope " + std::to_string(i) + " " + s.name + " " + toString(f.config.pilot.profile);
      envelope.push_back(f);
    }
    envelope_budget = measureAll(envelope, threads);
    std::vector<int> order(envelope.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
      return envelope_budget[a].deepest_m > envelope_budget[b].deepest_m;
    });
    int exits = 0, crashes = 0;
    std::vector<const FlightBudget*> exit_budgets;
    for (const FlightBudget& b : envelope_budget) {
      all.push_back(&b);
      crashes += b.summary.crashed;
      if (b.deepest_m > 0.02) {
        ++exits;
        exit_budgets.push_back(&b);
      }
    }
    char line[256];
    std::snprintf(line, sizeof(line),
                  "Envelope seed %llu, the %zu of the first %d flights inside the target: %d exit "
                  "by more than 2 cm, %d crash. The %d deepest:\n\n",
                  static_cast<unsigned long long>(seed), envelope.size(), envelope_flights, exits,
                  crashes, std::min<int>(top, static_cast<int>(envelope.size())));
    report += line + header("flight");
    for (int k = 0; k < top && k < static_cast<int>(order.size()); ++k) {
      const int i = order[k];
      report += row(envelope[i].name + " (" + envelope_budget[i].summary.deepest_barrier + ")",
                    envelope_budget[i]);
    }
    report += "\nThe envelope's exits by more than 2 cm, near the barriers [m/s^2, outward]\n\n" +
              nearTable(exit_budgets, 0.1) + "\n";
  }
  report += "Every flight above, near the barriers [m/s^2, outward]\n\n" + nearTable(all, 0.1);
  ClosedLoopConfig nominal;
  if (wrapper::loadClosedLoopConfig(config_dir, "box", PilotProfile::kExpert, 1, &nominal)
          .empty()) {
    char line[128];
    std::snprintf(line, sizeof(line), "\nBraking onset at 1 m/s (%s): %.3f m before the wall\n",
                  toString(nominal.rectifier.barrier_model),
                  brakingOnset_m(nominal.rectifier, 1.0));
    report += line;
  }

  std::printf("%s", report.c_str());
  if (!out.empty()) {
    std::ofstream f(out);
    f << report;
    if (!f) {
      std::fprintf(stderr, "error_budget: cannot write %s\n", out.c_str());
      return 1;
    }
  }
  return 0;
}
