// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/flight/markers.h"

#include <strings.h>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <cstring>
#include <map>
#include <utility>
#include <variant>

#include "cbf_teleop/core/angles.h"
#include "cbf_teleop/wrapper/flight/conversions.h"

namespace cbf_teleop {
namespace wrapper {

const char* const kVehicleNs = "vehicle";
const char* const kTrailNs = "trail";
const char* const kPilotArrowNs = "u_pilot";
const char* const kRectifiedArrowNs = "u_rectified";
const char* const kLabelNs = "label";

std_msgs::ColorRGBA makeColour(double r, double g, double b, double a) {
  std_msgs::ColorRGBA c;
  c.r = static_cast<float>(r);
  c.g = static_cast<float>(g);
  c.b = static_cast<float>(b);
  c.a = static_cast<float>(a);
  return c;
}

const std_msgs::ColorRGBA kActiveColour = makeColour(1.0, 0.7, 0.0, 1.0);
const std_msgs::ColorRGBA kViolatedColour = makeColour(1.0, 0.05, 0.05, 1.0);

namespace {

// Normal colours and alphas of the constraint markers.
const Eigen::Vector3d kWallRgb(0.30, 0.60, 1.00);     // box, tube, half-space
const Eigen::Vector3d kKeepInRgb(0.30, 0.85, 0.40);   // keep-in sphere
const Eigen::Vector3d kKeepOutRgb(0.90, 0.30, 0.50);  // keep-out sphere, obstacle safety surface
const Eigen::Vector3d kObstacleRgb(0.62, 0.62, 0.65);
constexpr double kFaceAlpha = 0.10;
constexpr double kCapAlpha = 0.06;
constexpr double kLineAlpha = 0.8;
constexpr double kSafetySurfaceAlpha = 0.22;
constexpr double kKeepInSphereAlpha = 0.15;
constexpr double kKeepOutSphereAlpha = 0.3;
constexpr double kActiveSurfaceAlpha = 0.35;
constexpr double kViolatedSurfaceAlpha = 0.5;
constexpr double kLineWidthM = 0.01;

std_msgs::ColorRGBA rgba(const Eigen::Vector3d& rgb, double a) {
  return makeColour(rgb.x(), rgb.y(), rgb.z(), a);
}

bool sameColour(const std_msgs::ColorRGBA& a, const std_msgs::ColorRGBA& b) {
  return a.r == b.r && a.g == b.g && a.b == b.b && a.a == b.a;
}

/// Sets every field of `m` for an ADD of the given type; keeps the capacity of points/colors.
void resetMarker(const std::string& frame_id, const ros::Time& stamp, const std::string& ns, int id,
                 int type, visualization_msgs::Marker* m) {
  m->header.frame_id = frame_id;
  m->header.stamp = stamp;
  m->ns = ns;
  m->id = id;
  m->type = type;
  m->action = visualization_msgs::Marker::ADD;
  m->pose.position = geometry_msgs::Point();
  m->pose.orientation.x = 0.0;
  m->pose.orientation.y = 0.0;
  m->pose.orientation.z = 0.0;
  m->pose.orientation.w = 1.0;
  // TRIANGLE_LIST and SPHERE need a non-zero scale on every axis (rviz warns otherwise); line
  // types use scale.x only.
  m->scale.x = 1.0;
  m->scale.y = 1.0;
  m->scale.z = 1.0;
  m->color = makeColour(1.0, 1.0, 1.0, 1.0);
  m->lifetime = ros::Duration(0.0);
  m->frame_locked = false;
  m->points.clear();
  m->colors.clear();
  m->text.clear();
  m->mesh_resource.clear();
  m->mesh_use_embedded_materials = false;
}

void setDelete(visualization_msgs::Marker* m) {
  m->action = visualization_msgs::Marker::DELETE;
  m->points.clear();
  m->colors.clear();
  m->text.clear();
}

void addTriangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                 visualization_msgs::Marker* m) {
  m->points.push_back(toPoint(a));
  m->points.push_back(toPoint(b));
  m->points.push_back(toPoint(c));
}

void addQuad(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
             const Eigen::Vector3d& d, visualization_msgs::Marker* m) {
  addTriangle(a, b, c, m);
  addTriangle(a, c, d, m);
}

/// sign(v)·|v|^e, the "signed power" of superquadric parametrisations.
double signedPow(double v, double e) { return std::copysign(std::pow(std::abs(v), e), v); }

/// A point on the super-ellipsoid F = 1 of Barrier::superEllipsoid at latitude η ∈ [−π/2, π/2]
/// and longitude ω. With ρ = spow(cos η, 2/n): |x/a|^r + |y/b|^r = ρ^r (cos²ω + sin²ω), so
/// F = ρ^n + |sin η|² = cos²η + sin²η = 1 exactly, for any r, n.
Eigen::Vector3d superEllipsoidPoint(const Eigen::Vector3d& center, const Eigen::Vector3d& axes,
                                    double r, double n, int lat, int lon) {
  const int num_lat = kSuperEllipsoidLatitudeSegments;
  const int num_lon = kSuperEllipsoidLongitudeSegments;
  if (lat <= 0) return center - Eigen::Vector3d(0.0, 0.0, axes.z());
  if (lat >= num_lat) return center + Eigen::Vector3d(0.0, 0.0, axes.z());
  const double eta = -0.5 * kPi + kPi * lat / num_lat;
  const double omega = 2.0 * kPi * (lon % num_lon) / num_lon;
  const double rho = signedPow(std::cos(eta), 2.0 / n);
  return center + Eigen::Vector3d(axes.x() * rho * signedPow(std::cos(omega), 2.0 / r),
                                  axes.y() * rho * signedPow(std::sin(omega), 2.0 / r),
                                  axes.z() * signedPow(std::sin(eta), 2.0 / n));
}

/// The closed triangle mesh of a super-ellipsoid (one triangle per quad at the poles).
void superEllipsoidMesh(const Eigen::Vector3d& center, const Eigen::Vector3d& axes, double r,
                        double n, visualization_msgs::Marker* m) {
  const int num_lat = kSuperEllipsoidLatitudeSegments;
  const int num_lon = kSuperEllipsoidLongitudeSegments;
  m->points.reserve(3 * 2 * num_lon * (num_lat - 1));
  for (int i = 0; i < num_lat; ++i) {
    for (int j = 0; j < num_lon; ++j) {
      const Eigen::Vector3d a = superEllipsoidPoint(center, axes, r, n, i, j);
      const Eigen::Vector3d b = superEllipsoidPoint(center, axes, r, n, i, j + 1);
      const Eigen::Vector3d c = superEllipsoidPoint(center, axes, r, n, i + 1, j + 1);
      const Eigen::Vector3d d = superEllipsoidPoint(center, axes, r, n, i + 1, j);
      if (i == 0) {
        addTriangle(a, c, d, m);  // a == b: the south pole
      } else if (i == num_lat - 1) {
        addTriangle(a, b, c, m);  // c == d: the north pole
      } else {
        addQuad(a, b, c, d, m);
      }
    }
  }
}

/// rviz shades TRIANGLE_LISTs by their ambient colour only (no normals), so an opaque mesh is a
/// flat silhouette: bake a Lambert term from a fixed light above and behind the default camera
/// of config/cbf_teleop.rviz (at the −x, −y corner) into per-face colours (rviz multiplies them
/// by color.a).
void bakeShading(const Eigen::Vector3d& center, const Eigen::Vector3d& rgb,
                 visualization_msgs::Marker* m) {
  const Eigen::Vector3d light = Eigen::Vector3d(-0.45, -0.3, 0.85).normalized();
  m->colors.clear();
  m->colors.reserve(m->points.size() / 3);
  for (size_t k = 0; k + 2 < m->points.size(); k += 3) {
    const Eigen::Vector3d a(m->points[k].x, m->points[k].y, m->points[k].z);
    const Eigen::Vector3d b(m->points[k + 1].x, m->points[k + 1].y, m->points[k + 1].z);
    const Eigen::Vector3d c(m->points[k + 2].x, m->points[k + 2].y, m->points[k + 2].z);
    Eigen::Vector3d normal = (b - a).cross(c - a);
    if (((a + b + c) / 3.0 - center).dot(normal) < 0.0) normal = -normal;  // outward
    const double norm = normal.norm();
    const double lambert = norm > 0.0 ? std::max(0.0, normal.dot(light) / norm) : 1.0;
    m->colors.push_back(rgba(rgb * (0.4 + 0.6 * lambert), 1.0));
  }
}

/// Accumulates the markers of one constraint with the barriers that colour them.
class ConstraintBuilder {
 public:
  ConstraintBuilder(const std::string& frame_id, const ros::Time& stamp, ConstraintMarkers* out)
      : frame_id_(frame_id), stamp_(stamp), out_(out) {}

