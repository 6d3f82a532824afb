// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <Eigen/Core>

#include "cbf_teleop/core/attitude_map.h"

namespace cbf_teleop {

/// The expertise metric of eq. (21), expertise = ∫ ‖û − u‖² dt / (t₂ − t₁), per channel and on
/// the acceleration. Smaller is better: an expert is never overridden and scores 0.
struct Expertise {
  double roll_rad2 = 0.0;           ///< Roll channel [rad²].
  double pitch_rad2 = 0.0;          ///< Pitch channel [rad²].
  double thrust_n2 = 0.0;           ///< Collective thrust channel [N²].
  double acceleration_m2ps4 = 0.0;  ///< eq. (21) on u, û of eq. (8)/(11) [(m/s²)²].
  double duration_s = 0.0;          ///< t₂ − t₁.
};

/// Integrates eq. (21) over samples at their true time steps, zero-order hold: the difference
/// of sample k counts from t_k to t_{k+1}. The first sample starts the interval (t₁), the latest
/// ends it (t₂). No allocation.
class ExpertiseAccumulator {
 public:
  void reset() { *this = ExpertiseAccumulator(); }

  /// Adds the sample at t_s [s]. Returns false (and ignores it) when t_s is not later than the
  /// previous sample's or any value is not finite.
  bool add(double t_s, const AttitudeThrust& pilot, const AttitudeThrust& rectified,
           const Eigen::Vector3d& u_mps2, const Eigen::Vector3d& u_hat_mps2);

  /// The running value; all zero before two samples.
  Expertise value() const;

 private:
  bool started_ = false;
  double t_first_s_ = 0.0;
  double t_last_s_ = 0.0;
  Expertise last_squares_;  ///< Squared differences of the latest sample (duration unused).
  Expertise integral_;      ///< ∫ of the squared differences (duration unused).
};

}  // namespace cbf_teleop
