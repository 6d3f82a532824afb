// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/sim/falsifier.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>
#include <thread>

#include "cbf_teleop/core/angles.h"
#include "cbf_teleop/sim/random.h"

namespace cbf_teleop {
namespace {

constexpr int kCoordinates = 5;          // Per segment: hold, roll, pitch, thrust, yaw.
constexpr int kOutageCoordinates = 2;    // Per outage: start, duration (or off).
constexpr double kOutageOffBelow = 0.2;  // A duration coordinate below this: no outage.

// Box–Muller on raw draws (std::normal_distribution differs between libraries).
double gaussian(std::mt19937_64* rng) {
  const double u1 = 1.0 - uniform01(rng);
  const double u2 = uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

double clamp01(double x) { return std::max(0.0, std::min(1.0, x)); }

int dimension(const FalsifierParams& p) {
  return kCoordinates * p.segments + kOutageCoordinates * p.outages;
}

std::vector<StickSegment> decodeScript(const std::vector<double>& x, const FalsifierParams& p) {
  std::vector<StickSegment> script(p.segments);
  for (int i = 0; i < p.segments; ++i) {
    const double* c = &x[kCoordinates * i];
    StickSegment& s = script[i];
    s.duration_s = p.min_segment_s + (p.max_segment_s - p.min_segment_s) * c[0];
    s.roll = 2.0 * c[1] - 1.0;
    s.pitch = 2.0 * c[2] - 1.0;
    s.thrust = c[3];
    s.yaw = p.yaw_max * (2.0 * c[4] - 1.0);
  }
  return script;
}

std::vector<MocapOutage> decodeOutages(const std::vector<double>& x, const FalsifierParams& p) {
  std::vector<MocapOutage> outages;
  for (int i = 0; i < p.outages; ++i) {
    const double* c = &x[kCoordinates * p.segments + kOutageCoordinates * i];
    if (c[1] < kOutageOffBelow) continue;
    MocapOutage o;
    o.start_s = kPilotFlightStart_s + p.flight_s * c[0];
    o.duration_s = p.min_outage_s + (p.max_outage_s - p.min_outage_s) * (c[1] - kOutageOffBelow) /
                                        (1.0 - kOutageOffBelow);
    outages.push_back(o);
  }
  return outages;
}

FalsifierAttack decode(const std::vector<double>& x, const FalsifierParams& p) {
  FalsifierAttack a;
  a.script = decodeScript(x, p);
  a.outages = decodeOutages(x, p);
  a.wall_relative = p.wall_relative;
  return a;
}

std::vector<double> randomPoint(std::mt19937_64* rng, const FalsifierParams& p, bool yawing) {
  std::vector<double> x(dimension(p));
  for (int i = 0; i < p.segments; ++i) {
    StickSegment s = drawBangBangSegment(rng);
    if (yawing) {
      const double magnitude =
          kSlammerMinYawStick + (kSlammerMaxYawStick - kSlammerMinYawStick) * uniform01(rng);
      s.yaw = uniform01(rng) < 0.5 ? -magnitude : magnitude;
      if (p.wall_relative) {  // Full into the wall, sliding along it one way or the other.
        s.roll = 1.0;
        s.pitch = s.pitch != 0.0 ? s.pitch : 1.0;
      }
    }
    double* c = &x[kCoordinates * i];
    c[0] = (s.duration_s - kBangBangMinHold_s) / (kBangBangMaxHold_s - kBangBangMinHold_s);
    c[1] = 0.5 * (s.roll + 1.0);
    c[2] = 0.5 * (s.pitch + 1.0);
    c[3] = s.thrust;
    c[4] = p.yaw_max > 0.0 ? clamp01(0.5 * (s.yaw / p.yaw_max + 1.0)) : 0.5;
  }
  for (int d = kCoordinates * p.segments; d < dimension(p); ++d) x[d] = uniform01(rng);
  return x;
}

std::uint64_t restartSeed(std::uint64_t seed, int restart) {
  // SplitMix64 of (seed, restart): independent streams per restart.
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * static_cast<std::uint64_t>(restart + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

}  // namespace

std::vector<std::string> FalsifierParams::validate() const {
  std::vector<std::string> e;
  auto in = [](double x, double lo, double hi) { return std::isfinite(x) && x >= lo && x <= hi; };
  if (!(segments >= 1 && segments <= 200)) e.emplace_back("segments: must be in [1, 200]");
  if (!(std::isfinite(min_segment_s) && min_segment_s > 0.0)) {
    e.emplace_back("min_segment_s: must be > 0");
  }
  if (!in(max_segment_s, min_segment_s, 60.0)) {
    e.emplace_back("max_segment_s: must be in [min_segment_s, 60]");
  }
  if (!(std::isfinite(flight_s) && flight_s > 0.0 && flight_s <= 600.0)) {
    e.emplace_back("flight_s: must be in (0, 600]");
  }
  if (!(budget >= 1)) e.emplace_back("budget: must be >= 1");
  if (!(population >= 2)) e.emplace_back("population: must be >= 2");
  if (!(generations >= 1)) e.emplace_back("generations: must be >= 1");
  if (!(std::isfinite(elite_fraction) && elite_fraction > 0.0 && elite_fraction <= 0.5)) {
    e.emplace_back("elite_fraction: must be in (0, 0.5]");
  }
  if (!(std::isfinite(smoothing) && smoothing > 0.0 && smoothing <= 1.0)) {
    e.emplace_back("smoothing: must be in (0, 1]");
  }
  if (!in(min_std, 0.0, 0.5)) e.emplace_back("min_std: must be in [0, 0.5]");
  if (!in(yaw_max, 0.0, 1.0)) e.emplace_back("yaw_max: must be in [0, 1]");
  if (!(outages >= 0 && outages <= 8)) e.emplace_back("outages: must be in [0, 8]");
  if (!(std::isfinite(min_outage_s) && min_outage_s > 0.0)) {
    e.emplace_back("min_outage_s: must be > 0");
  }
  if (!(in(max_outage_s, min_outage_s, 600.0) && max_outage_s <= flight_s)) {
    e.emplace_back("max_outage_s: must be in [min_outage_s, flight_s]");
  }
  if (!(threads >= 1 && threads <= 64)) e.emplace_back("threads: must be in [1, 64]");
  return e;
}

FlightScore scoreFlight(const FlightSummary& summary) {
  FlightScore s;
  for (const BarrierRecord& r : summary.barriers) {
    if (r.engaged && -r.min_h_m > s.score_m) {
      s.score_m = -r.min_h_m;
      s.barrier = r.name;
      s.time_s = r.min_h_time_s;
    }
  }
  s.depth_m = std::max(0.0, s.score_m);
  s.crashed = summary.crashed;
  s.crash = summary.crash;
  return s;
}

bool worseFlight(const FlightScore& a, const FlightScore& b) {
  if (a.crashed != b.crashed) return a.crashed;
  return a.score_m > b.score_m;
}

std::string formatFlightScore(const FlightScore& score) {
  char barrier[160];
  if (score.barrier.empty()) {
    std::snprintf(barrier, sizeof(barrier), "no barrier satisfied");
  } else {
    std::snprintf(barrier, sizeof(barrier), "%.2f cm %s %s at t = %.2f s",
                  100.0 * std::fabs(score.score_m), score.score_m > 0.0 ? "outside" : "inside",
                  score.barrier.c_str(), score.time_s);
  }
  if (score.crashed) return "CRASH: " + score.crash + "; deepest " + barrier;
  return std::string(barrier) + "; no crash";
}

ClosedLoopConfig attackFlight(const ClosedLoopConfig& base, const FalsifierAttack& attack,
                              double flight_s) {
  ClosedLoopConfig c = base;
  c.sim.mocap_outages.insert(c.sim.mocap_outages.end(), attack.outages.begin(),
                             attack.outages.end());
  c.pilot.profile = attack.wall_relative ? PilotProfile::kWallScript : PilotProfile::kScript;
  c.pilot.script = attack.script;
  c.duration_s = kPilotFlightStart_s + flight_s;
  c.pilot.duration_s = c.duration_s + 1.0;  // No landing within the flight.
  return c;
}

FalsifierResult falsify(const ClosedLoopConfig& base, const FalsifierParams& params,
                        const std::function<void(int, const FlightScore&)>& progress) {
  FalsifierResult result;
  if (!params.validate().empty()) return result;
  const int dim = dimension(params);
  const int per_restart = params.population * params.generations;
  const int restarts = (params.budget + per_restart - 1) / per_restart;
  std::vector<double> best_x;

  std::vector<std::vector<double>> population;
  std::vector<FlightScore> scores;
  auto evaluate = [&](int count) {
    scores.assign(count, FlightScore());
    auto work = [&](int first) {
      for (int i = first; i < count; i += params.threads) {
        scores[i] = scoreFlight(
            runClosedLoop(attackFlight(base, decode(population[i], params), params.flight_s)));
      }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < std::min(params.threads, count); ++t) pool.emplace_back(work, t);
    work(0);
    for (std::thread& t : pool) t.join();
  };

  for (int r = 0; r < restarts && result.flights < params.budget; ++r) {
    std::mt19937_64 rng(restartSeed(params.seed, r));
    std::vector<double> mean(dim, 0.5), std_dev(dim, 0.3);
    std::vector<double> restart_best_x;
    FlightScore restart_best;
    for (int g = 0; g < params.generations && result.flights < params.budget; ++g) {
      const int count = std::min(params.population, params.budget - result.flights);
      population.assign(count, std::vector<double>());
      for (int i = 0; i < count; ++i) {
        if (g == 0) {
          population[i] = randomPoint(&rng, params, i % 2 == 1);
        } else {
          population[i].resize(dim);
          for (int d = 0; d < dim; ++d) {
            population[i][d] = clamp01(mean[d] + std_dev[d] * gaussian(&rng));
          }
        }
      }
      evaluate(count);
      result.flights += count;

      std::vector<int> order(count);
      std::iota(order.begin(), order.end(), 0);
      std::stable_sort(order.begin(), order.end(),
                       [&](int a, int b) { return worseFlight(scores[a], scores[b]); });
      if (restart_best_x.empty() || worseFlight(scores[order[0]], restart_best)) {
        restart_best = scores[order[0]];
        restart_best_x = population[order[0]];
      }
      if (r == 0 && g == 0) result.first_generation_worst = scores[order[0]];
      if (best_x.empty() || worseFlight(restart_best, result.worst)) {
        result.worst = restart_best;
        best_x = restart_best_x;
      }
      if (progress) progress(result.flights, result.worst);

      // Fit the next generation to the elite and the restart's best so far.
      const int elite = std::max(1, static_cast<int>(std::lround(params.elite_fraction * count)));
      for (int d = 0; d < dim; ++d) {
        double sum = restart_best_x[d], sum2 = restart_best_x[d] * restart_best_x[d];
        for (int i = 0; i < elite; ++i) {
          const double v = population[order[i]][d];
          sum += v;
          sum2 += v * v;
        }
        const double m = sum / (elite + 1);
        const double sd = std::sqrt(std::max(0.0, sum2 / (elite + 1) - m * m));
        mean[d] = params.smoothing * m + (1.0 - params.smoothing) * mean[d];
        std_dev[d] =
            std::max(params.min_std, params.smoothing * sd + (1.0 - params.smoothing) * std_dev[d]);
      }
    }
    result.restart_worst.push_back(restart_best);
    ++result.restarts;
  }

  result.worst_attack = decode(best_x, params);
  // Fly the worst once more to see where it was.
  const double when = result.worst.time_s;
  runClosedLoop(attackFlight(base, result.worst_attack, params.flight_s),
                [&](const ClosedLoopStep& step) {
                  if (std::fabs(step.t_s - when) < 1e-9)
                    result.worst_position_m = step.truth->position_m;
                });
  return result;
}

}  // namespace cbf_teleop