  /// Starts constraint `name` in namespace `ns`.
  void begin(const std::string& name, const std::string& ns) {
    entries_.push_back(Entry{name, ns, {}, {}});
    next_id_ = 0;
  }

  /// A new marker of the current constraint with the next id. `part` is the barrier name
  /// suffix ("x_min"; "" = every barrier of the constraint; nullptr = none) that colours it.
  visualization_msgs::Marker* add(int type, const std_msgs::ColorRGBA& colour, bool surface,
                                  const char* part) {
    Entry& e = entries_.back();
    out_->array.markers.emplace_back();
    visualization_msgs::Marker* m = &out_->array.markers.back();
    resetMarker(frame_id_, stamp_, e.ns, next_id_++, type, m);
    m->color = colour;
    if (type == visualization_msgs::Marker::LINE_LIST ||
        type == visualization_msgs::Marker::LINE_STRIP) {
      m->scale.x = kLineWidthM;
      m->scale.y = 0.0;
      m->scale.z = 0.0;
    }
    const int index = static_cast<int>(out_->array.markers.size()) - 1;
    out_->normal_colours.push_back(colour);
    out_->is_surface.push_back(surface);
    if (part != nullptr) {
      if (part[0] == '\0') {
        e.whole.push_back(index);
      } else {
        e.parts.emplace_back(e.name + "/" + part, index);
      }
    }
    return m;
  }

