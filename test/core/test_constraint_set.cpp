// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// ConstraintSpec validation and expansion into named scalar barriers (eq. (14), (17), (19)/(20)).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "cbf_teleop/core/constraint_set.h"

namespace cbf_teleop {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Distinct poles per direction so that a mix-up shows: horizontal k₁ = 3, k₀ = 2; vertical
/// k₁ = 9, k₀ = 20.
PoleConfig distinctPoles() {
  PoleConfig poles;
  poles.horizontal = {1.0, 2.0};
  poles.vertical = {4.0, 5.0};
  return poles;
}

BoxSpec box(const std::string& name = "box") {
  BoxSpec b;
  b.name = name;
  b.min_m = Eigen::Vector3d(-1.0, -2.0, 0.6);
  b.max_m = Eigen::Vector3d(1.5, 2.5, 1.0);
  return b;
}

TubeSpec tube() {
  TubeSpec t;
  t.name = "tube";
  t.center_xy_m = Eigen::Vector2d(0.3, -0.2);
  t.inner_radius_m = 0.6;
  t.outer_radius_m = 0.8;
  t.z_min_m = 0.6;
  t.z_max_m = 1.0;
  return t;
}

SuperEllipsoidSpec obstacle() {
  SuperEllipsoidSpec o;
  o.name = "obstacle";
  o.center_m = Eigen::Vector3d(0.1, -0.2, 0.4);
  o.half_extents_m = Eigen::Vector3d(0.1, 0.2, 0.4);
  o.exponent_r = 4.0;
  o.exponent_n = 6.0;
  o.clearance_m = 0.25;
  return o;
}

HalfSpaceSpec halfSpace() {
  HalfSpaceSpec h;
  h.name = "wall";
  h.normal = Eigen::Vector3d(1.0, 0.0, 0.0);
  h.offset_m = -0.5;
  return h;
}

SphereSpec sphere(const std::string& name = "ball") {
  SphereSpec s;
  s.name = name;
  s.center_m = Eigen::Vector3d(0.2, 0.3, 0.8);
  s.radius_m = 0.15;
  s.keep_out = true;
  return s;
}

SpeedLimitSpec speedLimit() {
  SpeedLimitSpec s;
  s.name = "speed";
  s.max_horizontal_speed_mps = 1.2;
  s.rate_per_s = 2.0;
  return s;
}

std::vector<NamedBarrier> build(const std::vector<ConstraintSpec>& specs) {
  std::vector<NamedBarrier> out;
  const std::vector<std::string> errors = buildBarriers(specs, distinctPoles(), &out);
  EXPECT_TRUE(errors.empty()) << (errors.empty() ? "" : errors.front());
  return out;
}

const NamedBarrier* find(const std::vector<NamedBarrier>& barriers, const std::string& name) {
  for (const NamedBarrier& b : barriers) {
    if (b.name == name) return &b;
  }
  return nullptr;
}

/// h of a half-space barrier by its documented formula h = n·r − d.
double halfSpaceH(const Barrier& b, const Eigen::Vector3d& r) {
  return b.normal.dot(r) - b.offset_m;
}

void expectHorizontalGains(const NamedBarrier& b) {
  EXPECT_FALSE(b.vertical) << b.name;
  EXPECT_DOUBLE_EQ(b.gains.k1_per_s, 3.0) << b.name;
  EXPECT_DOUBLE_EQ(b.gains.k0_per_s2, 2.0) << b.name;
}

void expectVerticalGains(const NamedBarrier& b) {
  EXPECT_TRUE(b.vertical) << b.name;
  EXPECT_DOUBLE_EQ(b.gains.k1_per_s, 9.0) << b.name;
  EXPECT_DOUBLE_EQ(b.gains.k0_per_s2, 20.0) << b.name;
}

/// True when some error contains every one of `parts`.
bool hasError(const std::vector<std::string>& errors, const std::vector<std::string>& parts) {
  for (const std::string& e : errors) {
    bool all = true;
    for (const std::string& p : parts) all = all && e.find(p) != std::string::npos;
    if (all) return true;
  }
  return false;
}

std::string joined(const std::vector<std::string>& errors) {
  std::string s;
  for (const std::string& e : errors) s += "\n  " + e;
  return s;
}

// ---------------------------------------------------------------------------------------------
// Expansion.
// ---------------------------------------------------------------------------------------------

TEST(ConstraintSet, BoxExpandsToSixNamedFacesWithGainsByDirection) {
  const std::vector<NamedBarrier> barriers = build({box()});
  ASSERT_EQ(barriers.size(), 6u);
  const char* const names[] = {"box/x_min", "box/x_max", "box/y_min",
                               "box/y_max", "box/z_min", "box/z_max"};
  for (const char* name : names) ASSERT_NE(find(barriers, name), nullptr) << name;

  // Each face: a half-space with h = 0 on the face and h = the distance inside (eq. (14)).
  struct Face {
    const char* name;
    Eigen::Vector3d on_face;
    Eigen::Vector3d inward;
    bool vertical;
  };
  const Face faces[] = {
      {"box/x_min", {-1.0, 0.1, 0.8}, {1, 0, 0}, false},
      {"box/x_max", {1.5, 0.1, 0.8}, {-1, 0, 0}, false},
      {"box/y_min", {0.2, -2.0, 0.8}, {0, 1, 0}, false},
      {"box/y_max", {0.2, 2.5, 0.8}, {0, -1, 0}, false},
      {"box/z_min", {0.2, 0.1, 0.6}, {0, 0, 1}, true},
      {"box/z_max", {0.2, 0.1, 1.0}, {0, 0, -1}, true},
  };
  for (const Face& f : faces) {
    SCOPED_TRACE(f.name);
    const NamedBarrier& b = *find(barriers, f.name);
    EXPECT_EQ(b.barrier.shape, BarrierShape::kHalfSpace);
    EXPECT_NEAR((b.barrier.normal - f.inward).norm(), 0.0, 1e-15);
    EXPECT_NEAR(halfSpaceH(b.barrier, f.on_face), 0.0, 1e-12);
    EXPECT_NEAR(halfSpaceH(b.barrier, f.on_face + 0.1 * f.inward), 0.1, 1e-12);
    EXPECT_NEAR(halfSpaceH(b.barrier, f.on_face - 0.3 * f.inward), -0.3, 1e-12);
    if (f.vertical) {
      expectVerticalGains(b);
    } else {
      expectHorizontalGains(b);
    }
  }
}

TEST(ConstraintSet, BoxNameIsThePrefix) {
  const std::vector<NamedBarrier> barriers = build({box("room")});
  ASSERT_EQ(barriers.size(), 6u);
  for (const NamedBarrier& b : barriers) EXPECT_EQ(b.name.rfind("room/", 0), 0u) << b.name;
  EXPECT_NE(find(barriers, "room/z_max"), nullptr);
}

TEST(ConstraintSet, TubeExpandsToFourBarriers) {
  const std::vector<NamedBarrier> barriers = build({tube()});
  ASSERT_EQ(barriers.size(), 4u);
  const NamedBarrier* inner = find(barriers, "tube/inner");
  const NamedBarrier* outer = find(barriers, "tube/outer");
  const NamedBarrier* floor = find(barriers, "tube/z_min");
  const NamedBarrier* ceiling = find(barriers, "tube/z_max");
  ASSERT_NE(inner, nullptr);
  ASSERT_NE(outer, nullptr);
  ASSERT_NE(floor, nullptr);
  ASSERT_NE(ceiling, nullptr);

  // eq. (17): R_min² ≤ ρ² is a keep-out cylinder, ρ² ≤ R_max² a keep-in one, about the centre.
  EXPECT_EQ(inner->barrier.shape, BarrierShape::kVerticalCylinder);
  EXPECT_TRUE(inner->barrier.keep_out);
  EXPECT_DOUBLE_EQ(inner->barrier.radius_m, 0.6);
  EXPECT_EQ(outer->barrier.shape, BarrierShape::kVerticalCylinder);
  EXPECT_FALSE(outer->barrier.keep_out);
  EXPECT_DOUBLE_EQ(outer->barrier.radius_m, 0.8);
  for (const NamedBarrier* b : {inner, outer}) {
    EXPECT_DOUBLE_EQ(b->barrier.center_m.x(), 0.3) << b->name;
    EXPECT_DOUBLE_EQ(b->barrier.center_m.y(), -0.2) << b->name;
    expectHorizontalGains(*b);
  }

  EXPECT_EQ(floor->barrier.shape, BarrierShape::kHalfSpace);
  EXPECT_NEAR(halfSpaceH(floor->barrier, {5.0, 5.0, 0.6}), 0.0, 1e-12);
  EXPECT_NEAR(halfSpaceH(floor->barrier, {5.0, 5.0, 0.8}), 0.2, 1e-12);
  EXPECT_EQ(ceiling->barrier.shape, BarrierShape::kHalfSpace);
  EXPECT_NEAR(halfSpaceH(ceiling->barrier, {5.0, 5.0, 1.0}), 0.0, 1e-12);
  EXPECT_NEAR(halfSpaceH(ceiling->barrier, {5.0, 5.0, 0.8}), 0.2, 1e-12);
  expectVerticalGains(*floor);
  expectVerticalGains(*ceiling);
}

TEST(ConstraintSet, SuperEllipsoidSemiAxesAreHalfExtentsPlusClearance) {
  const std::vector<NamedBarrier> barriers = build({obstacle()});
  ASSERT_EQ(barriers.size(), 1u);
  const NamedBarrier& b = barriers[0];
  EXPECT_EQ(b.name, "obstacle");
  EXPECT_EQ(b.barrier.shape, BarrierShape::kSuperEllipsoid);
  EXPECT_NEAR(b.barrier.semi_axes_m.x(), 0.35, 1e-15);
  EXPECT_NEAR(b.barrier.semi_axes_m.y(), 0.45, 1e-15);
  EXPECT_NEAR(b.barrier.semi_axes_m.z(), 0.65, 1e-15);
  EXPECT_EQ(b.barrier.center_m, Eigen::Vector3d(0.1, -0.2, 0.4));
  EXPECT_DOUBLE_EQ(b.barrier.exponent_r, 4.0);
  EXPECT_DOUBLE_EQ(b.barrier.exponent_n, 6.0);
  expectHorizontalGains(b);
}

TEST(ConstraintSet, ZeroClearanceKeepsTheHalfExtents) {
  SuperEllipsoidSpec o = obstacle();
  o.clearance_m = 0.0;
  const std::vector<NamedBarrier> barriers = build({o});
  ASSERT_EQ(barriers.size(), 1u);
  EXPECT_EQ(barriers[0].barrier.semi_axes_m, Eigen::Vector3d(0.1, 0.2, 0.4));
}

TEST(ConstraintSet, SphereIsOneHorizontalBarrier) {
  SphereSpec keep_in = sphere("inside");
  keep_in.keep_out = false;
  const std::vector<NamedBarrier> barriers = build({sphere(), keep_in});
  ASSERT_EQ(barriers.size(), 2u);
  const NamedBarrier* out = find(barriers, "ball");
  const NamedBarrier* in = find(barriers, "inside");
  ASSERT_NE(out, nullptr);
  ASSERT_NE(in, nullptr);
  EXPECT_EQ(out->barrier.shape, BarrierShape::kSphere);
  EXPECT_TRUE(out->barrier.keep_out);
  EXPECT_FALSE(in->barrier.keep_out);
  EXPECT_DOUBLE_EQ(out->barrier.radius_m, 0.15);
  EXPECT_EQ(out->barrier.center_m, Eigen::Vector3d(0.2, 0.3, 0.8));
  expectHorizontalGains(*out);
  expectHorizontalGains(*in);
}

TEST(ConstraintSet, SpeedLimitIsOneBarrier) {
  const std::vector<NamedBarrier> barriers = build({speedLimit()});
  ASSERT_EQ(barriers.size(), 1u);
  EXPECT_EQ(barriers[0].name, "speed");
  EXPECT_EQ(barriers[0].barrier.shape, BarrierShape::kHorizontalSpeed);
  EXPECT_DOUBLE_EQ(barriers[0].barrier.max_speed_mps, 1.2);
  EXPECT_DOUBLE_EQ(barriers[0].barrier.rate_per_s, 2.0);
  EXPECT_FALSE(barriers[0].vertical);
}

TEST(ConstraintSet, HalfSpaceGainsFollowTheNormalsDirection) {
  // Within 45° of ±z: vertical poles; otherwise horizontal.
  struct Case {
    Eigen::Vector3d normal;
    bool vertical;
  };
  const Case cases[] = {
      {{0.0, 0.0, 1.0}, true},    {{0.0, 0.0, -3.0}, true},  {{0.5, 0.2, 1.0}, true},
      {{1.0, 0.0, 0.0}, false},   {{0.0, -2.0, 0.0}, false}, {{1.0, 0.3, 0.6}, false},
      {{-0.2, 1.0, -0.9}, false},
  };
  for (const Case& c : cases) {
    HalfSpaceSpec h = halfSpace();
    h.normal = c.normal;
    const std::vector<NamedBarrier> barriers = build({h});
    ASSERT_EQ(barriers.size(), 1u);
    EXPECT_EQ(barriers[0].name, "wall");
    EXPECT_NEAR(barriers[0].barrier.normal.norm(), 1.0, 1e-15);
    EXPECT_NEAR((barriers[0].barrier.normal - c.normal.normalized()).norm(), 0.0, 1e-15);
    if (c.vertical) {
      expectVerticalGains(barriers[0]);
    } else {
      expectHorizontalGains(barriers[0]);
    }
  }
}

TEST(ConstraintSet, HalfSpaceWithNonUnitNormalKeepsTheSpecifiedSet) {
  // HalfSpaceSpec: safe where normal·r ≥ offset_m. With normal (0, 0, 2) and offset 1 the safe
  // set is z ≥ 0.5, so the barrier (unit normal, h in metres) must be zero at z = 0.5 and 0.25
  // at z = 0.75.
  HalfSpaceSpec h = halfSpace();
  h.normal = Eigen::Vector3d(0.0, 0.0, 2.0);
  h.offset_m = 1.0;
  std::vector<NamedBarrier> barriers = build({h});
  ASSERT_EQ(barriers.size(), 1u);
  EXPECT_NEAR(halfSpaceH(barriers[0].barrier, {0.0, 0.0, 0.5}), 0.0, 1e-12);
  EXPECT_NEAR(halfSpaceH(barriers[0].barrier, {0.0, 0.0, 0.75}), 0.25, 1e-12);

  // A tilted non-unit normal: (3, 4, 0)·r ≥ 5 ⇔ the unit-normal distance (0.6x + 0.8y) − 1 ≥ 0.
  h.normal = Eigen::Vector3d(3.0, 4.0, 0.0);
  h.offset_m = 5.0;
  barriers = build({h});
  ASSERT_EQ(barriers.size(), 1u);
  EXPECT_NEAR(halfSpaceH(barriers[0].barrier, {0.6, 0.8, 0.3}), 0.0, 1e-12);
  EXPECT_NEAR(halfSpaceH(barriers[0].barrier, {1.2, 1.6, 0.3}), 1.0, 1e-12);
}

TEST(ConstraintSet, SpecsCompose) {
  const std::vector<NamedBarrier> barriers =
      build({box(), tube(), obstacle(), halfSpace(), sphere(), speedLimit()});
  EXPECT_EQ(barriers.size(), 6u + 4u + 1u + 1u + 1u + 1u);
  for (const char* name : {"box/x_min", "tube/outer", "obstacle", "wall", "ball", "speed"}) {
    EXPECT_NE(find(barriers, name), nullptr) << name;
  }
}

TEST(ConstraintSet, NullOutputIsAllowed) {
  EXPECT_TRUE(buildBarriers({box()}, distinctPoles(), nullptr).empty());
  EXPECT_FALSE(buildBarriers({}, distinctPoles(), nullptr).empty());
}

// ---------------------------------------------------------------------------------------------
// Validation.
// ---------------------------------------------------------------------------------------------

TEST(ConstraintSetValidate, ValidSpecsHaveNoErrors) {
  for (const ConstraintSpec& s : std::vector<ConstraintSpec>{box(), tube(), obstacle(), halfSpace(),
                                                             sphere(), speedLimit()}) {
    const std::vector<std::string> errors = validate(s);
    EXPECT_TRUE(errors.empty()) << joined(errors);
  }
}

/// A broken spec and the "<name>.<field>" an error must name (any one of `keys`).
struct BadCase {
  std::string what;
  ConstraintSpec spec;
  std::vector<std::string> keys;
};

template <typename Spec>
BadCase bad(const std::string& what, Spec spec, const std::function<void(Spec*)>& breakIt,
            std::vector<std::string> keys) {
  breakIt(&spec);
  return {what, spec, std::move(keys)};
}

std::vector<BadCase> badCases() {
  std::vector<BadCase> c;
  using V = Eigen::Vector3d;
  // Box.
  c.push_back(
      bad<BoxSpec>("box min NaN", box(), [](BoxSpec* s) { s->min_m.y() = kNan; }, {"box.min_m"}));
  c.push_back(
      bad<BoxSpec>("box max Inf", box(), [](BoxSpec* s) { s->max_m.x() = kInf; }, {"box.max_m"}));
  c.push_back(bad<BoxSpec>("box min = max on z", box(), [](BoxSpec* s) { s->max_m.z() = 0.6; },
                           {"box.max_m", "box.min_m"}));
  c.push_back(bad<BoxSpec>("box min > max on x", box(), [](BoxSpec* s) { s->min_m.x() = 2.0; },
                           {"box.max_m", "box.min_m"}));
  c.push_back(bad<BoxSpec>("box empty name", box(), [](BoxSpec* s) { s->name.clear(); }, {"name"}));
  // Tube.
  c.push_back(bad<TubeSpec>("tube centre NaN", tube(),
                            [](TubeSpec* s) { s->center_xy_m.x() = kNan; }, {"tube.center_xy_m"}));
  c.push_back(bad<TubeSpec>("tube inner 0", tube(), [](TubeSpec* s) { s->inner_radius_m = 0.0; },
                            {"tube.inner_radius_m"}));
  c.push_back(bad<TubeSpec>("tube inner < 0", tube(), [](TubeSpec* s) { s->inner_radius_m = -0.1; },
                            {"tube.inner_radius_m"}));
  c.push_back(bad<TubeSpec>("tube inner NaN", tube(), [](TubeSpec* s) { s->inner_radius_m = kNan; },
                            {"tube.inner_radius_m"}));
  c.push_back(bad<TubeSpec>("tube outer = inner", tube(),
                            [](TubeSpec* s) { s->outer_radius_m = 0.6; }, {"tube.outer_radius_m"}));
  c.push_back(bad<TubeSpec>("tube outer < inner", tube(),
                            [](TubeSpec* s) { s->outer_radius_m = 0.5; }, {"tube.outer_radius_m"}));
  c.push_back(bad<TubeSpec>("tube outer Inf", tube(), [](TubeSpec* s) { s->outer_radius_m = kInf; },
                            {"tube.outer_radius_m"}));
  c.push_back(bad<TubeSpec>("tube z_min = z_max", tube(), [](TubeSpec* s) { s->z_min_m = 1.0; },
                            {"tube.z_min_m", "tube.z_max_m"}));
  c.push_back(bad<TubeSpec>("tube z_max NaN", tube(), [](TubeSpec* s) { s->z_max_m = kNan; },
                            {"tube.z_max_m"}));
  c.push_back(bad<TubeSpec>("tube z_min -Inf", tube(), [](TubeSpec* s) { s->z_min_m = -kInf; },
                            {"tube.z_min_m", "tube.z_max_m"}));
  c.push_back(
      bad<TubeSpec>("tube empty name", tube(), [](TubeSpec* s) { s->name.clear(); }, {"name"}));
  // Super-ellipsoid.
  using SE = SuperEllipsoidSpec;
  c.push_back(bad<SE>("se centre NaN", obstacle(), [](SE* s) { s->center_m.z() = kNan; },
                      {"obstacle.center_m"}));
  c.push_back(bad<SE>("se half extent 0", obstacle(), [](SE* s) { s->half_extents_m.y() = 0.0; },
                      {"obstacle.half_extents_m"}));
  c.push_back(bad<SE>("se half extent < 0", obstacle(), [](SE* s) { s->half_extents_m.x() = -0.1; },
                      {"obstacle.half_extents_m"}));
  c.push_back(bad<SE>("se half extent Inf", obstacle(), [](SE* s) { s->half_extents_m.z() = kInf; },
                      {"obstacle.half_extents_m"}));
  c.push_back(bad<SE>("se exponent_r < 2", obstacle(), [](SE* s) { s->exponent_r = 1.5; },
                      {"obstacle.exponent_r"}));
  c.push_back(bad<SE>("se exponent_r NaN", obstacle(), [](SE* s) { s->exponent_r = kNan; },
                      {"obstacle.exponent_r"}));
  c.push_back(bad<SE>("se exponent_n < 2", obstacle(), [](SE* s) { s->exponent_n = 1.0; },
                      {"obstacle.exponent_n"}));
  c.push_back(bad<SE>("se exponent_n Inf", obstacle(), [](SE* s) { s->exponent_n = kInf; },
                      {"obstacle.exponent_n"}));
  c.push_back(bad<SE>("se clearance < 0", obstacle(), [](SE* s) { s->clearance_m = -0.01; },
                      {"obstacle.clearance_m"}));
  c.push_back(bad<SE>("se clearance NaN", obstacle(), [](SE* s) { s->clearance_m = kNan; },
                      {"obstacle.clearance_m"}));
  c.push_back(bad<SE>("se empty name", obstacle(), [](SE* s) { s->name.clear(); }, {"name"}));
  // Half-space.
  c.push_back(bad<HalfSpaceSpec>("hs zero normal", halfSpace(),
                                 [](HalfSpaceSpec* s) { s->normal = V::Zero(); }, {"wall.normal"}));
  c.push_back(bad<HalfSpaceSpec>("hs NaN normal", halfSpace(),
                                 [](HalfSpaceSpec* s) { s->normal.y() = kNan; }, {"wall.normal"}));
  c.push_back(bad<HalfSpaceSpec>("hs Inf offset", halfSpace(),
                                 [](HalfSpaceSpec* s) { s->offset_m = kInf; }, {"wall.offset_m"}));
  c.push_back(bad<HalfSpaceSpec>("hs empty name", halfSpace(),
                                 [](HalfSpaceSpec* s) { s->name.clear(); }, {"name"}));
  // Sphere.
  c.push_back(bad<SphereSpec>("sphere centre Inf", sphere(),
                              [](SphereSpec* s) { s->center_m.x() = -kInf; }, {"ball.center_m"}));
  c.push_back(bad<SphereSpec>("sphere radius 0", sphere(), [](SphereSpec* s) { s->radius_m = 0.0; },
                              {"ball.radius_m"}));
  c.push_back(bad<SphereSpec>("sphere radius NaN", sphere(),
                              [](SphereSpec* s) { s->radius_m = kNan; }, {"ball.radius_m"}));
  c.push_back(bad<SphereSpec>("sphere empty name", sphere(), [](SphereSpec* s) { s->name.clear(); },
                              {"name"}));
  // Speed limit.
  c.push_back(bad<SpeedLimitSpec>("speed 0", speedLimit(),
                                  [](SpeedLimitSpec* s) { s->max_horizontal_speed_mps = 0.0; },
                                  {"speed.max_horizontal_speed_mps"}));
  c.push_back(bad<SpeedLimitSpec>("speed NaN", speedLimit(),
                                  [](SpeedLimitSpec* s) { s->max_horizontal_speed_mps = kNan; },
                                  {"speed.max_horizontal_speed_mps"}));
  c.push_back(bad<SpeedLimitSpec>("rate < 0", speedLimit(),
                                  [](SpeedLimitSpec* s) { s->rate_per_s = -1.0; },
                                  {"speed.rate_per_s"}));
  c.push_back(bad<SpeedLimitSpec>("rate Inf", speedLimit(),
                                  [](SpeedLimitSpec* s) { s->rate_per_s = kInf; },
                                  {"speed.rate_per_s"}));
  c.push_back(bad<SpeedLimitSpec>("speed empty name", speedLimit(),
                                  [](SpeedLimitSpec* s) { s->name.clear(); }, {"name"}));
  // Values that are finite but disable the constraint: outside any flight room, faster than
  // any indoor quadrotor, a rate no control step can follow.
  c.push_back(bad<BoxSpec>("box corners +-1e308", box(),
                           [](BoxSpec* s) {
                             s->min_m = V::Constant(-1e308);
                             s->max_m = V::Constant(1e308);
                           },
                           {"box.min_m", "box.max_m"}));
  c.push_back(bad<BoxSpec>("box max 101 m", box(), [](BoxSpec* s) { s->max_m.x() = 101.0; },
                           {"box.max_m"}));
  c.push_back(bad<TubeSpec>("tube outer 1e300", tube(),
                            [](TubeSpec* s) { s->outer_radius_m = 1e300; },
                            {"tube.outer_radius_m"}));
  c.push_back(bad<TubeSpec>("tube centre 1e6", tube(),
                            [](TubeSpec* s) { s->center_xy_m.y() = 1e6; }, {"tube.center_xy_m"}));
  c.push_back(bad<SE>("se half extent 1e300", obstacle(),
                      [](SE* s) { s->half_extents_m.x() = 1e300; }, {"obstacle.half_extents_m"}));
  c.push_back(bad<SE>("se clearance 101", obstacle(), [](SE* s) { s->clearance_m = 101.0; },
                      {"obstacle.clearance_m"}));
  c.push_back(bad<HalfSpaceSpec>("hs offset -1e308", halfSpace(),
                                 [](HalfSpaceSpec* s) { s->offset_m = -1e308; },
                                 {"wall.offset_m"}));
  c.push_back(bad<SphereSpec>("sphere radius 1e300", sphere(),
                              [](SphereSpec* s) { s->radius_m = 1e300; }, {"ball.radius_m"}));
  c.push_back(bad<SpeedLimitSpec>("speed 1e300", speedLimit(),
                                  [](SpeedLimitSpec* s) { s->max_horizontal_speed_mps = 1e300; },
                                  {"speed.max_horizontal_speed_mps"}));
  c.push_back(bad<SpeedLimitSpec>("rate 1e300", speedLimit(),
                                  [](SpeedLimitSpec* s) { s->rate_per_s = 1e300; },
                                  {"speed.rate_per_s"}));
  return c;
}

TEST(ConstraintSetValidate, EveryBadFieldIsReportedByNameAndField) {
  for (const BadCase& c : badCases()) {
    SCOPED_TRACE(c.what);
    const std::vector<std::string> errors = validate(c.spec);
    ASSERT_FALSE(errors.empty());
    bool named = false;
    for (const std::string& key : c.keys) named = named || hasError(errors, {key});
    EXPECT_TRUE(named) << "expected an error naming " << c.keys.front() << joined(errors);
    // A rule follows the key.
    for (const std::string& e : errors) EXPECT_NE(e.find(": "), std::string::npos) << e;
  }
}

TEST(ConstraintSetValidate, BuildBarriersReportsSpecErrorsAndFillsNothing) {
  for (const BadCase& c : badCases()) {
    SCOPED_TRACE(c.what);
    std::vector<NamedBarrier> out(1);
    out[0].name = "sentinel";
    const std::vector<std::string> errors =
        buildBarriers({box("other"), c.spec}, distinctPoles(), &out);
    EXPECT_EQ(errors, validate(c.spec));
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].name, "sentinel");
  }
}

