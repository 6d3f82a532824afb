// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <random>

namespace cbf_teleop {

/// Uniform in [0, 1) from the engine's top 53 bits. std::mt19937_64 is fully specified by the
/// standard and this conversion is ours, so the simulator, the pilots, the perturbations and the
/// falsifier draw the same numbers with every standard library (the algorithm of
/// std::uniform_real_distribution is the library's).
inline double uniform01(std::mt19937_64* rng) {
  return static_cast<double>((*rng)() >> 11) * 0x1.0p-53;
}

}  // namespace cbf_teleop