  /// Fills the barrier → marker mapping of `out`. Each constraint expects the barrier names of
  /// its parts ("<name>/x_min", …), or "<name>" when it has none; a barrier goes to the first
  /// constraint in list order that expects its name and has not got it yet (so two constraints
  /// with one name are told apart by order). A barrier no constraint expects goes to the
  /// longest constraint name it starts with ("<name>/…"), colouring that one's whole markers.
  void mapBarriers(const std::vector<NamedBarrier>& barriers) {
    out_->markers_of_barrier.assign(barriers.size(), {});
    out_->constraint_of_barrier.assign(barriers.size(), -1);
    std::vector<std::vector<std::pair<std::string, bool>>> expected(entries_.size());
    for (size_t c = 0; c < entries_.size(); ++c) {
      for (const auto& part : entries_[c].parts) {
        bool seen = false;
        for (const auto& e : expected[c]) seen = seen || e.first == part.first;
        if (!seen) expected[c].emplace_back(part.first, false);
      }
      if (expected[c].empty()) expected[c].emplace_back(entries_[c].name, false);
    }
    for (size_t b = 0; b < barriers.size(); ++b) {
      const std::string& name = barriers[b].name;
      int owner = -1;
      for (size_t c = 0; c < entries_.size() && owner < 0; ++c) {
        for (auto& e : expected[c]) {
          if (!e.second && e.first == name) {
            e.second = true;
            owner = static_cast<int>(c);
            break;
          }
        }
      }
      const bool expected_owner = owner >= 0;
      for (size_t c = 0; c < entries_.size() && !expected_owner; ++c) {
        const std::string& cname = entries_[c].name;
        const bool prefix = name.size() > cname.size() &&
                            name.compare(0, cname.size(), cname) == 0 && name[cname.size()] == '/';
        if (prefix && (owner < 0 || cname.size() > entries_[owner].name.size())) {
          owner = static_cast<int>(c);
        }
      }
      if (owner < 0) continue;
      out_->constraint_of_barrier[b] = owner;
      std::vector<int>& markers = out_->markers_of_barrier[b];
      for (const auto& part : entries_[owner].parts) {
        if (part.first == name) markers.push_back(part.second);
      }
      markers.insert(markers.end(), entries_[owner].whole.begin(), entries_[owner].whole.end());
      std::sort(markers.begin(), markers.end());
    }
  }

