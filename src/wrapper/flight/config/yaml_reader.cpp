// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/flight/config/yaml_reader.h"

#include <cmath>
#include <utility>

#include "cbf_teleop/core/param_range.h"

namespace cbf_teleop {
namespace wrapper {

namespace {

/// A key's path as the parameter table writes it: every list index "[3]" as "[]".
std::string withoutIndices(const std::string& path) {
  std::string out;
  for (std::size_t i = 0; i < path.size(); ++i) {
    out += path[i];
    if (path[i] == '[') {
      while (i + 1 < path.size() && path[i + 1] != ']') ++i;
    }
  }
  return out;
}

}  // namespace

YamlReader::YamlReader(const YAML::Node& node, std::string path, std::vector<std::string>* errors,
                       KeyLog* log)
    : node_(node),
      path_(std::move(path)),
      errors_(errors),
      read_(std::make_shared<std::set<std::string>>()),
      log_(log) {}

void YamlReader::logRead(const std::string& key, const char* default_value) {
  if (log_ == nullptr) return;
  ReadKey k;
  k.key = withoutIndices(where(key));
  k.required = default_value == nullptr;
  if (default_value != nullptr) k.default_value = default_value;
  log_->push_back(k);
}

void YamlReader::logRead(const std::string& key, const std::string& default_value) {
  logRead(key, default_value.c_str());
}

bool YamlReader::takesDefault(const std::string& key, const std::string& shown_default) {
  logRead(key, shown_default);
  if (has(key)) return false;
  read_->insert(key);
  return true;
}

std::string YamlReader::where(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

void YamlReader::fail(const std::string& key, const std::string& message) {
  errors_->push_back(where(key) + ": " + message);
}

void YamlReader::failEach(const std::vector<std::string>& key_rules) {
  for (const std::string& e : key_rules) {
    const std::string::size_type colon = e.find(": ");
    if (colon == std::string::npos) {
      fail(e, "invalid");
    } else {
      fail(e.substr(0, colon), e.substr(colon + 2));
    }
  }
}

bool YamlReader::has(const std::string& key) const {
  return node_.IsMap() && node_[key].IsDefined() && !node_[key].IsNull();
}

YAML::Node YamlReader::get(const std::string& key) {
  read_->insert(key);
  if (!node_.IsMap()) return YAML::Node();
  return node_[key];
}

YamlReader YamlReader::child(const std::string& key) {
  const YAML::Node n = get(key);
  if (!n.IsDefined() || !n.IsMap()) {
    // A null value (`key: ~`, an empty file) is missing, as has() says.
    fail(key, n.IsDefined() && !n.IsNull() ? "must be a map" : "required (a map), missing");
    return YamlReader(YAML::Node(YAML::NodeType::Map), where(key), errors_, log_);
  }
  return YamlReader(n, where(key), errors_, log_);
}

YamlReader YamlReader::optionalChild(const std::string& key) {
  if (!has(key)) {
    read_->insert(key);
    return YamlReader(YAML::Node(YAML::NodeType::Map), where(key), errors_, log_);
  }
  return child(key);
}

template <typename T>
bool YamlReader::scalar(const std::string& key, const char* what, T* out) {
  const YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) {
    fail(key, std::string("required (") + what + "), missing");
    return false;
  }
  try {
    if (!n.IsScalar()) throw YAML::Exception(YAML::Mark(), "not a scalar");
    *out = n.as<T>();
  } catch (const YAML::Exception&) {
    fail(key, std::string("must be ") + what);
    return false;
  }
  return true;
}

double YamlReader::readNumber(const std::string& key) {
  double value = 0.0;
  if (scalar(key, "a number", &value) && !std::isfinite(value)) {
    fail(key, "must be a finite number");
    return 0.0;
  }
  return value;
}

double YamlReader::number(const std::string& key) {
  logRead(key, nullptr);
  return readNumber(key);
}

double YamlReader::number(const std::string& key, double default_value) {
  return takesDefault(key, formatBound(default_value)) ? default_value : readNumber(key);
}

int YamlReader::readInteger(const std::string& key) {
  int value = 0;
  scalar(key, "an integer", &value);
  return value;
}

int YamlReader::integer(const std::string& key) {
  logRead(key, nullptr);
  return readInteger(key);
}

int YamlReader::integer(const std::string& key, int default_value) {
  return takesDefault(key, std::to_string(default_value)) ? default_value : readInteger(key);
}

bool YamlReader::readBoolean(const std::string& key) {
  bool value = false;
  scalar(key, "true or false", &value);
  return value;
}

bool YamlReader::boolean(const std::string& key) {
  logRead(key, nullptr);
  return readBoolean(key);
}

bool YamlReader::boolean(const std::string& key, bool default_value) {
  return takesDefault(key, default_value ? "true" : "false") ? default_value : readBoolean(key);
}

std::string YamlReader::readText(const std::string& key) {
  std::string value;
  scalar(key, "a string", &value);
  return value;
}

std::string YamlReader::text(const std::string& key) {
  logRead(key, nullptr);
  return readText(key);
}

std::string YamlReader::text(const std::string& key, const std::string& default_value) {
  return takesDefault(key, default_value.empty() ? std::string("\"\"") : default_value)
             ? default_value
             : readText(key);
}

std::vector<double> YamlReader::numbers(const std::string& key, std::size_t count) {
  const YAML::Node n = get(key);
  const std::string rule = "required, a list of " + std::to_string(count) + " finite numbers";
  std::vector<double> values(count, 0.0);
  if (!n.IsDefined() || !n.IsSequence() || n.size() != count) {
    fail(key, rule);
    return values;
  }
  try {
    for (std::size_t i = 0; i < count; ++i) values[i] = n[i].as<double>();
  } catch (const YAML::Exception&) {
    fail(key, rule);
    return std::vector<double>(count, 0.0);
  }
  for (double v : values) {
    if (!std::isfinite(v)) {
      fail(key, rule);
      return std::vector<double>(count, 0.0);
    }
  }
  return values;
}

Eigen::Vector2d YamlReader::vector2(const std::string& key) {
  logRead(key, nullptr);
  const std::vector<double> v = numbers(key, 2);
  return Eigen::Vector2d(v[0], v[1]);
}

Eigen::Vector3d YamlReader::readVector3(const std::string& key) {
  const std::vector<double> v = numbers(key, 3);
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

Eigen::Vector3d YamlReader::vector3(const std::string& key) {
  logRead(key, nullptr);
  return readVector3(key);
}

Eigen::Vector3d YamlReader::vector3(const std::string& key, const Eigen::Vector3d& default_value) {
  return takesDefault(key, "[" + formatBound(default_value.x()) + ", " +
                               formatBound(default_value.y()) + ", " +
                               formatBound(default_value.z()) + "]")
             ? default_value
             : readVector3(key);
}

std::vector<YamlReader> YamlReader::sequence(const std::string& key) {
  const YAML::Node n = get(key);
  std::vector<YamlReader> items;
  if (!n.IsDefined() || !n.IsSequence()) {
    fail(key, "required, a list");
    return items;
  }
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string item_path = where(key) + "[" + std::to_string(i) + "]";
    if (!n[i].IsMap()) {
      errors_->push_back(item_path + ": must be a map");
      continue;
    }
    items.emplace_back(n[i], item_path, errors_, log_);
  }
  return items;
}

void YamlReader::ignore(const std::string& key) { read_->insert(key); }

void YamlReader::rejectUnknownKeys() {
  if (!node_.IsMap()) return;
  for (const auto& entry : node_) {
    // YAML allows a map or a list as a key ("? [a, b]: 1"); as<std::string>() would throw.
    if (!entry.first.IsScalar()) {
      errors_->push_back((path_.empty() ? std::string("(root)") : path_) +
                         ": every key must be a plain string (found a map or a list as a key)");
      continue;
    }
    const std::string key = entry.first.Scalar();
    if (read_->count(key) == 0) fail(key, "unknown key (a typo?)");
  }
}

void appendPrefixed(const std::string& prefix, const std::vector<std::string>& messages,
                    std::vector<std::string>* out) {
  for (const std::string& m : messages) out->push_back(prefix + m);
}

}  // namespace wrapper
}  // namespace cbf_teleop
