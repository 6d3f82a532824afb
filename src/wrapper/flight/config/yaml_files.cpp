// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/flight/config/yaml_files.h"

namespace cbf_teleop {
namespace wrapper {

bool loadYamlFile(const std::string& path, YAML::Node* out, std::string* error) {
  try {
    *out = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    *error = path + ": cannot be read";
    return false;
  } catch (const YAML::Exception& e) {
    *error = path + ": not valid YAML: " + e.what();
    return false;
  }
  return true;
}

YAML::Node mergeYaml(const YAML::Node& base, const YAML::Node& overlay) {
  if (!base.IsMap() || !overlay.IsMap()) return YAML::Clone(overlay);
  YAML::Node merged = YAML::Clone(base);
  for (const auto& entry : overlay) {
    if (!entry.first.IsScalar()) {  // kept as it is, for YamlReader to report
      merged.force_insert(YAML::Clone(entry.first), YAML::Clone(entry.second));
      continue;
    }
    const std::string key = entry.first.Scalar();
    merged[key] =
        merged[key].IsDefined() ? mergeYaml(merged[key], entry.second) : YAML::Clone(entry.second);
  }
  return merged;
}

std::vector<std::string> mergeYamlFiles(const std::string& dir,
                                        const std::vector<std::string>& files, YAML::Node* out) {
  *out = YAML::Node(YAML::NodeType::Map);
  for (const std::string& f : files) {
    YAML::Node node;
    std::string why;
    if (!loadYamlFile(dir + "/" + f, &node, &why)) return {why};
    *out = mergeYaml(*out, node);
  }
  return {};
}

std::vector<std::string> rectifierNodeFiles(const std::string& scenario,
                                            const std::string& joystick) {
  return {"crazyflie2.yaml", "rectifier.yaml", "joystick/" + joystick + ".yaml",
          "scenarios/" + scenario + ".yaml", "training.yaml"};
}

std::vector<std::string> simNodeFiles(const std::string& scenario) {
  return {"sim.yaml", "scenarios/" + scenario + ".yaml"};
}

std::vector<std::string> pilotNodeFiles(const std::string& scenario, const std::string& joystick) {
  return {"crazyflie2.yaml", "joystick/" + joystick + ".yaml", "scenarios/" + scenario + ".yaml"};
}

}  // namespace wrapper
}  // namespace cbf_teleop
