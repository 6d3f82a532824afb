// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/replay/replay_config.h"

#include <utility>

#include "cbf_teleop/wrapper/flight/config/yaml_diff.h"

namespace cbf_teleop {
namespace wrapper {

ReplayError ReplayConfigs::readFiles(const std::vector<std::string>& files, std::string* error) {
  auto fail = [error](ReplayError kind, const std::string& message) {
    *error = message;
    return kind;
  };
  YAML::Node merged(YAML::NodeType::Map);
  for (const std::string& path : files) {
    std::string why;
    if (!isRegularFile(path, &why)) {
      return fail(ReplayError::kMissingFile, path + ": " + why + " (--config)");
    }
    YAML::Node file;
    if (!loadYamlFile(path, &file, &why)) return fail(ReplayError::kBadConfig, why);
    if (file.IsNull()) continue;
    if (!file.IsMap()) {
      return fail(ReplayError::kBadConfig, path + ": must be a map of parameters (--config)");
    }
    merged = mergeYaml(merged, file);
  }
  files_tree_ = merged;
  return ReplayError::kNone;
}

ReplayError ReplayConfigs::load(const ReplayOptions& options,
                                const std::vector<RecordedConfig>& recorded,
                                std::vector<std::string>* notes, std::string* error) {
  if (options.config_files.empty()) {
    for (const RecordedConfig& c : recorded) {
      int index = 0;
      const ReplayError e =
          loadText(c.yaml, options.bag_path + " (" + options.config_topic + ")", &index, error);
      if (e != ReplayError::kNone) return e;
      published_.push_back(Published{c.bag_time, index});
    }
  }
  YAML::Node recorded_tree;
  if (!recorded.empty()) {
    try {
      recorded_tree = YAML::Load(recorded.front().yaml);
    } catch (const YAML::Exception&) {
      recorded_tree = YAML::Node();
    }
  }
  if (recorded.size() > 1 && options.config_files.empty()) {
    notes->push_back(std::to_string(recorded.size()) +
                     " different configurations were recorded; each session uses the latest one "
                     "published before it");
  }
  if (!options.config_files.empty()) {
    std::string files;
    for (const std::string& f : options.config_files) files += (files.empty() ? "" : " ") + f;
    source_ = files;
    YAML::Emitter emitter;
    emitter << files_tree_;
    int index = 0;
    const ReplayError e = loadText(emitter.c_str(), "--config " + files, &index, error);
    if (e != ReplayError::kNone) return e;
    if (recorded_tree.IsDefined() && !recorded_tree.IsNull()) {
      for (const YamlDifference& d : yamlDifferences(recorded_tree, files_tree_, 20)) {
        differences_.push_back(d.key + ": " + d.a + " in the bag, " + d.b + " in --config");
      }
    }
  } else {
    if (configs_.empty()) {
      *error = options.bag_path + ": no configuration: the bag has no " +
               (options.config_topic.empty() ? std::string("config topic") : options.config_topic) +
               " (std_msgs/String, latched by rectifier_node); give the parameter files with "
               "--config";
      return ReplayError::kBadConfig;
    }
    source_ = "bag (" + options.config_topic + ")";
  }
  return ReplayError::kNone;
}

const NodeConfig& ReplayConfigs::at(const ros::Time& bag_time) const {
  if (published_.empty()) return *configs_.front();
  int index = published_.front().index;
  for (const Published& c : published_) {
    // The latched message reaches the recorder about when the node's first statuses do.
    if (c.bag_time.toSec() <= bag_time.toSec() + 1.0) index = c.index;
  }
  return *configs_[index];
}

ReplayError ReplayConfigs::loadText(const std::string& text, const std::string& where, int* index,
                                    std::string* error) {
  auto fail = [error](ReplayError kind, const std::string& message) {
    *error = message;
    return kind;
  };
  YAML::Node tree;
  try {
    tree = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return fail(ReplayError::kBadConfig, where + ": not valid YAML: " + e.what());
  }
  auto config = std::make_unique<NodeConfig>();
  const std::vector<std::string> errors = loadNodeConfig(tree, config.get());
  if (!errors.empty()) {
    std::string message = where + ": " + std::to_string(errors.size()) + " bad parameter(s):";
    for (const std::string& e : errors) message += "\n  " + e;
    return fail(ReplayError::kBadConfig, message);
  }
  if (config->pose_from_tf) {
    return fail(ReplayError::kUnsupported,
                where +
                    ": node.pose_source is tf; the replay reads poses from a "
                    "geometry_msgs/PoseStamped topic (record one, or replay with --config "
                    "files that set pose_source: topic)");
  }
  if (!configs_.empty()) {
    std::vector<std::string> a, b;
    for (const NamedBarrier& nb : configs_.front()->rectifier.barriers) a.push_back(nb.name);
    for (const NamedBarrier& nb : config->rectifier.barriers) b.push_back(nb.name);
    if (a != b) {
      return fail(ReplayError::kUnsupported,
                  where +
                      ": the node restarted with other constraints than at the start of the "
                      "bag; split the bag (rosbag filter) and replay each part");
    }
  }
  configs_.push_back(std::move(config));
  texts_.push_back(text);
  *index = static_cast<int>(configs_.size()) - 1;
  return ReplayError::kNone;
}

}  // namespace wrapper
}  // namespace cbf_teleop