 private:
  struct Entry {
    std::string name;
    std::string ns;
    std::vector<std::pair<std::string, int>> parts;  ///< Barrier name → marker index.
    std::vector<int> whole;                          ///< Coloured by every barrier.
  };
  const std::string& frame_id_;
  ros::Time stamp_;
  ConstraintMarkers* out_;
  std::vector<Entry> entries_;
  int next_id_ = 0;
};

/// Builds each constraint type's markers.
struct ConstraintVisitor {
  ConstraintBuilder* builder;

  void operator()(const BoxSpec& s) const {
    const Eigen::Vector3d lo = s.min_m;
    const Eigen::Vector3d hi = s.max_m;
    auto corner = [&](int bits) {
      return Eigen::Vector3d((bits & 1) ? hi.x() : lo.x(), (bits & 2) ? hi.y() : lo.y(),
                             (bits & 4) ? hi.z() : lo.z());
    };
    visualization_msgs::Marker* edges =
        builder->add(visualization_msgs::Marker::LINE_LIST, rgba(kWallRgb, kLineAlpha), false, "");
    for (int i = 0; i < 8; ++i) {
      for (int bit = 1; bit < 8; bit <<= 1) {
        if ((i & bit) == 0) {
          edges->points.push_back(toPoint(corner(i)));
          edges->points.push_back(toPoint(corner(i | bit)));
        }
      }
    }
    static const char* const kParts[3][2] = {
        {"x_min", "x_max"}, {"y_min", "y_max"}, {"z_min", "z_max"}};
    for (int axis = 0; axis < 3; ++axis) {
      const int u = (axis + 1) % 3;
      const int v = (axis + 2) % 3;
      for (int side = 0; side < 2; ++side) {
        visualization_msgs::Marker* face =
            builder->add(visualization_msgs::Marker::TRIANGLE_LIST, rgba(kWallRgb, kFaceAlpha),
                         true, kParts[axis][side]);
        Eigen::Vector3d q[4];
        for (int k = 0; k < 4; ++k) {
          q[k][axis] = side == 0 ? lo[axis] : hi[axis];
          q[k][u] = (k == 1 || k == 2) ? hi[u] : lo[u];
          q[k][v] = (k >= 2) ? hi[v] : lo[v];
        }
        addQuad(q[0], q[1], q[2], q[3], face);
      }
    }
  }

  void operator()(const TubeSpec& s) const {
    const int segments = kCircleSegments;
    auto at = [&](double radius, int k, double z) {
      const double angle = 2.0 * kPi * (k % segments) / segments;
      return Eigen::Vector3d(s.center_xy_m.x() + radius * std::cos(angle),
                             s.center_xy_m.y() + radius * std::sin(angle), z);
    };
    const double radii[2] = {s.inner_radius_m, s.outer_radius_m};
    static const char* const kSides[2] = {"inner", "outer"};
    for (int w = 0; w < 2; ++w) {
      visualization_msgs::Marker* side = builder->add(visualization_msgs::Marker::TRIANGLE_LIST,
                                                      rgba(kWallRgb, kFaceAlpha), true, kSides[w]);
      for (int k = 0; k < segments; ++k) {
        addQuad(at(radii[w], k, s.z_min_m), at(radii[w], k + 1, s.z_min_m),
                at(radii[w], k + 1, s.z_max_m), at(radii[w], k, s.z_max_m), side);
      }
    }
    const double heights[2] = {s.z_min_m, s.z_max_m};
    static const char* const kBounds[2] = {"z_min", "z_max"};
    for (int h = 0; h < 2; ++h) {
      visualization_msgs::Marker* cap = builder->add(visualization_msgs::Marker::TRIANGLE_LIST,
                                                     rgba(kWallRgb, kCapAlpha), true, kBounds[h]);
      for (int k = 0; k < segments; ++k) {
        addQuad(at(radii[0], k, heights[h]), at(radii[1], k, heights[h]),
                at(radii[1], k + 1, heights[h]), at(radii[0], k + 1, heights[h]), cap);
      }
    }
    for (int h = 0; h < 2; ++h) {
      for (int w = 0; w < 2; ++w) {
        visualization_msgs::Marker* ring = builder->add(
            visualization_msgs::Marker::LINE_STRIP, rgba(kWallRgb, kLineAlpha), false, kBounds[h]);
        for (int k = 0; k <= segments; ++k) {
          ring->points.push_back(toPoint(at(radii[w], k, heights[h])));
        }
      }
    }
  }

