// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// After a crash and a respawn, parameters edited with `rosparam set` in the meantime are found
// by comparing with the copy the first start stored (compareWithLaunched()).
#include "cbf_teleop/wrapper/flight/config/launched_parameters.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <string>

namespace cbf_teleop {
namespace wrapper {
namespace {

const char* kTree = R"(
node: {rate_hz: 100.0, link_topic: rssi}
supervisor: {pose_timeout_s: 0.1, joy_timeout_s: 0.5}
scenario:
  name: box
  constraints:
    - {type: box, name: box, min_m: [-1.0, -1.0, 0.6], max_m: [1.0, 1.0, 1.0]}
)";

std::string emit(const YAML::Node& n) {
  YAML::Emitter e;
  e << n;
  return e.c_str();
}

TEST(LaunchedParameters, TheFirstStartFindsNothingToCompare) {
  YAML::Node tree = YAML::Load(kTree);
  const LaunchedParameters l = compareWithLaunched(&tree);
  EXPECT_FALSE(l.respawned);
  EXPECT_TRUE(l.changed.empty());
}

TEST(LaunchedParameters, ARespawnWithTheSameParametersFindsNoChange) {
  YAML::Node tree = YAML::Load(kTree);
  tree[kLaunchedParametersKey] = emit(YAML::Load(kTree));
  const LaunchedParameters l = compareWithLaunched(&tree);
  EXPECT_TRUE(l.respawned);
  EXPECT_TRUE(l.changed.empty());
  EXPECT_FALSE(tree[kLaunchedParametersKey].IsDefined());  // the loader never sees it
  EXPECT_EQ(emit(tree), emit(YAML::Load(kTree)));
}

TEST(LaunchedParameters, NamesEveryKeyChangedAddedOrRemoved) {
  YAML::Node now = YAML::Load(kTree);
  now["scenario"]["constraints"][0]["max_m"][0] = 6.0;  // a 6 m box
  now["supervisor"]["pose_timeout_s"] = 1.0;
  now["supervisor"].remove("joy_timeout_s");
  now["node"]["link_ready_service"] = "update_params";
  now["node"]["rate_hz"] = 100;  // the same number, written as an integer
  now[kLaunchedParametersKey] = emit(YAML::Load(kTree));
  const LaunchedParameters l = compareWithLaunched(&now);
  ASSERT_EQ(l.changed.size(), 4u);
  EXPECT_EQ(l.changed[0].key, "node.link_ready_service");
  EXPECT_EQ(l.changed[0].a, "(none)");
  EXPECT_EQ(l.changed[0].b, "update_params");
  EXPECT_EQ(describe(l.changed[1]), "scenario.constraints[0].max_m[0]: as launched 1.0, now 6");
  EXPECT_EQ(l.changed[2].key, "supervisor.joy_timeout_s");
  EXPECT_EQ(l.changed[2].b, "(none)");
  EXPECT_EQ(l.changed[3].key, "supervisor.pose_timeout_s");
}

TEST(LaunchedParameters, AnUnreadableCopyCountsAsAChange) {
  for (const char* stored : {"[not, a, map]", "{unclosed", ""}) {
    YAML::Node tree = YAML::Load(kTree);
    tree[kLaunchedParametersKey] = stored;
    const LaunchedParameters l = compareWithLaunched(&tree);
    EXPECT_TRUE(l.respawned);
    ASSERT_EQ(l.changed.size(), 1u) << stored;
    EXPECT_EQ(l.changed[0].key, kLaunchedParametersKey);
  }
  YAML::Node tree = YAML::Load(kTree);
  tree[kLaunchedParametersKey]["a"] = 1;  // a map where the text should be
  EXPECT_EQ(compareWithLaunched(&tree).changed.size(), 1u);
}

TEST(YamlDifferences, ListsOfOtherLengthsAndOtherKindsAreOneDifference) {
  const YAML::Node a = YAML::Load("{x: [1, 2, 3], y: {z: 1}, w: 1}");
  const YAML::Node b = YAML::Load("{x: [1, 2], y: 5, w: 1.0}");
  const std::vector<YamlDifference> d = yamlDifferences(a, b, 10);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0].key, "x");
  EXPECT_EQ(d[0].a, "(3 entries)");
  EXPECT_EQ(d[0].b, "(2 entries)");
  EXPECT_EQ(d[1].key, "y");
  EXPECT_EQ(d[1].a, "(a map)");
  EXPECT_EQ(d[1].b, "5");
  EXPECT_EQ(yamlDifferences(a, b, 1).size(), 1u);
}

}  // namespace
}  // namespace wrapper
}  // namespace cbf_teleop
