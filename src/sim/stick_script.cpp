// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/sim/stick_script.h"

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "cbf_teleop/sim/random.h"

namespace cbf_teleop {
namespace {

// −1, 0 or +1 with probability 1/3 each.
double ternary(std::mt19937_64* rng) { return std::floor(3.0 * uniform01(rng)) - 1.0; }

}  // namespace

std::vector<std::string> StickSegment::validate() const {
  std::vector<std::string> e;
  if (!(std::isfinite(duration_s) && duration_s > 0.0 && duration_s <= 60.0)) {
    e.emplace_back("duration_s: must be in (0, 60]");
  }
  auto stick = [&e](double x, double lo, const char* key) {
    if (!(std::isfinite(x) && x >= lo && x <= 1.0)) {
      e.push_back(std::string(key) + (lo < 0.0 ? ": must be in [-1, 1]" : ": must be in [0, 1]"));
    }
  };
  stick(roll, -1.0, "roll");
  stick(pitch, -1.0, "pitch");
  stick(yaw, -1.0, "yaw");
  stick(thrust, 0.0, "thrust");
  return e;
}

StickSegment drawBangBangSegment(std::mt19937_64* rng) {
  StickSegment s;
  s.duration_s = kBangBangMinHold_s + (kBangBangMaxHold_s - kBangBangMinHold_s) * uniform01(rng);
  s.roll = ternary(rng);
  s.pitch = ternary(rng);
  s.thrust = uniform01(rng);
  s.yaw = kBangBangYawStick * ternary(rng);
  return s;
}

// A fixed function of the pilot's seed, apart from its noise stream.
std::uint64_t bangBangSeed(std::uint64_t seed) { return seed ^ 0xB4A6B4A6B4A6B4A6ULL; }

std::vector<StickSegment> bangBangScript(std::uint64_t seed, double total_s) {
  std::mt19937_64 rng(bangBangSeed(seed));
  std::vector<StickSegment> script;
  double t = 0.0;
  do {
    script.push_back(drawBangBangSegment(&rng));
    t += script.back().duration_s;
  } while (std::isfinite(total_s) && t < total_s);
  return script;
}

}  // namespace cbf_teleop
