// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <ros/duration.h>
#include <ros/time.h>
#include <std_msgs/ColorRGBA.h>
#include <visualization_msgs/Marker.h>
#include <visualization_msgs/MarkerArray.h>

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

#include "cbf_teleop/core/constraint_set.h"
#include "cbf_teleop/core/expertise.h"
#include "cbf_teleop/core/flight_supervisor.h"
#include "cbf_teleop/core/rectifier.h"

namespace cbf_teleop {
namespace wrapper {

// Pure builders of the rviz markers of rectifier_node (see MarkerPublisher for the topics).
// Nothing here publishes or reads a clock: frames, stamps and lifetimes are arguments. All
// positions are in the world frame given [m]; every marker has an identity orientation.
//
// Namespaces and ids (stable: the same input gives the same ns/id in the same order):
//
//   constraint "<name>"  ns "constraints/<name>" (a second constraint with the same name gets
//                        "constraints/<name>#<index in the list>")
//     box                id 0 edges (LINE_LIST, 12 edges); ids 1..6 faces (TRIANGLE_LIST, two
//                        triangles each) x_min, x_max, y_min, y_max, z_min, z_max
//     tube               id 0 inner and 1 outer cylinder side (TRIANGLE_LIST), 2 bottom and
//                        3 top annulus (TRIANGLE_LIST), 4/5 inner/outer ring at z_min and 6/7
//                        inner/outer ring at z_max (LINE_STRIP, closed)
//     super-ellipsoid    id 0 physical surface (half extents, no clearance; opaque grey with
//                        baked shading in per-face colours), 1 safety surface h = 0 (half
//                        extents + clearance; translucent)
//     half-space         id 0 square patch (TRIANGLE_LIST, kHalfSpacePatchSizeM wide, centred at
//                        the plane's point nearest the origin), 1 its outline (LINE_STRIP), 2 the
//                        normal into the safe side (ARROW, kHalfSpaceNormalLengthM)
//     sphere             id 0 SPHERE (keep-in green, keep-out raspberry)
//     other (speed limit) no markers: its barrier's state is listed in the label
//   moving parts         ns "vehicle", "trail", "u_pilot", "u_rectified", "label", id 0 each.
//
// Colours of constraint markers follow the state of the barriers they draw (a box face its own
// half-space, the box edges all six, a tube ring and cap its floor or ceiling, …): the normal
// colour; highlighted in amber (kActiveColour, more opaque) when a barrier's row is in the QP's
// active set; red (kViolatedColour) when a barrier is violated (engaged and h < 0). Violated
// wins over active. The physical obstacle surface is never recoloured: it is the real object,
// its safety surface is the constraint.

/// Length of the u and û arrows per acceleration [m per m/s²]: 1 m/s² draws 0.1 m (the 30° tilt
/// limit, g·tan 30° = 5.7 m/s², draws 0.57 m).
constexpr double kArrowScaleMPerMps2 = 0.1;
/// Diameter of the vehicle's SPHERE [m].
constexpr double kVehicleDiameterM = 0.1;
/// Height of the label above the vehicle [m] and of its text [m].
constexpr double kLabelOffsetM = 0.25;
constexpr double kLabelTextHeightM = 0.05;
/// Trail: positions kept (the latest ones) and the least distance [m] between two of them, so
/// a hovering vehicle does not fill the ring with one point.
constexpr int kTrailCapacity = 200;
constexpr double kTrailMinSpacingM = 0.005;
/// Tessellation: segments of every circle (tube), and latitude/longitude segments of the
/// super-ellipsoid meshes.
constexpr int kCircleSegments = 48;
constexpr int kSuperEllipsoidLatitudeSegments = 16;
constexpr int kSuperEllipsoidLongitudeSegments = 32;
/// Half-space patch side [m] and normal arrow length [m].
constexpr double kHalfSpacePatchSizeM = 3.0;
constexpr double kHalfSpaceNormalLengthM = 0.3;

/// Namespaces of the moving parts.
extern const char* const kVehicleNs;
extern const char* const kTrailNs;
extern const char* const kPilotArrowNs;
extern const char* const kRectifiedArrowNs;
extern const char* const kLabelNs;

/// Display state of a barrier or of a marker, ordered by precedence.
enum class Highlight : std::uint8_t {
  kNormal = 0,
  kActive = 1,    ///< Its row is in the QP's active set.
  kViolated = 2,  ///< Engaged (enforced) and h < 0.
};

/// The state of one barrier in one step: kViolated if engaged and h_m < 0, else kActive if its
/// row is active, else kNormal. A barrier that is not engaged yet (the vehicle armed outside it)
/// is kNormal.
Highlight barrierHighlight(const BarrierStatus& status);

/// Max-merges the barrier states of `result` (null: nothing) into `states` (one per barrier;
/// entries beyond result->num_barriers are left alone), so a row active for a single control
/// step between two marker publications is still shown. No allocation.
void accumulateHighlights(const RectifierResult* result, std::vector<Highlight>* states);

/// Colours used by the builders (r, g, b, a in [0, 1]).
std_msgs::ColorRGBA makeColour(double r, double g, double b, double a);
extern const std_msgs::ColorRGBA kActiveColour;    ///< Amber; alpha replaced per role.
extern const std_msgs::ColorRGBA kViolatedColour;  ///< Red; alpha replaced per role.

/// The markers of a constraint set and how barrier states map onto them.
struct ConstraintMarkers {
  /// Every constraint's markers, in list order, normal colours.
  visualization_msgs::MarkerArray array;
  /// Per marker of `array`: its normal colour, and whether it is a surface (translucent: 0.35
  /// alpha when active, 0.5 when violated) or a line/arrow (alpha 1 when highlighted).
  std::vector<std_msgs::ColorRGBA> normal_colours;
  std::vector<bool> is_surface;
  /// Per barrier (the order of the NamedBarrier list): the indices into array.markers whose
  /// colour follows it (so also their ns/id), and the index of its constraint in the spec list.
  /// A barrier whose name matches no constraint has an empty list and constraint −1.
  std::vector<std::vector<int>> markers_of_barrier;
  std::vector<int> constraint_of_barrier;
  /// The state each marker is drawn in.
  std::vector<Highlight> marker_states;
};

/// Builds the static markers of `specs` in `frame_id` with `stamp` (use ros::Time(0) for
/// latched geometry: "the latest transform"). `barriers` should be buildBarriers(specs, …):
/// barrier "<name>" or "<name>/<part>" is mapped to constraint <name> (the longest name that
/// matches) and to the markers of <part>. Preconditions: every spec validates. Start-up only.
ConstraintMarkers buildConstraintMarkers(const std::vector<ConstraintSpec>& specs,
                                         const std::vector<NamedBarrier>& barriers,
                                         const std::string& frame_id, const ros::Time& stamp);

/// Recolours `markers` for the barrier states (`barrier_states[i]` for barrier i; missing
/// entries count as kNormal). Returns true when any marker's colour changed (then republish
/// the array). No allocation.
bool recolourConstraintMarkers(const std::vector<Highlight>& barrier_states,
                               ConstraintMarkers* markers);

/// The last kTrailCapacity (or `capacity`) vehicle positions, a fixed-size ring (no allocation
/// after construction).
class PositionTrail {
 public:
  /// Preconditions: capacity ≥ 2, min_spacing_m ≥ 0.
  explicit PositionTrail(int capacity = kTrailCapacity, double min_spacing_m = kTrailMinSpacingM);

