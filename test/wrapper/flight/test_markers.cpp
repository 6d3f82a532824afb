// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// Tests of the pure rviz marker builders (no ROS master needed).
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "cbf_teleop/core/barrier.h"
#include "cbf_teleop/core/constraint_set.h"
#include "cbf_teleop/wrapper/flight/markers.h"
#include "scenarios.h"

namespace cbf_teleop {
namespace wrapper {
namespace {

using visualization_msgs::Marker;
using visualization_msgs::MarkerArray;

const char* const kFrame = "test_world";
const ros::Time kStamp(12, 345);

Eigen::Vector3d toEigen(const geometry_msgs::Point& p) { return {p.x, p.y, p.z}; }

using test::paperBox;
using test::paperObstacle;

/// The paper's tube off the origin, so that a marker that ignores the centre shows.
TubeSpec offCentreTube() {
  TubeSpec t = test::paperTube();
  t.center_xy_m = Eigen::Vector2d(0.1, -0.2);
  return t;
}

HalfSpaceSpec wall() {
  HalfSpaceSpec h;
  h.name = "wall";
  h.normal = Eigen::Vector3d(1.0, 1.0, 0.0);  // not unit on purpose
  h.offset_m = -0.5;
  return h;
}

SphereSpec sphere(const std::string& name, bool keep_out) {
  SphereSpec s;
  s.name = name;
  s.center_m = Eigen::Vector3d(0.3, 0.2, 0.8);
  s.radius_m = keep_out ? 0.15 : 2.0;
  s.keep_out = keep_out;
  return s;
}

std::vector<NamedBarrier> barriersOf(const std::vector<ConstraintSpec>& specs) {
  PoleConfig poles;
  poles.horizontal = {1.5, 1.5};
  poles.vertical = {8.0, 8.0};
  std::vector<NamedBarrier> barriers;
  const std::vector<std::string> errors = buildBarriers(specs, poles, &barriers);
  EXPECT_TRUE(errors.empty()) << (errors.empty() ? "" : errors.front());
  return barriers;
}

ConstraintMarkers build(const std::vector<ConstraintSpec>& specs) {
  return buildConstraintMarkers(specs, barriersOf(specs), kFrame, kStamp);
}

std::vector<const Marker*> inNamespace(const MarkerArray& array, const std::string& ns) {
  std::vector<const Marker*> out;
  for (const Marker& m : array.markers) {
    if (m.ns == ns) out.push_back(&m);
  }
  return out;
}

int barrierIndex(const std::vector<NamedBarrier>& barriers, const std::string& name) {
  for (size_t i = 0; i < barriers.size(); ++i) {
    if (barriers[i].name == name) return static_cast<int>(i);
  }
  ADD_FAILURE() << "no barrier " << name;
  return -1;
}

/// The checks rviz (marker_utils.cpp) applies to an ADD marker that would make it warn or
/// refuse the marker, plus finiteness of every number.
void expectRvizValid(const Marker& m) {
  SCOPED_TRACE(m.ns + "/" + std::to_string(m.id));
  if (m.action == Marker::DELETE) return;
  ASSERT_EQ(m.action, Marker::ADD);
  EXPECT_DOUBLE_EQ(m.pose.orientation.w, 1.0);
  EXPECT_DOUBLE_EQ(m.pose.orientation.x, 0.0);
  EXPECT_TRUE(std::isfinite(m.pose.position.x) && std::isfinite(m.pose.position.y) &&
              std::isfinite(m.pose.position.z));
  EXPECT_GT(m.color.a, 0.0f);
  EXPECT_LE(m.color.a, 1.0f);
  for (const auto& p : m.points) {
    EXPECT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
  }
  switch (m.type) {
    case Marker::ARROW:
      EXPECT_NE(m.scale.x, 0.0);
      EXPECT_NE(m.scale.y, 0.0);
      EXPECT_EQ(m.points.size(), 2u);
      EXPECT_TRUE(m.colors.empty());
      break;
    case Marker::SPHERE:
    case Marker::CUBE:
    case Marker::CYLINDER:
      EXPECT_GT(m.scale.x * m.scale.y * m.scale.z, 0.0);
      EXPECT_TRUE(m.points.empty());
      break;
    case Marker::LINE_LIST:
      EXPECT_GT(m.scale.x, 0.0);
      EXPECT_FALSE(m.points.empty());
      EXPECT_EQ(m.points.size() % 2, 0u);
      break;
    case Marker::LINE_STRIP:
      EXPECT_GT(m.scale.x, 0.0);
      EXPECT_GE(m.points.size(), 2u);
      break;
    case Marker::TRIANGLE_LIST:
      EXPECT_GT(m.scale.x * m.scale.y * m.scale.z, 0.0);
      EXPECT_FALSE(m.points.empty());
      EXPECT_EQ(m.points.size() % 3, 0u);
      EXPECT_TRUE(m.colors.empty() || m.colors.size() == m.points.size() ||
                  3 * m.colors.size() == m.points.size());
      break;
    case Marker::TEXT_VIEW_FACING:
      EXPECT_GT(m.scale.z, 0.0);
      EXPECT_NE(m.text.find_first_not_of(" \t\n"), std::string::npos);
      EXPECT_TRUE(m.points.empty());
      break;
    default:
      ADD_FAILURE() << "unexpected type " << m.type;
  }
}

/// Frames, stamps, unique (ns, id), rviz validity.
void expectWellFormed(const MarkerArray& array, const ros::Time& stamp) {
  std::set<std::pair<std::string, int>> ids;
  for (const Marker& m : array.markers) {
    EXPECT_EQ(m.header.frame_id, kFrame);
    EXPECT_EQ(m.header.stamp, stamp);
    EXPECT_TRUE(ids.insert({m.ns, m.id}).second) << "duplicate " << m.ns << "/" << m.id;
    expectRvizValid(m);
  }
}

// ---------------------------------------------------------------------------------------------
// Static geometry
// ---------------------------------------------------------------------------------------------

TEST(ConstraintMarkers, BoxHasEdgesAndSixFacesOnItsPlanes) {
  const BoxSpec box = paperBox();
  const ConstraintMarkers cm = build({box});
  ASSERT_EQ(cm.array.markers.size(), 7u);
  expectWellFormed(cm.array, kStamp);
  for (int id = 0; id < 7; ++id) {
    EXPECT_EQ(cm.array.markers[id].ns, "constraints/box");
    EXPECT_EQ(cm.array.markers[id].id, id);
  }
  const Marker& edges = cm.array.markers[0];
  EXPECT_EQ(edges.type, Marker::LINE_LIST);
  ASSERT_EQ(edges.points.size(), 24u);  // 12 edges
  for (size_t k = 0; k < 24; k += 2) {
    const Eigen::Vector3d a = toEigen(edges.points[k]), b = toEigen(edges.points[k + 1]);
    // Every endpoint is a corner, and an edge changes exactly one coordinate.
    for (int i = 0; i < 3; ++i) {
      EXPECT_TRUE(a[i] == box.min_m[i] || a[i] == box.max_m[i]);
      EXPECT_TRUE(b[i] == box.min_m[i] || b[i] == box.max_m[i]);
    }
    EXPECT_EQ(((a - b).array() != 0.0).count(), 1);
  }
  // Faces x_min, x_max, y_min, y_max, z_min, z_max.
  for (int f = 0; f < 6; ++f) {
    const Marker& face = cm.array.markers[1 + f];
    EXPECT_EQ(face.type, Marker::TRIANGLE_LIST);
    ASSERT_EQ(face.points.size(), 6u);
    const int axis = f / 2;
    const double value = f % 2 == 0 ? box.min_m[axis] : box.max_m[axis];
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
    for (const auto& p : face.points) {
      const Eigen::Vector3d q = toEigen(p);
      EXPECT_EQ(q[axis], value);
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
    for (int i = 0; i < 3; ++i) {  // the face spans the whole box
      if (i == axis) continue;
      EXPECT_EQ(lo[i], box.min_m[i]);
      EXPECT_EQ(hi[i], box.max_m[i]);
    }
    EXPECT_LT(face.color.a, 0.5f);  // translucent
  }
}

TEST(ConstraintMarkers, TubeSurfacesAndRingsAtTheirRadii) {
  const TubeSpec tube = offCentreTube();
  const ConstraintMarkers cm = build({tube});
  ASSERT_EQ(cm.array.markers.size(), 8u);
  expectWellFormed(cm.array, kStamp);
  const Eigen::Vector2d c = tube.center_xy_m;
  auto radius = [&](const geometry_msgs::Point& p) { return std::hypot(p.x - c.x(), p.y - c.y()); };
  const double radii[2] = {tube.inner_radius_m, tube.outer_radius_m};
  for (int w = 0; w < 2; ++w) {  // ids 0, 1: inner and outer side surfaces
    const Marker& side = cm.array.markers[w];
    EXPECT_EQ(side.type, Marker::TRIANGLE_LIST);
    EXPECT_EQ(side.points.size(), static_cast<size_t>(6 * kCircleSegments));
    for (const auto& p : side.points) {
      EXPECT_NEAR(radius(p), radii[w], 1e-12);
      EXPECT_TRUE(p.z == tube.z_min_m || p.z == tube.z_max_m);
    }
  }
  for (int h = 0; h < 2; ++h) {  // ids 2, 3: bottom and top annulus
    const Marker& cap = cm.array.markers[2 + h];
    EXPECT_EQ(cap.type, Marker::TRIANGLE_LIST);
    for (const auto& p : cap.points) {
      EXPECT_EQ(p.z, h == 0 ? tube.z_min_m : tube.z_max_m);
      EXPECT_TRUE(std::abs(radius(p) - radii[0]) < 1e-12 || std::abs(radius(p) - radii[1]) < 1e-12);
    }
  }
  // ids 4..7: inner/outer ring at z_min, inner/outer ring at z_max, closed.
  for (int k = 0; k < 4; ++k) {
    const Marker& ring = cm.array.markers[4 + k];
    EXPECT_EQ(ring.type, Marker::LINE_STRIP);
    ASSERT_EQ(ring.points.size(), static_cast<size_t>(kCircleSegments + 1));
    EXPECT_EQ(toEigen(ring.points.front()), toEigen(ring.points.back()));
    const double z = k < 2 ? tube.z_min_m : tube.z_max_m;
    for (const auto& p : ring.points) {
      EXPECT_NEAR(radius(p), radii[k % 2], 1e-12);
      EXPECT_EQ(p.z, z);
    }
  }
}

/// Both obstacle meshes: the physical surface on F = 1 of the half extents, the safety surface
/// on h = 0 of the barrier buildBarriers() made (half extents + clearance).
void expectSuperEllipsoidOnSurfaces(const SuperEllipsoidSpec& spec) {
  SCOPED_TRACE("r = " + std::to_string(spec.exponent_r) +
               ", n = " + std::to_string(spec.exponent_n));
  const std::vector<ConstraintSpec> specs = {spec};
  const std::vector<NamedBarrier> barriers = barriersOf(specs);
  ASSERT_EQ(barriers.size(), 1u);
  const ConstraintMarkers cm = buildConstraintMarkers(specs, barriers, kFrame, kStamp);
  ASSERT_EQ(cm.array.markers.size(), 2u);
  expectWellFormed(cm.array, kStamp);
  const Marker& body = cm.array.markers[0];
  const Marker& safety = cm.array.markers[1];
  EXPECT_EQ(body.type, Marker::TRIANGLE_LIST);
  EXPECT_EQ(safety.type, Marker::TRIANGLE_LIST);
  const int triangles =
      2 * kSuperEllipsoidLongitudeSegments * (kSuperEllipsoidLatitudeSegments - 1);
  EXPECT_EQ(body.points.size(), static_cast<size_t>(3 * triangles));
  EXPECT_EQ(safety.points.size(), static_cast<size_t>(3 * triangles));

  const Barrier physical =
      Barrier::superEllipsoid(spec.center_m, spec.half_extents_m, spec.exponent_r, spec.exponent_n);
  const Eigen::Vector3d& a = spec.half_extents_m;
  for (const auto& p : body.points) {
    const Eigen::Vector3d d = toEigen(p) - spec.center_m;
    const double f = std::pow(std::pow(std::abs(d.x() / a.x()), spec.exponent_r) +
                                  std::pow(std::abs(d.y() / a.y()), spec.exponent_r),
                              spec.exponent_n / spec.exponent_r) +
                     std::pow(std::abs(d.z() / a.z()), spec.exponent_n);
    ASSERT_NEAR(f, 1.0, 1e-6);
    ASSERT_NEAR(evaluateBarrier(physical, toEigen(p)).h, 0.0, 1e-6);
  }
  double max_clearance = 0.0;
  for (const auto& p : safety.points) {
    ASSERT_NEAR(evaluateBarrier(barriers[0].barrier, toEigen(p)).h, 0.0, 1e-6);
    max_clearance = std::max(max_clearance, evaluateBarrier(physical, toEigen(p)).h);
  }
  EXPECT_GT(max_clearance, 0.0);  // the safety surface is outside the obstacle
  // Physical: opaque, grey, shaded by face; safety: translucent, not shaded.
  EXPECT_FLOAT_EQ(body.color.a, 1.0f);
  EXPECT_EQ(3 * body.colors.size(), body.points.size());
  EXPECT_LT(safety.color.a, 0.5f);
  EXPECT_TRUE(safety.colors.empty());
  // The mesh covers the whole surface: its extremes are the semi-axes.
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(-1e9);
  for (const auto& p : body.points) hi = hi.cwiseMax(toEigen(p) - spec.center_m);
  EXPECT_NEAR(hi.x(), a.x(), 1e-12);
  EXPECT_NEAR(hi.y(), a.y(), 1e-12);
  EXPECT_NEAR(hi.z(), a.z(), 1e-12);
}

TEST(ConstraintMarkers, SuperEllipsoidVerticesLieOnBothSurfaces) {
  expectSuperEllipsoidOnSurfaces(paperObstacle());
  SuperEllipsoidSpec s = paperObstacle();
  s.center_m = Eigen::Vector3d(0.3, -0.2, 0.7);
  const double exponents[][2] = {{2.0, 2.0}, {3.0, 6.0}, {2.5, 16.0}, {16.0, 2.0}, {7.3, 4.4}};
  for (const auto& e : exponents) {
    s.exponent_r = e[0];
    s.exponent_n = e[1];
    expectSuperEllipsoidOnSurfaces(s);
  }
  s.clearance_m = 0.0;  // h = 0 is then the physical surface itself
  expectSuperEllipsoidOnSurfaces(s);
}

TEST(ConstraintMarkers, HalfSpacePatchOnThePlaneWithItsNormal) {
  const HalfSpaceSpec h = wall();
  const ConstraintMarkers cm = build({h});
  ASSERT_EQ(cm.array.markers.size(), 3u);
  expectWellFormed(cm.array, kStamp);
  const Eigen::Vector3d n = h.normal.normalized();
  const Marker& patch = cm.array.markers[0];
  EXPECT_EQ(patch.type, Marker::TRIANGLE_LIST);
  EXPECT_EQ(patch.points.size(), 6u);
  for (const auto& p : patch.points) EXPECT_NEAR(n.dot(toEigen(p)), h.offset_m, 1e-12);
  const Marker& outline = cm.array.markers[1];
  EXPECT_EQ(outline.type, Marker::LINE_STRIP);
  EXPECT_EQ(outline.points.size(), 5u);
  EXPECT_NEAR((toEigen(outline.points[0]) - toEigen(outline.points[1])).norm(),
              kHalfSpacePatchSizeM, 1e-12);
  const Marker& arrow = cm.array.markers[2];
  EXPECT_EQ(arrow.type, Marker::ARROW);
  const Eigen::Vector3d from = toEigen(arrow.points[0]), to = toEigen(arrow.points[1]);
  EXPECT_NEAR(n.dot(from), h.offset_m, 1e-12);
  EXPECT_NEAR((to - from - kHalfSpaceNormalLengthM * n).norm(), 0.0, 1e-12);  // into the safe side
}

TEST(ConstraintMarkers, SpheresKeepInGreenKeepOutRed) {
  const SphereSpec in = sphere("room", false), out = sphere("lamp", true);
  const ConstraintMarkers cm = build({in, out});
  ASSERT_EQ(cm.array.markers.size(), 2u);
  expectWellFormed(cm.array, kStamp);
  const Marker& a = cm.array.markers[0];
  const Marker& b = cm.array.markers[1];
  EXPECT_EQ(a.ns, "constraints/room");
  EXPECT_EQ(b.ns, "constraints/lamp");
  for (const Marker* m : {&a, &b}) {
    EXPECT_EQ(m->type, Marker::SPHERE);
    EXPECT_EQ(m->id, 0);
    EXPECT_EQ(toEigen(m->pose.position), in.center_m);
    EXPECT_LT(m->color.a, 0.5f);
  }
  EXPECT_DOUBLE_EQ(a.scale.x, 2.0 * in.radius_m);
  EXPECT_DOUBLE_EQ(b.scale.z, 2.0 * out.radius_m);
  EXPECT_GT(a.color.g, a.color.r);  // keep-in green-ish
  EXPECT_GT(b.color.r, b.color.g);  // keep-out red-ish
}

std::vector<ConstraintSpec> mixedList() {
  return {paperBox(), offCentreTube(),       paperObstacle(),
          wall(),     sphere("room", false), sphere("lamp", true)};
}

TEST(ConstraintMarkers, MixedListCountsNamespacesAndStableIds) {
  const std::vector<ConstraintSpec> specs = mixedList();
  const std::vector<NamedBarrier> barriers = barriersOf(specs);
  const ConstraintMarkers first = buildConstraintMarkers(specs, barriers, kFrame, kStamp);
  const ConstraintMarkers second = buildConstraintMarkers(specs, barriers, kFrame, kStamp);
  ASSERT_EQ(first.array.markers.size(), 7u + 8u + 2u + 3u + 1u + 1u);
  expectWellFormed(first.array, kStamp);
  EXPECT_EQ(inNamespace(first.array, "constraints/box").size(), 7u);
  EXPECT_EQ(inNamespace(first.array, "constraints/tube").size(), 8u);
  EXPECT_EQ(inNamespace(first.array, "constraints/obstacle").size(), 2u);
  EXPECT_EQ(inNamespace(first.array, "constraints/wall").size(), 3u);
  EXPECT_EQ(inNamespace(first.array, "constraints/room").size(), 1u);
  EXPECT_EQ(inNamespace(first.array, "constraints/lamp").size(), 1u);
  ASSERT_EQ(second.array.markers.size(), first.array.markers.size());
  for (size_t i = 0; i < first.array.markers.size(); ++i) {
    const Marker& a = first.array.markers[i];
    const Marker& b = second.array.markers[i];
    EXPECT_EQ(a.ns, b.ns);
    EXPECT_EQ(a.id, b.id);
    EXPECT_EQ(a.type, b.type);
    EXPECT_EQ(a.points, b.points);
  }
  // Every barrier colours at least one marker, all of its own constraint's namespace.
  ASSERT_EQ(first.markers_of_barrier.size(), barriers.size());
  for (size_t b = 0; b < barriers.size(); ++b) {
    SCOPED_TRACE(barriers[b].name);
    ASSERT_FALSE(first.markers_of_barrier[b].empty());
    ASSERT_GE(first.constraint_of_barrier[b], 0);
    const std::string prefix = barriers[b].name.substr(0, barriers[b].name.find('/'));
    for (int m : first.markers_of_barrier[b]) {
      EXPECT_EQ(first.array.markers[m].ns, "constraints/" + prefix);
    }
  }
  // The physical obstacle follows no barrier.
  for (const auto& list : first.markers_of_barrier) {
    for (int m : list) {
      EXPECT_FALSE(first.array.markers[m].ns == "constraints/obstacle" &&
                   first.array.markers[m].id == 0);
    }
  }
}

TEST(ConstraintMarkers, ScenarioCountsAndDuplicateNamesGetDistinctNamespaces) {
  EXPECT_EQ(build({paperObstacle(), paperBox()}).array.markers.size(), 9u);
  // Two constraints may share a name if their barrier names differ ("box/x_min", …, and "box"):
  // namespaces stay unique and each barrier colours its own constraint.
  const SphereSpec ball = sphere("box", true);
  const std::vector<ConstraintSpec> specs = {paperBox(), ball};
  const std::vector<NamedBarrier> barriers = barriersOf(specs);
  const ConstraintMarkers cm = buildConstraintMarkers(specs, barriers, kFrame, kStamp);
  expectWellFormed(cm.array, kStamp);
  EXPECT_EQ(inNamespace(cm.array, "constraints/box").size(), 7u);
  EXPECT_EQ(inNamespace(cm.array, "constraints/box#1").size(), 1u);
  const int b = barrierIndex(barriers, "box");
  EXPECT_EQ(cm.constraint_of_barrier[b], 1);
  ASSERT_EQ(cm.markers_of_barrier[b].size(), 1u);
  EXPECT_EQ(cm.array.markers[cm.markers_of_barrier[b][0]].ns, "constraints/box#1");
  EXPECT_EQ(cm.constraint_of_barrier[barrierIndex(barriers, "box/y_max")], 0);
  // A barrier no constraint expects: none, or the whole of the constraint its name starts with.
  std::vector<NamedBarrier> extra = barriers;
  extra.push_back(NamedBarrier{"box/speed", Barrier{}, EcbfGains{}, false});
  extra.push_back(NamedBarrier{"elsewhere", Barrier{}, EcbfGains{}, false});
  // With a constraint named "box/sp" too, "box/sp/x" goes to it, the longest matching name.
  extra.push_back(NamedBarrier{"box/sp/x", Barrier{}, EcbfGains{}, false});
  std::vector<ConstraintSpec> more = specs;
  more.push_back(sphere("box/sp", false));
  extra.push_back(NamedBarrier{"box/sp", Barrier{}, EcbfGains{}, false});
  const ConstraintMarkers longest = buildConstraintMarkers(more, extra, kFrame, kStamp);
  EXPECT_EQ(longest.constraint_of_barrier[extra.size() - 2], 2);
  EXPECT_EQ(longest.constraint_of_barrier[extra.size() - 1], 2);
  extra.resize(extra.size() - 2);
  const ConstraintMarkers other = buildConstraintMarkers(specs, extra, kFrame, kStamp);
  EXPECT_EQ(other.constraint_of_barrier[extra.size() - 2], 0);
  EXPECT_EQ(other.markers_of_barrier[extra.size() - 2], std::vector<int>{0});  // the edges
  EXPECT_EQ(other.constraint_of_barrier[extra.size() - 1], -1);
  EXPECT_TRUE(other.markers_of_barrier[extra.size() - 1].empty());
}

// ---------------------------------------------------------------------------------------------
// Colours by state
// ---------------------------------------------------------------------------------------------

bool sameRgba(const std_msgs::ColorRGBA& a, const std_msgs::ColorRGBA& b) {
  return a.r == b.r && a.g == b.g && a.b == b.b && a.a == b.a;
}
bool sameRgb(const std_msgs::ColorRGBA& a, const std_msgs::ColorRGBA& b) {
  return a.r == b.r && a.g == b.g && a.b == b.b;
}

TEST(Highlight, BarrierStateFromStatus) {
  BarrierStatus s;
  s.h_m = 0.2;
  EXPECT_EQ(barrierHighlight(s), Highlight::kNormal);
  s.active = true;
  EXPECT_EQ(barrierHighlight(s), Highlight::kActive);
  s.h_m = -0.01;  // not engaged yet (armed outside the set): not violated
  EXPECT_EQ(barrierHighlight(s), Highlight::kActive);
  s.engaged = true;
  EXPECT_EQ(barrierHighlight(s), Highlight::kViolated);
  s.active = false;
  EXPECT_EQ(barrierHighlight(s), Highlight::kViolated);
  s.h_m = std::nan("");
  EXPECT_EQ(barrierHighlight(s), Highlight::kViolated);
}

TEST(Highlight, AccumulateKeepsTheWorstStateSinceReset) {
  RectifierResult r;
  r.num_barriers = 3;
  r.barriers[1].active = true;
  std::vector<Highlight> states(3, Highlight::kNormal);
  accumulateHighlights(&r, &states);
  r.barriers[1].active = false;
  r.barriers[2].engaged = true;
  r.barriers[2].h_m = -0.1;
  accumulateHighlights(&r, &states);
  accumulateHighlights(nullptr, &states);
  r.barriers[2] = BarrierStatus{};
  accumulateHighlights(&r, &states);
  EXPECT_EQ(states[0], Highlight::kNormal);
  EXPECT_EQ(states[1], Highlight::kActive);
  EXPECT_EQ(states[2], Highlight::kViolated);
}

TEST(Highlight, ColoursFollowActiveAndViolatedBarriers) {
  const std::vector<ConstraintSpec> specs = {paperObstacle(), paperBox()};
  const std::vector<NamedBarrier> barriers = barriersOf(specs);
  ConstraintMarkers cm = buildConstraintMarkers(specs, barriers, kFrame, kStamp);
  const std::vector<std_msgs::ColorRGBA> normal = cm.normal_colours;
  // Marker indices: obstacle 0 (physical), 1 (safety); box 2 (edges), 3..8 faces.
  auto face = [](int f) { return 3 + f; };  // x_min, x_max, y_min, y_max, z_min, z_max

  RectifierResult result;
  result.num_barriers = static_cast<int>(barriers.size());
  for (int i = 0; i < result.num_barriers; ++i) {
    result.barriers[i].h_m = 0.3;
    result.barriers[i].engaged = true;
  }
  std::vector<Highlight> states(barriers.size(), Highlight::kNormal);
  accumulateHighlights(&result, &states);
  EXPECT_FALSE(recolourConstraintMarkers(states, &cm));  // all normal: nothing changes
  for (size_t m = 0; m < cm.array.markers.size(); ++m) {
    EXPECT_TRUE(sameRgba(cm.array.markers[m].color, normal[m]));
  }

  // x_max active in the QP: its face and the edges amber and more opaque, other faces normal.
  result.barriers[barrierIndex(barriers, "box/x_max")].active = true;
  std::fill(states.begin(), states.end(), Highlight::kNormal);
  accumulateHighlights(&result, &states);
  EXPECT_TRUE(recolourConstraintMarkers(states, &cm));
  const MarkerArray& a = cm.array;
  EXPECT_TRUE(sameRgb(a.markers[face(1)].color, kActiveColour));
  EXPECT_GT(a.markers[face(1)].color.a, normal[face(1)].a);
  EXPECT_TRUE(sameRgb(a.markers[2].color, kActiveColour));
  EXPECT_FLOAT_EQ(a.markers[2].color.a, 1.0f);
  for (int f : {0, 2, 3, 4, 5}) EXPECT_TRUE(sameRgba(a.markers[face(f)].color, normal[face(f)]));
  EXPECT_TRUE(sameRgba(a.markers[0].color, normal[0]));
  EXPECT_TRUE(sameRgba(a.markers[1].color, normal[1]));
  EXPECT_FALSE(recolourConstraintMarkers(states, &cm));  // same state: no republish needed

  // The floor violated (engaged, h < 0) and the obstacle active: floor face red, the edges red
  // (violated wins over active), the safety surface amber, the physical obstacle unchanged.
  result.barriers[barrierIndex(barriers, "box/z_min")].h_m = -0.02;
  result.barriers[barrierIndex(barriers, "obstacle")].active = true;
  std::fill(states.begin(), states.end(), Highlight::kNormal);
  accumulateHighlights(&result, &states);
  EXPECT_TRUE(recolourConstraintMarkers(states, &cm));
  EXPECT_TRUE(sameRgb(a.markers[face(4)].color, kViolatedColour));
  EXPECT_TRUE(sameRgb(a.markers[2].color, kViolatedColour));
  EXPECT_TRUE(sameRgb(a.markers[face(1)].color, kActiveColour));
  EXPECT_TRUE(sameRgb(a.markers[1].color, kActiveColour));
  EXPECT_GT(a.markers[1].color.a, normal[1].a);
  EXPECT_TRUE(sameRgba(a.markers[0].color, normal[0]));
  EXPECT_EQ(cm.marker_states[face(4)], Highlight::kViolated);
  EXPECT_EQ(cm.marker_states[2], Highlight::kViolated);

  // Not engaged yet (armed below the floor): not red.
  result.barriers[barrierIndex(barriers, "box/z_min")].engaged = false;
  std::fill(states.begin(), states.end(), Highlight::kNormal);
  accumulateHighlights(&result, &states);
  recolourConstraintMarkers(states, &cm);
  EXPECT_TRUE(sameRgba(a.markers[face(4)].color, normal[face(4)]));

  // Back to normal (e.g. the rectifier stopped running: no states).
  EXPECT_TRUE(recolourConstraintMarkers({}, &cm));
  for (size_t m = 0; m < cm.array.markers.size(); ++m) {
    EXPECT_TRUE(sameRgba(cm.array.markers[m].color, normal[m]));
  }
  expectWellFormed(cm.array, kStamp);
}

TEST(Highlight, TubeRingsFollowTheirBound) {
  const std::vector<ConstraintSpec> specs = {offCentreTube()};
  const std::vector<NamedBarrier> barriers = barriersOf(specs);
  ConstraintMarkers cm = buildConstraintMarkers(specs, barriers, kFrame, kStamp);
  std::vector<Highlight> states(barriers.size(), Highlight::kNormal);
  states[barrierIndex(barriers, "tube/z_max")] = Highlight::kActive;
  states[barrierIndex(barriers, "tube/inner")] = Highlight::kViolated;
  recolourConstraintMarkers(states, &cm);
  // ids: 0 inner, 1 outer, 2 bottom cap, 3 top cap, 4..5 rings at z_min, 6..7 rings at z_max.
  const std::vector<Highlight> expected = {
      Highlight::kViolated, Highlight::kNormal, Highlight::kNormal, Highlight::kActive,
      Highlight::kNormal,   Highlight::kNormal, Highlight::kActive, Highlight::kActive};
  EXPECT_EQ(cm.marker_states, expected);
}

// ---------------------------------------------------------------------------------------------
// Moving parts
// ---------------------------------------------------------------------------------------------

struct MovingFixture {
  VehicleState state;
  RectifierResult result;
  SupervisorDecision decision;
  Expertise expertise;
  PositionTrail trail;
  std::vector<NamedBarrier> barriers = barriersOf({paperBox()});
  MovingFixture() {
    state.position_m = Eigen::Vector3d(0.2, -0.3, 0.8);
    result.u_mps2 = Eigen::Vector3d(3.0, 0.0, 4.0);      // |u| = 5
    result.u_hat_mps2 = Eigen::Vector3d(1.0, 0.0, 0.0);  // |û − u| = √20
    result.overridden = true;
    decision.mode = FlightMode::kArmed;
    decision.reason = "armed";
    decision.pose_fresh = true;
    expertise.roll_rad2 = 1.5e-4;
    expertise.pitch_rad2 = 2.5e-5;
    expertise.thrust_n2 = 3e-6;
    expertise.acceleration_m2ps4 = 0.125;
    expertise.duration_s = 12.3;
    trail.push(Eigen::Vector3d(0.0, 0.0, 0.7));
    trail.push(state.position_m);
  }
  MarkerArray build(const RectifierResult* r, const ros::Time& stamp = kStamp) const {
    MarkerArray out;
    buildMovingMarkers(kFrame, stamp, ros::Duration(1.0), state, r, decision, expertise, barriers,
                       trail, &out);
    return out;
  }
};

TEST(MovingMarkers, FixedNamespacesAndIdsAcrossCalls) {
  MovingFixture f;
  const MarkerArray a = f.build(&f.result);
  const MarkerArray b = f.build(nullptr, ros::Time(13, 0));  // reuse: different content
  ASSERT_EQ(a.markers.size(), 5u);
  ASSERT_EQ(b.markers.size(), 5u);
  const char* const names[] = {kVehicleNs, kTrailNs, kPilotArrowNs, kRectifiedArrowNs, kLabelNs};
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(a.markers[i].ns, names[i]);
    EXPECT_EQ(a.markers[i].id, 0);
    EXPECT_EQ(b.markers[i].ns, names[i]);
    EXPECT_EQ(b.markers[i].id, 0);
    EXPECT_EQ(a.markers[i].lifetime, ros::Duration(1.0));
  }
  expectWellFormed(a, kStamp);
  expectWellFormed(b, ros::Time(13, 0));
  // Reusing the output array gives the same markers as a fresh one.
  MarkerArray reused = b;
  buildMovingMarkers(kFrame, kStamp, ros::Duration(1.0), f.state, &f.result, f.decision,
                     f.expertise, f.barriers, f.trail, &reused);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(reused.markers[i].points, a.markers[i].points);
    EXPECT_EQ(reused.markers[i].text, a.markers[i].text);
    EXPECT_EQ(reused.markers[i].action, a.markers[i].action);
  }
}

TEST(MovingMarkers, ArrowsStartAtTheVehicleAndFollowTheScale) {
  MovingFixture f;
  MarkerArray a = f.build(&f.result);
  const Marker& vehicle = a.markers[0];
  EXPECT_EQ(vehicle.type, Marker::SPHERE);
  EXPECT_EQ(toEigen(vehicle.pose.position), f.state.position_m);
  EXPECT_DOUBLE_EQ(vehicle.scale.x, kVehicleDiameterM);
  const Marker& pilot = a.markers[2];
  const Marker& rectified = a.markers[3];
  for (const Marker* m : {&pilot, &rectified}) {
    EXPECT_EQ(m->type, Marker::ARROW);
    ASSERT_EQ(m->points.size(), 2u);
    EXPECT_EQ(toEigen(m->points[0]), f.state.position_m);
  }
  const Eigen::Vector3d du = toEigen(pilot.points[1]) - toEigen(pilot.points[0]);
  const Eigen::Vector3d duh = toEigen(rectified.points[1]) - toEigen(rectified.points[0]);
  EXPECT_NEAR(du.norm(), kArrowScaleMPerMps2 * 5.0, 1e-12);  // 0.1 m per m/s²
  EXPECT_NEAR((du - kArrowScaleMPerMps2 * f.result.u_mps2).norm(), 0.0, 1e-12);
  EXPECT_NEAR((duh - kArrowScaleMPerMps2 * f.result.u_hat_mps2).norm(), 0.0, 1e-12);
  // Pilot blue; rectified orange when overridden, green otherwise.
  EXPECT_GT(pilot.color.b, pilot.color.r);
  EXPECT_GT(rectified.color.r, rectified.color.b);
  EXPECT_GT(rectified.color.r, 0.9f);
  f.result.overridden = false;
  a = f.build(&f.result);
  EXPECT_GT(a.markers[3].color.g, a.markers[3].color.r);
  EXPECT_GT(a.markers[3].color.g, a.markers[3].color.b);
}

TEST(MovingMarkers, NoResultOrNoPositionDeletesWhatCannotBeDrawn) {
  MovingFixture f;
  MarkerArray a = f.build(nullptr);
  EXPECT_EQ(a.markers[0].action, Marker::ADD);
  EXPECT_EQ(a.markers[2].action, Marker::DELETE);
  EXPECT_EQ(a.markers[3].action, Marker::DELETE);
  EXPECT_EQ(a.markers[4].action, Marker::ADD);
  f.result.u_mps2.x() = std::nan("");
  a = f.build(&f.result);
  EXPECT_EQ(a.markers[2].action, Marker::DELETE);
  f.state.position_m.z() = std::nan("");
  a = f.build(nullptr);
  EXPECT_EQ(a.markers[0].action, Marker::DELETE);
  EXPECT_EQ(a.markers[4].action, Marker::ADD);  // the label is always there
  EXPECT_NEAR(a.markers[4].pose.position.z, kLabelOffsetM, 1e-12);
  expectWellFormed(a, kStamp);
  // A stale pose fades the vehicle.
  f = MovingFixture();
  f.decision.pose_fresh = false;
  a = f.build(&f.result);
  EXPECT_LT(a.markers[0].color.a, 0.5f);
}

TEST(MovingMarkers, LabelAboveTheVehicleWithModeOverrideAndExpertise) {
  MovingFixture f;
  const MarkerArray a = f.build(&f.result);
  const Marker& label = a.markers[4];
  EXPECT_EQ(label.type, Marker::TEXT_VIEW_FACING);
  EXPECT_NEAR(
      (toEigen(label.pose.position) - f.state.position_m - Eigen::Vector3d(0, 0, kLabelOffsetM))
          .norm(),
      0.0, 1e-12);
  EXPECT_DOUBLE_EQ(label.scale.z, kLabelTextHeightM);
  const std::string& text = label.text;
  EXPECT_EQ(text.rfind("ARMED\n", 0), 0u) << text;  // "armed" adds nothing
  EXPECT_NE(text.find("4.47 m/s^2 (overridden)"), std::string::npos) << text;
  EXPECT_NE(text.find("12.3 s"), std::string::npos) << text;
  EXPECT_NE(text.find("roll 0.00015 rad^2"), std::string::npos) << text;
  EXPECT_NE(text.find("pitch 2.5e-05 rad^2"), std::string::npos) << text;
  EXPECT_NE(text.find("thrust 3e-06 N^2"), std::string::npos) << text;
  EXPECT_NE(text.find("acceleration 0.125"), std::string::npos) << text;
  for (char c : text) EXPECT_TRUE(static_cast<unsigned char>(c) < 128) << "non-ASCII in " << text;
  EXPECT_EQ(text.find("active:"), std::string::npos) << text;
  EXPECT_EQ(text.find("violated:"), std::string::npos) << text;
}

TEST(MovingMarkers, LabelListsActiveAndViolatedBarriers) {
  MovingFixture f;
  f.result.num_barriers = static_cast<int>(f.barriers.size());
  for (int i = 0; i < f.result.num_barriers; ++i) {
    f.result.barriers[i].engaged = true;
    f.result.barriers[i].h_m = 0.2;
  }
  f.result.barriers[barrierIndex(f.barriers, "box/x_max")].active = true;
  f.result.barriers[barrierIndex(f.barriers, "box/z_max")].active = true;
  f.result.barriers[barrierIndex(f.barriers, "box/z_min")].h_m = -0.01;
  const std::string text = labelText(f.decision, &f.result, f.expertise, f.barriers);
  EXPECT_NE(text.find("\nviolated: box/z_min\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\nactive: box/x_max, box/z_max\n"), std::string::npos) << text;
  for (int i = 0; i < f.result.num_barriers; ++i) f.result.barriers[i].active = true;
  f.result.barriers[barrierIndex(f.barriers, "box/z_min")].h_m = 0.2;
  const std::string all = labelText(f.decision, &f.result, f.expertise, f.barriers);
  EXPECT_NE(all.find("box/y_max +2 more\n"), std::string::npos) << all;
}

TEST(MovingMarkers, LabelNamesEveryMode) {
  MovingFixture f;
  struct Case {
    FlightMode mode;
    const char* reason;
    const char* expected;
  };
  const Case cases[] = {
      {FlightMode::kDisarmed, "disarmed", "DISARMED\n"},
      {FlightMode::kArmed, "armed", "ARMED\n"},
      {FlightMode::kFailsafe, "failsafe: joystick lost, holding height",
       "FAILSAFE (joystick lost, holding height)\n"},
      {FlightMode::kEmergency, "emergency stop latched: restart the node",
       "EMERGENCY (stop latched: restart the node)\n"},
  };
  for (const Case& c : cases) {
    f.decision.mode = c.mode;
    f.decision.reason = c.reason;
    const std::string text = labelText(f.decision, nullptr, f.expertise, f.barriers);
    EXPECT_EQ(text.rfind(c.expected, 0), 0u) << text;
    EXPECT_NE(text.find("rectifier not running"), std::string::npos);
  }
  f.decision.mode = FlightMode::kArmed;
  f.decision.reason = "armed";
  f.decision.qp_relaxed = true;
  EXPECT_EQ(
      labelText(f.decision, &f.result, f.expertise, f.barriers).rfind("ARMED, QP relaxed\n", 0),
      0u);
}

TEST(MovingMarkers, TrailIsAFixedRingOldestFirst) {
  PositionTrail trail(4, 0.01);
  EXPECT_FALSE(trail.push(Eigen::Vector3d(std::nan(""), 0, 0)));
  for (int i = 0; i < 6; ++i) EXPECT_TRUE(trail.push(Eigen::Vector3d(0.1 * i, 0, 0)));
  EXPECT_FALSE(trail.push(Eigen::Vector3d(0.5 + 0.005, 0, 0)));  // closer than the spacing
  ASSERT_EQ(trail.size(), 4);
  for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(trail.at(i).x(), 0.1 * (i + 2));

  MovingFixture f;
  f.trail = trail;
  MarkerArray a = f.build(&f.result);
  const Marker& strip = a.markers[1];
  EXPECT_EQ(strip.type, Marker::LINE_STRIP);
  ASSERT_EQ(strip.points.size(), 4u);
  for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(strip.points[i].x, 0.1 * (i + 2));
  f.trail.clear();
  f.trail.push(Eigen::Vector3d::Zero());
  a = f.build(&f.result);
  EXPECT_EQ(a.markers[1].action, Marker::DELETE);  // a LINE_STRIP needs two points
  PositionTrail full;
  EXPECT_EQ(full.capacity(), kTrailCapacity);
}

// ---------------------------------------------------------------------------------------------
// Throttle
// ---------------------------------------------------------------------------------------------

int publicationsInOneSecond(double rate_hz, double step_hz, double start_s) {
  PublishThrottle throttle(rate_hz);
  int count = 0;
  const int steps = static_cast<int>(std::lround(step_hz));
  for (int k = 0; k < steps; ++k) count += throttle.ready(start_s + k / step_hz) ? 1 : 0;
  return count;
}

TEST(PublishThrottle, PublishesAtTheRateNotTheStepRate) {
  EXPECT_EQ(publicationsInOneSecond(20.0, 100.0, 0.0), 20);
  EXPECT_EQ(publicationsInOneSecond(20.0, 100.0, 1.7e9), 20);  // wall-clock seconds
  EXPECT_EQ(publicationsInOneSecond(30.0, 100.0, 3.0), 30);
  EXPECT_EQ(publicationsInOneSecond(10.0, 100.0, 0.0), 10);
  EXPECT_EQ(publicationsInOneSecond(200.0, 100.0, 0.0), 100);  // at most every step
  PublishThrottle t(20.0);
  EXPECT_TRUE(t.ready(5.0));
  EXPECT_FALSE(t.ready(5.01));
  EXPECT_TRUE(t.ready(1.0));  // time went back (restarted simulation): start again
  EXPECT_FALSE(t.ready(1.01));
  EXPECT_TRUE(t.ready(9.0));  // after a pause: publish, then the rate again
  EXPECT_FALSE(t.ready(9.01));
  EXPECT_TRUE(t.ready(9.05));
  EXPECT_FALSE(t.ready(std::nan("")));
}

}  // namespace
}  // namespace wrapper
}  // namespace cbf_teleop

// catkin_add_gtest links GTest::gtest without gtest_main; with gtest_main linked as well this
// definition is the one used.
int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
