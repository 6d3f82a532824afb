// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// falsify: searches stick sequences for the deepest exit from a scenario's safe set on the
// lock-step core closed loop (core/falsifier.h) with the package's configuration files, prints
// the worst flight and writes it to a YAML file that `falsify --replay`, `envelope --scripts` and
// `sim.launch pilot:=script script_file:=FILE` fly again. README: "Falsifier and envelope".
//   Exit code 0: done (or replayed to the recorded score), 1: error, 2: the replay differed.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "cbf_teleop/sim/falsifier.h"
#include "cbf_teleop/wrapper/flight/config.h"
#include "cbf_teleop/wrapper/sim/closed_loop_config.h"

namespace {

using namespace cbf_teleop;

constexpr char kUsage[] =
    "usage: falsify --scenario box|tube|obstacle [--budget N] [--seed S] [--flight-s T]\n"
    "               [--segments K] [--population P] [--generations G] [--threads N]\n"
    "               [--perturbation-seed S] [--out FILE.yaml] [--config-dir DIR]\n"
    "       falsify --replay FILE.yaml [--config-dir DIR]\n"
    "Searches piecewise-constant sticks (segments of 0.3-2 s) for the deepest exit from the\n"
    "scenario's safe set, cross-entropy with seeded restarts, on the lock-step closed loop of\n"
    "the configuration in DIR (default: this package's config/).\n"
    "  --budget 2000 flights, --seed 1, --flight-s 15 (after the 5.5 s takeoff), --segments 12,\n"
    "  --population 40, --generations 10 per restart, --threads 1\n"
    "  --perturbation-seed S  fly every flight under drawPerturbation(S, the safety\n"
    "                         envelope's ranges) (default: nominal)\n"
    "  --out FILE   the worst flight (scenario, perturbation, sticks) as YAML\n"
    "  --replay F   fly F's sticks again and compare with its recorded score\n";

struct Arguments {
  std::string scenario, out, replay;
  std::string config_dir = CBF_TELEOP_CONFIG_DIR;
  FalsifierParams params;
  bool perturbed = false;
  std::uint64_t perturbation_seed = 0;
};

bool parse(int argc, char** argv, Arguments* a) {
  for (int i = 1; i < argc; ++i) {
    const std::string key = argv[i];
    if (key == "-h" || key == "--help") return false;
    if (i + 1 >= argc) {
      std::fprintf(stderr, "falsify: %s needs a value\n", key.c_str());
      return false;
    }
    const std::string v = argv[++i];
    if (key == "--scenario") {
      a->scenario = v;
    } else if (key == "--budget") {
      a->params.budget = std::atoi(v.c_str());
    } else if (key == "--seed") {
      a->params.seed = std::strtoull(v.c_str(), nullptr, 10);
    } else if (key == "--flight-s") {
      a->params.flight_s = std::atof(v.c_str());
    } else if (key == "--segments") {
      a->params.segments = std::atoi(v.c_str());
    } else if (key == "--population") {
      a->params.population = std::atoi(v.c_str());
    } else if (key == "--generations") {
      a->params.generations = std::atoi(v.c_str());
    } else if (key == "--threads") {
      a->params.threads = std::atoi(v.c_str());
    } else if (key == "--perturbation-seed") {
      a->perturbed = true;
      a->perturbation_seed = std::strtoull(v.c_str(), nullptr, 10);
    } else if (key == "--out") {
      a->out = v;
    } else if (key == "--replay") {
      a->replay = v;
    } else if (key == "--config-dir") {
      a->config_dir = v;
    } else {
      std::fprintf(stderr, "falsify: unknown option %s\n", key.c_str());
      return false;
    }
  }
  return !a->scenario.empty() || !a->replay.empty();
}

/// The nominal flight of `scenario` under `p`; false (errors printed) if the files do not load.
bool flight(const std::string& dir, const std::string& scenario, const Perturbation& p,
            ClosedLoopConfig* c) {
  const std::vector<std::string> errors =
      wrapper::loadClosedLoopConfig(dir, scenario, PilotProfile::kScript, 1, c);
  for (const std::string& e : errors) std::fprintf(stderr, "falsify: %s\n", e.c_str());
  if (!errors.empty()) return false;
  applyPerturbation(p, c);
  return true;
}

void printScore(const char* what, const FlightScore& s, const Eigen::Vector3d* where) {
  // The barrier's value, without the crash bonus: past the zero set it is the depth.
  const double h_m = -(s.crashed ? s.score_m - kCrashScore_m : s.score_m);
  std::printf("%s: %.2f cm %s %s at t = %.2f s (%.2f s after the takeoff)", what,
              100.0 * std::fabs(h_m), h_m < 0.0 ? "outside" : "inside", s.barrier.c_str(), s.time_s,
              s.time_s - kPilotFlightStart_s);
  if (where != nullptr)
    std::printf(", at (%.3f, %.3f, %.3f) m", where->x(), where->y(), where->z());
  std::printf("%s%s\n", s.crashed ? "; CRASH: " : "; no crash", s.crash.c_str());
}

int replay(const Arguments& a) {
  wrapper::FalsifierFlightFile file;
  const std::vector<std::string> errors = wrapper::readFalsifierFlightFile(a.replay, &file);
  for (const std::string& e : errors) std::fprintf(stderr, "falsify: %s\n", e.c_str());
  if (!errors.empty()) return 1;
  const std::string& scenario = file.scenario;
  const double flight_s = file.flight_s;
  const double score_m = file.score_m;
  const Perturbation& p = file.perturbation;
  const std::vector<StickSegment>& script = file.script;
  ClosedLoopConfig c;
  if (!flight(a.config_dir, scenario, p, &c)) return 1;
  const FlightScore s = scoreFlight(runClosedLoop(scriptedFlight(c, script, flight_s)));
  std::printf("falsify: replayed %s (%s, %zu segments, %s)\n", a.replay.c_str(), scenario.c_str(),
              script.size(), p.format().c_str());
  printScore("replay", s, nullptr);
  if (s.score_m != score_m) {
    std::printf("falsify: the replay differs from the recorded %.6f m (another build or config?)\n",
                score_m);
    return 2;
  }
  std::printf("falsify: same as recorded\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Arguments a;
  if (!parse(argc, argv, &a)) {
    std::fprintf(stderr, "%s", kUsage);
    return 1;
  }
  if (!a.replay.empty()) return replay(a);
  const std::vector<std::string> bad = a.params.validate();
  for (const std::string& e : bad) std::fprintf(stderr, "falsify: %s\n", e.c_str());
  if (!bad.empty()) return 1;
  const Perturbation p =
      a.perturbed ? drawPerturbation(a.perturbation_seed, safetyEnvelopeRanges()) : Perturbation();
  ClosedLoopConfig c;
  if (!flight(a.config_dir, a.scenario, p, &c)) return 1;
  std::printf("falsify: %s, %d flights of %.1f s after the takeoff, seed %llu, %s%s\n",
              a.scenario.c_str(), a.params.budget, a.params.flight_s,
              static_cast<unsigned long long>(a.params.seed),
              a.perturbed ? "perturbed: " : "nominal: ", p.format().c_str());
  const auto start = std::chrono::steady_clock::now();
  const FalsifierResult r = falsify(c, a.params, [&](int flights, const FlightScore& best) {
    std::fprintf(stderr, "\r%5d flights, worst so far %.2f cm (%s)   ", flights,
                 100.0 * best.depth_m, best.barrier.c_str());
  });
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(stderr, "\n");
  std::printf("falsify: %d flights in %.1f s wall (%.1f flights/s), %d restarts\n", r.flights,
              wall_s, r.flights / wall_s, r.restarts);
  printScore("worst", r.worst, &r.worst_position_m);
  std::printf("best of each restart [cm]:");
  for (double b : r.restart_best_score_m) std::printf(" %.2f", 100.0 * b);
  std::printf("\nbest of the first %d random bang_bang flights: %.2f cm\n", a.params.population,
              100.0 * r.first_generation_best_m);
  if (a.out.empty()) return 0;

  YAML::Emitter y;
  y.SetDoublePrecision(17);
  y << YAML::Comment(
      "falsify: replay with `falsify --replay FILE`, or fly it in ROS with "
      "`roslaunch cbf_teleop sim.launch scenario:=" +
      a.scenario + " pilot:=script script_file:=FILE`");
  y << YAML::BeginMap << YAML::Key << "falsifier" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "scenario" << YAML::Value << a.scenario;
  y << YAML::Key << "seed" << YAML::Value << a.params.seed;
  y << YAML::Key << "budget" << YAML::Value << a.params.budget;
  y << YAML::Key << "flight_s" << YAML::Value << a.params.flight_s;
  y << YAML::Key << "score_m" << YAML::Value << r.worst.score_m;
  y << YAML::Key << "depth_m" << YAML::Value << r.worst.depth_m;
  y << YAML::Key << "barrier" << YAML::Value << r.worst.barrier;
  y << YAML::Key << "time_s" << YAML::Value << r.worst.time_s;
  y << YAML::Key << "position_m" << YAML::Value << YAML::Flow << YAML::BeginSeq
    << r.worst_position_m.x() << r.worst_position_m.y() << r.worst_position_m.z() << YAML::EndSeq;
  y << YAML::Key << "crash" << YAML::Value << r.worst.crash;
  y << YAML::Key << "perturbation" << YAML::Value;
  wrapper::emitPerturbation(p, &y);
  y << YAML::EndMap;
  y << YAML::Key << "pilot" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "profile" << YAML::Value << "script";
  y << YAML::Key << "script" << YAML::Value;
  wrapper::emitStickScript(r.worst_script, &y);
  y << YAML::EndMap << YAML::EndMap;
  std::ofstream file(a.out);
  file << y.c_str() << "\n";
  if (!file) {
    std::fprintf(stderr, "falsify: cannot write %s\n", a.out.c_str());
    return 1;
  }
  std::printf("wrote %s\n", a.out.c_str());
  return 0;
}
