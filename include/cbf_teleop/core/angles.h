// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

namespace cbf_teleop {

/// π, and the factors between degrees (parameter files, messages, logs) and radians (all
/// computation). M_PI is POSIX, not standard C++; this is the same double.
constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;
constexpr double kRadToDeg = 180.0 / kPi;

}  // namespace cbf_teleop
