// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// The training block: the shipped config/training.yaml loads as documented, a configuration
// without it (a bag recorded before it) has no log and no rumble, and the configuration digest
// names what flies, not who flies it or the order the keys were written in.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "cbf_teleop/wrapper/flight/config/node_config.h"
#include "cbf_teleop/wrapper/flight/config/training_config.h"
#include "cbf_teleop/wrapper/flight/config/yaml_files.h"

namespace cbf_teleop {
namespace wrapper {
namespace {

const std::string kSource = CBF_TELEOP_SOURCE_DIR;

YAML::Node shipped(bool with_training) {
  std::vector<std::string> files = rectifierNodeFiles("box");
  if (!with_training) files.pop_back();  // training.yaml, loaded last
  EXPECT_EQ(rectifierNodeFiles("box").back(), "training.yaml");
  YAML::Node merged;
  const std::vector<std::string> errors = mergeYamlFiles(kSource + "/config", files, &merged);
  EXPECT_TRUE(errors.empty()) << errors.front();
  return merged;
}

std::string text(const YAML::Node& node) {
  YAML::Emitter e;
  e << node;
  return e.c_str();
}

TEST(TrainingConfig, TheShippedFileLoadsAsDocumented) {
  NodeConfig config;
  ASSERT_TRUE(loadNodeConfig(shipped(true), &config).empty());
  const TrainingConfig& t = config.training;
  EXPECT_FALSE(t.log_enabled);  // database: "" until the launch file says where
  EXPECT_EQ(t.pilot_name, "unknown");
  EXPECT_EQ(t.vehicle_name, "crazyflie");
  EXPECT_DOUBLE_EQ(t.round.override_threshold_mps2, 0.2);
  EXPECT_DOUBLE_EQ(t.round.airborne_above_arming_m, 0.05);
  EXPECT_DOUBLE_EQ(t.round.entry_margin_m, 0.05);
  EXPECT_DOUBLE_EQ(t.checkpoint_period_s, 1.0);
  EXPECT_FALSE(t.rumble.enabled);
  EXPECT_DOUBLE_EQ(t.rumble.full_scale_mps2, 4.0);
  EXPECT_TRUE(t.log.validate().size() == 1u);  // only the empty path
}

TEST(TrainingConfig, ADatabaseAndAPilotFromTheLaunchFile) {
  YAML::Node root = shipped(true);
  root["training"]["database"] = "/tmp/lab.sqlite";
  root["training"]["pilot_name"] = "ada";
  root["training"]["rumble"]["enabled"] = true;
  NodeConfig config;
  ASSERT_TRUE(loadNodeConfig(root, &config).empty());
  EXPECT_TRUE(config.training.log_enabled);
  EXPECT_EQ(config.training.log.path, "/tmp/lab.sqlite");
  EXPECT_TRUE(config.training.log.validate().empty());
  EXPECT_EQ(config.training.pilot_name, "ada");
  EXPECT_TRUE(config.training.rumble.enabled);
}

TEST(TrainingConfig, WithoutTheBlockThereIsNoLogAndNoRumble) {
  NodeConfig config;
  ASSERT_TRUE(loadNodeConfig(shipped(false), &config).empty());
  EXPECT_FALSE(config.training.log_enabled);
  EXPECT_FALSE(config.training.rumble.enabled);
  EXPECT_FALSE(config.training.round.validate().empty());  // nothing to score rounds with
}

TEST(ConfigDigest, NamesWhatFliesNotWhoFliesIt) {
  const YAML::Node a = shipped(true);
  const std::string digest = configDigest(text(a));
  EXPECT_EQ(digest.size(), 16u);
  YAML::Node b = YAML::Clone(a);
  b["training"]["pilot_name"] = "bob";
  EXPECT_EQ(configDigest(text(b)), digest);
  EXPECT_EQ(configDigest(text(shipped(false))), digest);
  // The same keys written in another order.
  std::vector<std::string> keys;
  for (const auto& entry : a) keys.push_back(entry.first.Scalar());
  ASSERT_GT(keys.size(), 3u);
  YAML::Node reordered(YAML::NodeType::Map);
  for (auto key = keys.rbegin(); key != keys.rend(); ++key) reordered[*key] = a[*key];
  EXPECT_EQ(configDigest(text(reordered)), digest);
  YAML::Node heavier = YAML::Clone(a);
  heavier["vehicle"]["mass_kg"] = 0.036;
  EXPECT_NE(configDigest(text(heavier)), digest);
  EXPECT_EQ(configDigest("{unclosed"), "");
}

}  // namespace
}  // namespace wrapper
}  // namespace cbf_teleop