  void operator()(const SuperEllipsoidSpec& s) const {
    visualization_msgs::Marker* body = builder->add(visualization_msgs::Marker::TRIANGLE_LIST,
                                                    rgba(kObstacleRgb, 1.0), true, nullptr);
    superEllipsoidMesh(s.center_m, s.half_extents_m, s.exponent_r, s.exponent_n, body);
    bakeShading(s.center_m, kObstacleRgb, body);
    visualization_msgs::Marker* safety =
        builder->add(visualization_msgs::Marker::TRIANGLE_LIST,
                     rgba(kKeepOutRgb, kSafetySurfaceAlpha), true, "");
    const Eigen::Vector3d axes = s.half_extents_m.array() + s.clearance_m;
    superEllipsoidMesh(s.center_m, axes, s.exponent_r, s.exponent_n, safety);
  }

  void operator()(const HalfSpaceSpec& s) const {
    const Eigen::Vector3d n = s.normal.normalized();
    const Eigen::Vector3d origin = n * s.offset_m;  // the plane's point nearest the origin
    int least = 0;
    n.cwiseAbs().minCoeff(&least);
    const Eigen::Vector3d u = n.cross(Eigen::Vector3d::Unit(least)).normalized();
    const Eigen::Vector3d v = n.cross(u);
    const double half = 0.5 * kHalfSpacePatchSizeM;
    const Eigen::Vector3d q[4] = {origin - half * u - half * v, origin + half * u - half * v,
                                  origin + half * u + half * v, origin - half * u + half * v};
    visualization_msgs::Marker* patch = builder->add(visualization_msgs::Marker::TRIANGLE_LIST,
                                                     rgba(kWallRgb, kFaceAlpha), true, "");
    addQuad(q[0], q[1], q[2], q[3], patch);
    visualization_msgs::Marker* outline =
        builder->add(visualization_msgs::Marker::LINE_STRIP, rgba(kWallRgb, kLineAlpha), false, "");
    for (int k = 0; k <= 4; ++k) outline->points.push_back(toPoint(q[k % 4]));
    visualization_msgs::Marker* arrow =
        builder->add(visualization_msgs::Marker::ARROW, rgba(kWallRgb, kLineAlpha), false, "");
    arrow->scale.x = 0.02;  // shaft diameter
    arrow->scale.y = 0.04;  // head diameter
    arrow->scale.z = 0.06;  // head length
    arrow->points.push_back(toPoint(origin));
    arrow->points.push_back(toPoint(origin + kHalfSpaceNormalLengthM * n));
  }

  void operator()(const SphereSpec& s) const {
    const std_msgs::ColorRGBA colour =
        s.keep_out ? rgba(kKeepOutRgb, kKeepOutSphereAlpha) : rgba(kKeepInRgb, kKeepInSphereAlpha);
    visualization_msgs::Marker* sphere =
        builder->add(visualization_msgs::Marker::SPHERE, colour, true, "");
    sphere->pose.position = toPoint(s.center_m);
    sphere->scale.x = sphere->scale.y = sphere->scale.z = 2.0 * s.radius_m;
  }

