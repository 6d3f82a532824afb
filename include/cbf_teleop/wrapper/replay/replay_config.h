// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <ros/time.h>
#include <yaml-cpp/yaml.h>

#include <memory>
#include <string>
#include <vector>

#include "cbf_teleop/wrapper/flight/config/node_config.h"
#include "cbf_teleop/wrapper/flight/config/yaml_files.h"
#include "cbf_teleop/wrapper/replay/replay_bag.h"
#include "cbf_teleop/wrapper/replay/replay_types.h"

namespace cbf_teleop {
namespace wrapper {

/// The configurations a replay runs with (BagReplay): the --config files merged as rosparam
/// loads them, or else the parameter trees the node published on ~config, one per distinct
/// message (a node restarted with other parameters), each loaded with loadNodeConfig(). With
/// files, the keys where they differ from the bag's first recorded tree are listed.
class ReplayConfigs {
 public:
  /// Merges `files` in order (keys of later files win, mergeYaml); call before the bag is read
  /// so that a bad --config fails first. kNone, or kMissingFile / kBadConfig with `error` set.
  ReplayError readFiles(const std::vector<std::string>& files, std::string* error);

  /// After the bag is read: loads the files read by readFiles() (options.config_files), or else
  /// every configuration in `recorded`. Notes for people go to `notes`. kNone, or kBadConfig
  /// (invalid, or none at all) / kUnsupported (pose_source: tf, or a restart with other
  /// constraints) with `error` set.
  ReplayError load(const ReplayOptions& options, const std::vector<RecordedConfig>& recorded,
                   std::vector<std::string>* notes, std::string* error);

  /// After load() returned kNone: the configuration of the first session.
  const NodeConfig& first() const { return *configs_.front(); }
  /// The parameter tree (YAML text) first() was loaded from.
  const std::string& firstText() const { return texts_.front(); }
  /// The configuration of a session whose first status has this bag time: the latest recorded
  /// one published before it (the first without recorded ones).
  const NodeConfig& at(const ros::Time& bag_time) const;
  /// "bag (<topic>)" or the --config files, space-separated.
  const std::string& source() const { return source_; }
  /// "key: <bag value> in the bag, <value> in --config", at most 20 (dotted keys).
  const std::vector<std::string>& differences() const { return differences_; }

 private:
  /// A recorded configuration message: its bag time and index into configs_.
  struct Published {
    ros::Time bag_time;
    int index = 0;
  };
  ReplayError loadText(const std::string& text, const std::string& where, int* index,
                       std::string* error);

  YAML::Node files_tree_;
  std::vector<std::unique_ptr<NodeConfig>> configs_;  ///< Distinct configurations.
  std::vector<std::string> texts_;                    ///< The text of each.
  std::vector<Published> published_;
  std::string source_;
  std::vector<std::string> differences_;
};

}  // namespace wrapper
}  // namespace cbf_teleop