TEST(ConstraintSetValidate, ManyBadFieldsAreAllReported) {
  SuperEllipsoidSpec o = obstacle();
  o.center_m.x() = kNan;
  o.half_extents_m.x() = 0.0;
  o.exponent_r = 1.0;
  o.exponent_n = kNan;
  o.clearance_m = -1.0;
  const std::vector<std::string> errors = validate(o);
  for (const char* key : {"obstacle.center_m", "obstacle.half_extents_m", "obstacle.exponent_r",
                          "obstacle.exponent_n", "obstacle.clearance_m"}) {
    EXPECT_TRUE(hasError(errors, {key})) << key << joined(errors);
  }
}

TEST(ConstraintSetValidate, BadPolesAreReported) {
  const PolePair bad_pairs[] = {{0.0, 1.0},  {1.0, 0.0}, {-1.0, 2.0},  {1.0, -0.5}, {kNan, 1.0},
                                {1.0, kInf}, {0.0, 0.0}, {1e300, 1.0}, {1.0, 201.0}};
  for (const PolePair& p : bad_pairs) {
    SCOPED_TRACE("poles " + std::to_string(p.p1_per_s) + ", " + std::to_string(p.p2_per_s));
    {
      PoleConfig poles = distinctPoles();
      poles.horizontal = p;
      std::vector<NamedBarrier> out;
      const std::vector<std::string> errors = buildBarriers({box()}, poles, &out);
      EXPECT_TRUE(hasError(errors, {"poles.horizontal"})) << joined(errors);
      EXPECT_FALSE(hasError(errors, {"poles.vertical"})) << joined(errors);
      EXPECT_TRUE(out.empty());
    }
    {
      PoleConfig poles = distinctPoles();
      poles.vertical = p;
      std::vector<NamedBarrier> out;
      const std::vector<std::string> errors = buildBarriers({box()}, poles, &out);
      EXPECT_TRUE(hasError(errors, {"poles.vertical"})) << joined(errors);
      EXPECT_FALSE(hasError(errors, {"poles.horizontal"})) << joined(errors);
      EXPECT_TRUE(out.empty());
    }
  }
}