  /// Constraints without a place in space (the horizontal speed limit) have no markers; their
  /// state shows in the label.
  template <typename Spec>
  void operator()(const Spec& /*spec*/) const {}
};

const std::string& specName(const ConstraintSpec& spec) {
  return std::visit([](const auto& s) -> const std::string& { return s.name; }, spec);
}

std_msgs::ColorRGBA modeColour(FlightMode mode, double alpha) {
  switch (mode) {
    case FlightMode::kDisarmed:
      return makeColour(0.6, 0.6, 0.6, alpha);
    case FlightMode::kArmed:
      return makeColour(0.95, 0.95, 0.95, alpha);
    case FlightMode::kFailsafe:
      return makeColour(1.0, 0.55, 0.0, alpha);
    case FlightMode::kEmergency:
      return makeColour(1.0, 0.1, 0.1, alpha);
  }
  return makeColour(1.0, 1.0, 1.0, alpha);
}

void setArrow(const Eigen::Vector3d& from, const Eigen::Vector3d& acceleration_mps2,
              const std_msgs::ColorRGBA& colour, visualization_msgs::Marker* m) {
  m->scale.x = 0.015;  // shaft diameter [m]
  m->scale.y = 0.03;   // head diameter [m]
  m->scale.z = 0.04;   // head length [m] (rviz clamps it to the arrow's length)
  m->color = colour;
  m->points.push_back(toPoint(from));
  m->points.push_back(toPoint(from + kArrowScaleMPerMps2 * acceleration_mps2));
}

/// Appends `title` and the names of the barriers in `state` (at most kMaxNames, then "+k more").
void appendBarrierNames(const RectifierResult& result, const std::vector<NamedBarrier>& barriers,
                        Highlight state, const char* title, std::string* text) {
  constexpr int kMaxNames = 4;
  const int n = std::min({result.num_barriers, kMaxBarriers, static_cast<int>(barriers.size())});
  int count = 0;
  for (int i = 0; i < n; ++i) {
    if (barrierHighlight(result.barriers[i]) != state) continue;
    if (count < kMaxNames) {
      *text += count == 0 ? title : ", ";
      *text += barriers[i].name;
    }
    ++count;
  }
  if (count > kMaxNames) *text += " +" + std::to_string(count - kMaxNames) + " more";
}

}  // namespace

Highlight barrierHighlight(const BarrierStatus& status) {
  // `!(h >= 0)` also flags a NaN h of an engaged barrier as violated.
  if (status.engaged && !(status.h_m >= 0.0)) return Highlight::kViolated;
  if (status.active) return Highlight::kActive;
  return Highlight::kNormal;
}

void accumulateHighlights(const RectifierResult* result, std::vector<Highlight>* states) {
  if (result == nullptr) return;
  const int n = std::min({result->num_barriers, kMaxBarriers, static_cast<int>(states->size())});
  for (int i = 0; i < n; ++i) {
    (*states)[i] = std::max((*states)[i], barrierHighlight(result->barriers[i]));
  }
}

ConstraintMarkers buildConstraintMarkers(const std::vector<ConstraintSpec>& specs,
                                         const std::vector<NamedBarrier>& barriers,
                                         const std::string& frame_id, const ros::Time& stamp) {
  ConstraintMarkers out;
  ConstraintBuilder builder(frame_id, stamp, &out);
  std::map<std::string, int> ns_uses;
  for (size_t i = 0; i < specs.size(); ++i) {
    const std::string& name = specName(specs[i]);
    std::string ns = "constraints/" + name;
    if (ns_uses[ns]++ > 0) ns += "#" + std::to_string(i);
    builder.begin(name, ns);
    std::visit(ConstraintVisitor{&builder}, specs[i]);
  }
  builder.mapBarriers(barriers);
  out.marker_states.assign(out.array.markers.size(), Highlight::kNormal);
  return out;
}

bool recolourConstraintMarkers(const std::vector<Highlight>& barrier_states,
                               ConstraintMarkers* markers) {
  std::vector<Highlight>& states = markers->marker_states;
  std::fill(states.begin(), states.end(), Highlight::kNormal);
  const size_t n = std::min(barrier_states.size(), markers->markers_of_barrier.size());
  for (size_t b = 0; b < n; ++b) {
    for (int m : markers->markers_of_barrier[b]) states[m] = std::max(states[m], barrier_states[b]);
  }
  bool changed = false;
  for (size_t m = 0; m < markers->array.markers.size(); ++m) {
    std_msgs::ColorRGBA colour = markers->normal_colours[m];
    const bool surface = markers->is_surface[m];
    if (states[m] == Highlight::kActive) {
      colour = kActiveColour;
      colour.a =
          surface ? std::max<float>(kActiveSurfaceAlpha, markers->normal_colours[m].a) : 1.0f;
    } else if (states[m] == Highlight::kViolated) {
      colour = kViolatedColour;
      colour.a =
          surface ? std::max<float>(kViolatedSurfaceAlpha, markers->normal_colours[m].a) : 1.0f;
    }
    visualization_msgs::Marker& marker = markers->array.markers[m];
    if (!sameColour(marker.color, colour)) {
      marker.color = colour;
      changed = true;
    }
  }
  return changed;
}

PositionTrail::PositionTrail(int capacity, double min_spacing_m)
    : points_(static_cast<size_t>(std::max(capacity, 2)), Eigen::Vector3d::Zero()),
      min_spacing_m_(min_spacing_m) {}

bool PositionTrail::push(const Eigen::Vector3d& position_m) {
  if (!position_m.allFinite()) return false;
  const int cap = capacity();
  if (size_ > 0 && (position_m - at(size_ - 1)).norm() < min_spacing_m_) return false;
  if (size_ < cap) {
    points_[(head_ + size_) % cap] = position_m;
    ++size_;
  } else {
    points_[head_] = position_m;
    head_ = (head_ + 1) % cap;
  }
  return true;
}

void PositionTrail::clear() {
  head_ = 0;
  size_ = 0;
}

const Eigen::Vector3d& PositionTrail::at(int i) const { return points_[(head_ + i) % capacity()]; }

std::string labelText(const SupervisorDecision& decision, const RectifierResult* result,
                      const Expertise& expertise, const std::vector<NamedBarrier>& barriers) {
  std::string text = toString(decision.mode);
  // The reason repeats the mode ("armed") or starts with it ("failsafe: pose lost, …").
  const char* reason = decision.reason != nullptr ? decision.reason : "";
  const char* mode = toString(decision.mode);
  const size_t mode_len = std::strlen(mode);
  if (strncasecmp(reason, mode, mode_len) == 0) {
    reason += mode_len;
    if (reason[0] == ':') ++reason;
    while (reason[0] == ' ') ++reason;
  }
  if (reason[0] != '\0') text += std::string(" (") + reason + ")";
  if (decision.qp_relaxed) text += ", QP relaxed";
  if (decision.rectifier_failed) text += ", rectifier failed";

  char line[160];
  if (result != nullptr) {
    const double override_mps2 = (result->u_hat_mps2 - result->u_mps2).norm();
    std::snprintf(line, sizeof(line), "\noverride |u_hat - u| = %.2f m/s^2%s", override_mps2,
                  result->overridden ? " (overridden)" : "");
  } else {
    std::snprintf(line, sizeof(line), "\noverride: rectifier not running");
  }
  text += line;
  if (result != nullptr) {
    appendBarrierNames(*result, barriers, Highlight::kViolated, "\nviolated: ", &text);
    appendBarrierNames(*result, barriers, Highlight::kActive, "\nactive: ", &text);
  }
  std::snprintf(line, sizeof(line),
                "\nexpertise (eq. 21) over %.1f s: roll %.3g rad^2, pitch %.3g rad^2",
                expertise.duration_s, expertise.roll_rad2, expertise.pitch_rad2);
  text += line;
  std::snprintf(line, sizeof(line), "\nthrust %.3g N^2, acceleration %.3g m^2/s^4",
                expertise.thrust_n2, expertise.acceleration_m2ps4);
  text += line;
  return text;
}

void buildMovingMarkers(const std::string& frame_id, const ros::Time& stamp,
                        const ros::Duration& lifetime, const VehicleState& state,
                        const RectifierResult* result, const SupervisorDecision& decision,
                        const Expertise& expertise, const std::vector<NamedBarrier>& barriers,
                        const PositionTrail& trail, visualization_msgs::MarkerArray* out) {
  out->markers.resize(5);
  visualization_msgs::Marker& vehicle = out->markers[0];
  visualization_msgs::Marker& path = out->markers[1];
  visualization_msgs::Marker& pilot = out->markers[2];
  visualization_msgs::Marker& rectified = out->markers[3];
  visualization_msgs::Marker& label = out->markers[4];
  resetMarker(frame_id, stamp, kVehicleNs, 0, visualization_msgs::Marker::SPHERE, &vehicle);
  resetMarker(frame_id, stamp, kTrailNs, 0, visualization_msgs::Marker::LINE_STRIP, &path);
  resetMarker(frame_id, stamp, kPilotArrowNs, 0, visualization_msgs::Marker::ARROW, &pilot);
  resetMarker(frame_id, stamp, kRectifiedArrowNs, 0, visualization_msgs::Marker::ARROW, &rectified);
  resetMarker(frame_id, stamp, kLabelNs, 0, visualization_msgs::Marker::TEXT_VIEW_FACING, &label);
  for (visualization_msgs::Marker& m : out->markers) m.lifetime = lifetime;

  const Eigen::Vector3d& p = state.position_m;
  const bool have_position = p.allFinite();
  if (have_position) {
    vehicle.pose.position = toPoint(p);
    vehicle.scale.x = vehicle.scale.y = vehicle.scale.z = kVehicleDiameterM;
    vehicle.color = modeColour(decision.mode, decision.pose_fresh ? 1.0 : 0.35);
  } else {
    setDelete(&vehicle);
  }

  if (trail.size() >= 2) {
    path.scale.x = 0.008;
    path.scale.y = 0.0;
    path.scale.z = 0.0;
    path.color = makeColour(0.85, 0.85, 0.85, 0.8);
    path.points.reserve(static_cast<size_t>(trail.capacity()));
    for (int i = 0; i < trail.size(); ++i) path.points.push_back(toPoint(trail.at(i)));
  } else {
    setDelete(&path);
  }

  const bool have_arrows = have_position && result != nullptr && result->u_mps2.allFinite() &&
                           result->u_hat_mps2.allFinite();
  if (have_arrows) {
    setArrow(p, result->u_mps2, makeColour(0.15, 0.35, 1.0, 1.0), &pilot);
    setArrow(p, result->u_hat_mps2,
             result->overridden ? makeColour(1.0, 0.5, 0.0, 1.0) : makeColour(0.1, 0.85, 0.2, 1.0),
             &rectified);
  } else {
    setDelete(&pilot);
    setDelete(&rectified);
  }

  const Eigen::Vector3d anchor =
      (have_position ? p : Eigen::Vector3d::Zero()) + Eigen::Vector3d(0.0, 0.0, kLabelOffsetM);
  label.pose.position = toPoint(anchor);
  label.scale.x = 0.0;
  label.scale.y = 0.0;
  label.scale.z = kLabelTextHeightM;
  label.color = modeColour(decision.mode, 1.0);
  if (decision.mode == FlightMode::kDisarmed) label.color = makeColour(0.85, 0.85, 0.85, 1.0);
  label.text = labelText(decision, result, expertise, barriers);
}

PublishThrottle::PublishThrottle(double rate_hz)
    : period_s_(std::isfinite(rate_hz) && rate_hz > 0.0 ? 1.0 / rate_hz : 1.0) {}

bool PublishThrottle::ready(double t_s) {
  // Steps at k·10 ms computed in floating point may land a hair before the due time.
  constexpr double kToleranceS = 1e-6;
  if (!std::isfinite(t_s)) return false;
  if (!started_ || t_s < last_s_) {
    started_ = true;
    last_s_ = t_s;
    next_s_ = t_s + period_s_;
    return true;
  }
  last_s_ = t_s;
  if (t_s + kToleranceS < next_s_) return false;
  next_s_ += period_s_;
  if (next_s_ <= t_s) next_s_ = t_s + period_s_;  // fell behind (a pause): restart the phase
  return true;
}

}  // namespace wrapper
}  // namespace cbf_teleop
