// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// falsify: searches stick sequences for the deepest exit from a scenario's safe set on the
// lock-step core closed loop (core/falsifier.h) with the package's configuration files, prints
// the worst flight and writes it to a YAML file that `falsify --replay`, `envelope --scripts` and
// `sim.launch pilot:=script script_file:=FILE` fly again. doc/adversaries.md.
//   Exit code 0: done (or replayed to the recorded score), 1: error, 2: the replay differed.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include "cbf_teleop/sim/falsifier.h"
#include "cbf_teleop/wrapper/flight/config/yaml_files.h"
#include "cbf_teleop/wrapper/flight/config/yaml_reader.h"
#include "cbf_teleop/wrapper/sim/config/closed_loop_config.h"
#include "cbf_teleop/wrapper/sim/config/harness_yaml.h"
#include "cbf_teleop/wrapper/sim/text_file.h"

namespace {

using namespace cbf_teleop;

constexpr char kUsage[] =
    "usage: falsify --scenario box|tube|obstacle [--budget N] [--seed S] [--flight-s T]\n"
    "               [--segments K] [--outages N] [--population P] [--generations G]\n"
    "               [--threads N] [--wall-relative 0|1]\n"
    "               [--perturbation-seed S] [--ranges target|safety] [--out FILE.yaml]\n"
    "               [--config-dir DIR]\n"
    "       falsify --replay FILE.yaml [--config-dir DIR]\n"
    "Searches piecewise-constant sticks (segments of 0.3-2 s) and mocap outages (0.1-0.5 s)\n"
    "for the worst flight in the scenario's safe set (a crash, else the deepest exit),\n"
    "cross-entropy with seeded restarts, on the lock-step closed loop of the configuration in\n"
    "DIR (default: this package's config/).\n"
    "  --budget 2000 flights, --seed 1, --flight-s 15 (after the 5.5 s takeoff), --segments 12,\n"
    "  --outages 2 (0: none), --wall-relative 0 (1: roll and pitch read into and along the\n"
    "  nearest wall: slides, the yawing slammer's way),\n"
    "  --population 40, --generations 10 per restart, --threads 1\n"
    "  --perturbation-seed S  fly every flight under the perturbation drawn with seed S from\n"
    "                         --ranges (default: nominal)\n"
    "  --ranges R   target (default): the target envelope, every draw inside it; safety: the\n"
    "               safety envelope's, to 60 ms of mocap latency and 0.5 m/s^2 of wind\n"
    "  --out FILE   the worst flight (scenario, perturbation, sticks) as YAML\n"
    "  --replay F   fly F's sticks again and compare with its recorded score\n";

struct Arguments {
  std::string scenario, out, replay;
  std::string config_dir = CBF_TELEOP_CONFIG_DIR;
  FalsifierParams params;
  bool perturbed = false;
  bool safety_ranges = false;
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
    } else if (key == "--wall-relative") {
      a->params.wall_relative = v == "1" || v == "true";
    } else if (key == "--outages") {
      a->params.outages = std::atoi(v.c_str());
    } else if (key == "--threads") {
      a->params.threads = std::atoi(v.c_str());
    } else if (key == "--perturbation-seed") {
      a->perturbed = true;
      a->perturbation_seed = std::strtoull(v.c_str(), nullptr, 10);
    } else if (key == "--ranges") {
      if (v != "target" && v != "safety") {
        std::fprintf(stderr, "falsify: --ranges must be target or safety, not %s\n", v.c_str());
        return false;
      }
      a->safety_ranges = v == "safety";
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
  std::printf("%s: %s", what, formatFlightScore(s).c_str());
  if (where != nullptr && !s.barrier.empty()) {
    std::printf(" (%.2f s after the takeoff, at (%.3f, %.3f, %.3f) m)",
                s.time_s - kPilotFlightStart_s, where->x(), where->y(), where->z());
  }
  std::printf("\n");
}

/// ", mocap lost at 7.31 s for 0.24 s, ..." or "".
std::string describe(const std::vector<MocapOutage>& outages) {
  std::string out;
  for (const MocapOutage& o : outages) {
    char text[96];
    std::snprintf(text, sizeof(text), ", mocap lost at %.2f s for %.2f s", o.start_s, o.duration_s);
    out += text;
  }
  return out;
}

int replay(const Arguments& a) {
  wrapper::FalsifierFlightFile file;
  const std::vector<std::string> errors = wrapper::readFalsifierFlightFile(a.replay, &file);
  for (const std::string& e : errors) std::fprintf(stderr, "falsify: %s\n", e.c_str());
  if (!errors.empty()) return 1;
  const std::string& scenario = file.scenario;
  const double flight_s = file.flight_s;
  const double score_m = file.score_m;
  const bool crashed = file.crashed;
  const Perturbation& p = file.perturbation;
  const FalsifierAttack& attack = file.attack;
  ClosedLoopConfig c;
  if (!flight(a.config_dir, scenario, p, &c)) return 1;
  const FlightScore s = scoreFlight(runClosedLoop(attackFlight(c, attack, flight_s)));
  std::printf("falsify: replayed %s (%s, %zu %s segments, %s%s)\n", a.replay.c_str(),
              scenario.c_str(), attack.script.size(), attack.wall_relative ? "wall" : "stick",
              p.format().c_str(), describe(attack.outages).c_str());
  printScore("replay", s, nullptr);
  if (s.score_m != score_m || s.crashed != crashed) {
    std::printf(
        "falsify: the replay differs from the recorded %.6f m, %s (another build or config?)\n",
        score_m, crashed ? "a crash" : "no crash");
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
  const PerturbationRanges ranges =
      a.safety_ranges ? safetyEnvelopeRanges() : targetEnvelopeRanges();
  const Perturbation p =
      a.perturbed ? drawPerturbation(a.perturbation_seed, ranges) : Perturbation();
  ClosedLoopConfig c;
  if (!flight(a.config_dir, a.scenario, p, &c)) return 1;
  std::printf("falsify: %s, %d flights of %.1f s after the takeoff, seed %llu, %s%s%s\n",
              a.scenario.c_str(), a.params.budget, a.params.flight_s,
              static_cast<unsigned long long>(a.params.seed),
              a.perturbed ? "perturbed: " : "nominal: ", p.format().c_str(),
              insideTargetEnvelope(p) ? " (inside the target)" : " (outside the target)");
  const auto start = std::chrono::steady_clock::now();
  const FalsifierResult r = falsify(c, a.params, [&](int flights, const FlightScore& best) {
    std::fprintf(stderr, "\r%5d flights, worst so far: %s   ", flights,
                 formatFlightScore(best).c_str());
  });
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(stderr, "\n");
  std::printf("falsify: %d flights in %.1f s wall (%.1f flights/s), %d restarts\n", r.flights,
              wall_s, r.flights / wall_s, r.restarts);
  printScore("worst", r.worst, &r.worst_position_m);
  if (!r.worst_attack.outages.empty()) {
    std::printf("worst flight's outages:%s\n", describe(r.worst_attack.outages).substr(1).c_str());
  }
  for (std::size_t i = 0; i < r.restart_worst.size(); ++i) {
    std::printf("restart %zu: %s\n", i + 1, formatFlightScore(r.restart_worst[i]).c_str());
  }
  std::printf("the first %d random flights (bang_bang, half of them yawing): %s\n",
              a.params.population, formatFlightScore(r.first_generation_worst).c_str());
  if (a.out.empty()) return 0;

  YAML::Emitter y;
  y.SetDoublePrecision(17);
  y << YAML::Comment(
      "falsify: replay with `falsify --replay FILE`, or fly its sticks in ROS (without the "
      "perturbation and the mocap outages) with `roslaunch cbf_teleop sim.launch scenario:=" +
      a.scenario + " pilot:=" +
      toString(a.params.wall_relative ? PilotProfile::kWallScript : PilotProfile::kScript) +
      " script_file:=FILE`");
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
  y << YAML::Key << "mocap_outages" << YAML::Value;
  wrapper::emitMocapOutages(r.worst_attack.outages, &y);
  y << YAML::EndMap;
  y << YAML::Key << "pilot" << YAML::Value;
  wrapper::emitFalsifierPilot(r.worst_attack, &y);
  y << YAML::EndMap;
  const std::vector<std::string> errors =
      wrapper::writeTextFile(a.out, std::string(y.c_str()) + "\n");
  for (const std::string& e : errors) std::fprintf(stderr, "falsify: %s\n", e.c_str());
  if (!errors.empty()) return 1;
  std::printf("wrote %s\n", a.out.c_str());
  return 0;
}