TEST(ConstraintSetValidate, PoleAndSpecErrorsAreReportedTogether) {
  PoleConfig poles = distinctPoles();
  poles.vertical.p1_per_s = kNan;
  SphereSpec s = sphere();
  s.radius_m = -1.0;
  const std::vector<std::string> errors = buildBarriers({s, tube()}, poles, nullptr);
  EXPECT_TRUE(hasError(errors, {"poles.vertical"})) << joined(errors);
  EXPECT_TRUE(hasError(errors, {"ball.radius_m"})) << joined(errors);
  EXPECT_EQ(errors.size(), 2u) << joined(errors);
}

TEST(ConstraintSetValidate, EmptyListIsAnError) {
  std::vector<NamedBarrier> out;
  const std::vector<std::string> errors = buildBarriers({}, distinctPoles(), &out);
  EXPECT_TRUE(hasError(errors, {"constraints"})) << joined(errors);
  EXPECT_TRUE(out.empty());
}

TEST(ConstraintSetValidate, DuplicateNamesAreErrors) {
  {
    // Two boxes with the same name collide on every face.
    std::vector<NamedBarrier> out;
    const std::vector<std::string> errors = buildBarriers({box(), box()}, distinctPoles(), &out);
    EXPECT_FALSE(errors.empty());
    for (const char* name :
         {"box/x_min", "box/x_max", "box/y_min", "box/y_max", "box/z_min", "box/z_max"}) {
      EXPECT_TRUE(hasError(errors, {name})) << name << joined(errors);
    }
    EXPECT_TRUE(out.empty());
  }
  {
    // A half-space named like one of the box's faces.
    HalfSpaceSpec h = halfSpace();
    h.name = "box/z_min";
    std::vector<NamedBarrier> out;
    const std::vector<std::string> errors = buildBarriers({box(), h}, distinctPoles(), &out);
    ASSERT_EQ(errors.size(), 1u) << joined(errors);
    EXPECT_TRUE(hasError(errors, {"box/z_min"})) << joined(errors);
    EXPECT_TRUE(out.empty());
  }
  {
    // Two spheres with one name.
    const std::vector<std::string> errors =
        buildBarriers({sphere("s"), sphere("s")}, distinctPoles(), nullptr);
    ASSERT_EQ(errors.size(), 1u) << joined(errors);
    EXPECT_TRUE(hasError(errors, {"'s'"})) << joined(errors);
  }
}

