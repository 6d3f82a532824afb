// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <ros/ros.h>

#include <memory>
#include <string>
#include <vector>

#include "cbf_teleop/core/constraint_set.h"
#include "cbf_teleop/core/expertise.h"
#include "cbf_teleop/core/flight_supervisor.h"
#include "cbf_teleop/core/rectifier.h"

namespace cbf_teleop {
namespace wrapper {

/// Publishes the rviz markers (visualization_msgs/MarkerArray, frame `world_frame`) on two
/// latched topics, so that an rviz started late gets everything at once and no marker is drawn
/// twice:
///  * `~markers_static`: the constraint set (namespaces "constraints/<name>", see markers.h),
///    built and published once at construction. It is re-published (whole, latched) only from
///    an update() at which a constraint's highlight changed: a barrier active in the QP (amber)
///    or violated (red) in any control step since the previous publication.
///  * `~markers`: the moving parts (namespaces "vehicle", "trail", "u_pilot", "u_rectified",
///    "label"), at `rate_hz` (the marker_rate_hz parameter, 1–60 Hz), never at the control rate:
///    update() merges the barrier flags at every call and builds markers only at rate_hz.
///    Arrows are 0.1 m per m/s² (kArrowScaleMPerMps2); the moving parts have a lifetime of
///    max(1 s, 4/rate_hz), so they vanish from rviz when the node stops.
/// The geometry comes from the pure builders of markers.h.
class MarkerPublisher {
 public:
  /// Advertises both topics and publishes the constraint set. Preconditions: rate_hz > 0 (else
  /// 1 Hz), `barriers` = buildBarriers(constraints, …).
  MarkerPublisher(ros::NodeHandle& pnh, const std::string& world_frame, double rate_hz,
                  const std::vector<ConstraintSpec>& constraints,
                  const std::vector<NamedBarrier>& barriers);

  /// Called every control step with `now` (the step's time, not read from a clock here);
  /// publishes on average rate_hz times per second of `now` (PublishThrottle).
  /// `result` is null when the rectifier did not run this step.
  void update(const ros::Time& now, const VehicleState& state, const RectifierResult* result,
              const SupervisorDecision& decision, const Expertise& expertise);

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

}  // namespace wrapper
}  // namespace cbf_teleop
