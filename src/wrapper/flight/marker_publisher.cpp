// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/flight/marker_publisher.h"

#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "cbf_teleop/wrapper/flight/markers.h"

namespace cbf_teleop {
namespace wrapper {

struct MarkerPublisher::Impl {
  Impl(double rate_hz, const std::string& frame) : throttle(rate_hz), world_frame(frame) {}

  ros::Publisher static_pub;  ///< ~markers_static, latched: the constraint set.
  ros::Publisher moving_pub;  ///< ~markers, latched: vehicle, trail, arrows, label.
  PublishThrottle throttle;
  std::string world_frame;
  ros::Duration lifetime;
  std::vector<NamedBarrier> barriers;  ///< The rectifier's list: names for the label.
  ConstraintMarkers constraints;
  std::vector<Highlight> pending;  ///< Worst state of each barrier since the last publication.
  PositionTrail trail;
  visualization_msgs::MarkerArray moving;
};

MarkerPublisher::MarkerPublisher(ros::NodeHandle& pnh, const std::string& world_frame,
                                 double rate_hz, const std::vector<ConstraintSpec>& constraints,
                                 const std::vector<NamedBarrier>& barriers)
    : impl_(std::make_shared<Impl>(rate_hz, world_frame)) {
  Impl& d = *impl_;
  // Moving parts live a few periods (at least 1 s), so they vanish if the node stops.
  const double period_s = std::isfinite(rate_hz) && rate_hz > 0.0 ? 1.0 / rate_hz : 1.0;
  d.lifetime = ros::Duration(std::max(1.0, 4.0 * period_s));
  // Stamp 0 = "the latest transform": latched geometry stays valid in any fixed frame.
  d.constraints = buildConstraintMarkers(constraints, barriers, world_frame, ros::Time(0));
  d.barriers = barriers;
  d.pending.assign(barriers.size(), Highlight::kNormal);
  d.moving.markers.reserve(5);
  d.static_pub = pnh.advertise<visualization_msgs::MarkerArray>("markers_static", 1, true);
  d.moving_pub = pnh.advertise<visualization_msgs::MarkerArray>("markers", 1, true);
  d.static_pub.publish(d.constraints.array);
}

void MarkerPublisher::update(const ros::Time& now, const VehicleState& state,
                             const RectifierResult* result, const SupervisorDecision& decision,
                             const Expertise& expertise) {
  Impl& d = *impl_;
  // The only work at the control rate: merging ≤ kMaxBarriers flags.
  accumulateHighlights(result, &d.pending);
  if (!d.throttle.ready(now.toSec())) return;

  if (decision.pose_fresh) d.trail.push(state.position_m);
  if (recolourConstraintMarkers(d.pending, &d.constraints)) {
    d.static_pub.publish(d.constraints.array);
  }
  std::fill(d.pending.begin(), d.pending.end(), Highlight::kNormal);

  buildMovingMarkers(d.world_frame, now, d.lifetime, state, result, decision, expertise, d.barriers,
                     d.trail, &d.moving);
  d.moving_pub.publish(d.moving);
}

}  // namespace wrapper
}  // namespace cbf_teleop