  /// Appends position_m [m] unless it is not finite or closer than min_spacing_m to the newest
  /// point; drops the oldest point when full. Returns whether it was appended.
  bool push(const Eigen::Vector3d& position_m);
  void clear();
  int size() const { return size_; }
  int capacity() const { return static_cast<int>(points_.size()); }
  /// Point i, 0 = oldest. Precondition: 0 ≤ i < size().
  const Eigen::Vector3d& at(int i) const;

 private:
  std::vector<Eigen::Vector3d> points_;
  double min_spacing_m_;
  int head_ = 0;  ///< Index of the oldest point.
  int size_ = 0;
};

/// The label's text (ASCII: rviz's text font has no UTF-8): the mode in capitals with the
/// supervisor's reason when it says more (e.g. "FAILSAFE (joystick lost, holding height)"),
/// "QP relaxed" / "rectifier failed" when set, the override magnitude ‖û − u‖ [m/s²] (when the
/// rectifier ran), the names of the violated and of the active barriers this step (`barriers`:
/// the rectifier's list, so result->barriers[i] is barriers[i]; this is also where barriers
/// without geometry, like a speed limit, show), and the running expertise of eq. (21) per
/// channel with its duration.
std::string labelText(const SupervisorDecision& decision, const RectifierResult* result,
                      const Expertise& expertise, const std::vector<NamedBarrier>& barriers);

/// Fills `out` with the five moving markers, always in this order and with these ns/ids:
/// vehicle (SPHERE kVehicleDiameterM, colour by mode, faded when the pose is not fresh), trail
/// (LINE_STRIP of `trail`, oldest first), u_pilot (ARROW from the vehicle to
/// position + kArrowScaleMPerMps2·u, blue), u_rectified (same for û, green, orange when
/// overridden) and label (TEXT_VIEW_FACING kLabelOffsetM above the vehicle). A marker that
/// cannot be drawn is sent with action DELETE: the vehicle and arrows for a non-finite position,
/// the arrows when `result` is null or not finite, the trail with fewer than two points. The
/// label is always drawn (at the origin + kLabelOffsetM when the position is not finite).
/// `lifetime` makes rviz drop the moving parts if the node stops. Reuses the memory of `out`.
void buildMovingMarkers(const std::string& frame_id, const ros::Time& stamp,
                        const ros::Duration& lifetime, const VehicleState& state,
                        const RectifierResult* result, const SupervisorDecision& decision,
                        const Expertise& expertise, const std::vector<NamedBarrier>& barriers,
                        const PositionTrail& trail, visualization_msgs::MarkerArray* out);

/// Decides which calls of a fixed-rate caller publish, so that on average rate_hz of them do
/// (a 20 Hz output from a 100 Hz step publishes every 5th step; 30 Hz alternates 3 and 4).
/// Time is an argument; a time that goes backwards (a restarted simulation or bag) restarts it.
class PublishThrottle {
 public:
  /// Precondition: rate_hz > 0.
  explicit PublishThrottle(double rate_hz);
  /// True when the call at t_s [s] should publish (always for the first call).
  bool ready(double t_s);

 private:
  double period_s_;
  double next_s_ = 0.0;
  double last_s_ = 0.0;
  bool started_ = false;
};

}  // namespace wrapper
}  // namespace cbf_teleop