TEST(ConstraintSetValidate, AtMostKMaxBarriers) {
  ASSERT_EQ(kMaxBarriers, kQpMaxRows - kInputLimitRows);
  // Exactly kMaxBarriers: as many boxes as fit, the rest spheres.
  std::vector<ConstraintSpec> specs;
  int count = 0;
  for (int i = 0; count + 6 <= kMaxBarriers; ++i, count += 6) {
    specs.push_back(box("box" + std::to_string(i)));
  }
  for (int i = 0; count < kMaxBarriers; ++i, ++count) {
    specs.push_back(sphere("ball" + std::to_string(i)));
  }
  std::vector<NamedBarrier> out;
  std::vector<std::string> errors = buildBarriers(specs, distinctPoles(), &out);
  EXPECT_TRUE(errors.empty()) << joined(errors);
  EXPECT_EQ(static_cast<int>(out.size()), kMaxBarriers);

  // One more is too many.
  specs.push_back(sphere("one_too_many"));
  out.clear();
  errors = buildBarriers(specs, distinctPoles(), &out);
  EXPECT_TRUE(hasError(errors, {"constraints", std::to_string(kMaxBarriers + 1)}))
      << joined(errors);
  EXPECT_TRUE(out.empty());
}

TEST(ConstraintSetValidate, PolesAreBoundedByTheControlRate) {
  PoleConfig poles = distinctPoles();                   // fastest pole 5 /s
  EXPECT_TRUE(checkPolesForRate(poles, 25.0).empty());  // 0.2 * 25 Hz = 5 /s
  EXPECT_TRUE(checkPolesForRate(poles, 1000.0).empty());
  const std::vector<std::string> errors = checkPolesForRate(poles, 24.0);
  ASSERT_EQ(errors.size(), 1u) << joined(errors);
  EXPECT_TRUE(hasError(errors, {"poles.vertical_per_s", "4.8"})) << joined(errors);
  poles.horizontal.p2_per_s = 6.0;
  EXPECT_EQ(checkPolesForRate(poles, 24.0).size(), 2u);
}

TEST(ConstraintSet, LowestFloorIsTheLowestUpwardHalfSpace) {
  EXPECT_TRUE(std::isinf(lowestFloor_m(build({sphere()}))));  // no floor at all
  EXPECT_DOUBLE_EQ(lowestFloor_m(build({box()})), 0.6);
  TubeSpec t = tube();
  t.z_min_m = 0.4;
  EXPECT_DOUBLE_EQ(lowestFloor_m(build({box(), t})), 0.4);
  HalfSpaceSpec floor = halfSpace();
  floor.name = "floor";
  floor.normal = Eigen::Vector3d(0.0, 0.0, 2.0);  // not unit: the height is offset / |n|
  floor.offset_m = 0.5;
  EXPECT_DOUBLE_EQ(lowestFloor_m(build({box(), floor})), 0.25);
  HalfSpaceSpec ceiling = floor;
  ceiling.name = "ceiling";
  ceiling.normal = -Eigen::Vector3d::UnitZ();
  ceiling.offset_m = -0.1;  // z <= 0.1: a ceiling, not a floor
  EXPECT_DOUBLE_EQ(lowestFloor_m(build({box(), ceiling})), 0.6);
}

}  // namespace
}  // namespace cbf_teleop
