// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>

#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace cbf_teleop {
namespace wrapper {

/// A key a loader read: its dotted path (list entries as `constraints[]`), and its default as the
/// parameter table writes it, if it has one. What doc/parameters.md is checked against.
struct ReadKey {
  std::string key;
  bool required = true;
  std::string default_value;  ///< When not required: "2", "0.04", "false", "[1, 1, 1]", "\"\"".
};
using KeyLog = std::vector<ReadKey>;

/// Reads one YAML map into typed values, collecting every problem as "path.key: rule" instead of
/// stopping at the first. Required keys have no default; an optional key takes the given one.
/// rejectUnknownKeys() reports keys nobody read (typos such as `mass_g`).
class YamlReader {
 public:
  /// `path` is the dotted location of `node` ("" at the root), used in messages. With `log`,
  /// every key this reader and the readers it hands out read is appended to it.
  YamlReader(const YAML::Node& node, std::string path, std::vector<std::string>* errors,
             KeyLog* log = nullptr);

  bool has(const std::string& key) const;
  /// A required map under `key` (a reader on an empty node, and an error, if it is missing).
  YamlReader child(const std::string& key);
  /// An optional map under `key`.
  YamlReader optionalChild(const std::string& key);

  double number(const std::string& key);
  double number(const std::string& key, double default_value);
  int integer(const std::string& key);
  int integer(const std::string& key, int default_value);
  bool boolean(const std::string& key);
  bool boolean(const std::string& key, bool default_value);
  std::string text(const std::string& key);
  std::string text(const std::string& key, const std::string& default_value);
  Eigen::Vector2d vector2(const std::string& key);
  Eigen::Vector3d vector3(const std::string& key);
  Eigen::Vector3d vector3(const std::string& key, const Eigen::Vector3d& default_value);
  /// A required sequence of maps; a reader for each element ("path.key[i]").
  std::vector<YamlReader> sequence(const std::string& key);

  /// Accepts `key` unread: a key another node's loader reads from the same file (a scenario's
  /// sim_start_m is the simulator's), so rejectUnknownKeys() leaves it alone.
  void ignore(const std::string& key);

  /// Adds an error "path.key: message".
  void fail(const std::string& key, const std::string& message);
  /// fail() for each "key: rule" of a validate() result, the keys relative to this map.
  void failEach(const std::vector<std::string>& key_rules);
  /// Reports every key of this map that was not read.
  void rejectUnknownKeys();

  const std::string& path() const { return path_; }

 private:
  std::string where(const std::string& key) const;
  YAML::Node get(const std::string& key);
  template <typename T>
  bool scalar(const std::string& key, const char* what, T* out);
  std::vector<double> numbers(const std::string& key, std::size_t count);
  double readNumber(const std::string& key);
  int readInteger(const std::string& key);
  bool readBoolean(const std::string& key);
  std::string readText(const std::string& key);
  Eigen::Vector3d readVector3(const std::string& key);
  /// Appends `key` to the log, if there is one; `default_value` null: required.
  void logRead(const std::string& key, const char* default_value);
  void logRead(const std::string& key, const std::string& default_value);
  /// An optional key's first step: logs it with its default as shown, and returns true (the key
  /// then counts as read) when the map does not have it, so the caller returns the default.
  bool takesDefault(const std::string& key, const std::string& shown_default);

  YAML::Node node_;
  std::string path_;
  std::vector<std::string>* errors_;
  std::shared_ptr<std::set<std::string>> read_;
  KeyLog* log_;
};

/// Appends each of `messages` to `out` with `prefix` in front: a validate()'s "key: rule" results
/// under the section they belong to ("estimator."), or a file's errors under its node's name.
void appendPrefixed(const std::string& prefix, const std::vector<std::string>& messages,
                    std::vector<std::string>* out);

/// A loader's last phase: adds `config.validate()`'s errors to the reading's `errors` (validated
/// even when keys failed to read, so one run lists every problem) and hands `config` to `out`
/// (when given) only if there are none. Returns every error.
template <class Config>
std::vector<std::string> acceptIfValid(Config config, std::vector<std::string> errors,
                                       Config* out) {
  appendPrefixed("", config.validate(), &errors);
  if (errors.empty() && out != nullptr) *out = std::move(config);
  return errors;
}

}  // namespace wrapper
}  // namespace cbf_teleop
