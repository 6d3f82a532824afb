// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// libFuzzer target: the configuration loader, YAML text → loadNodeConfig() (what
// rectifier_replay --config and the node's parameter tree go through). The first byte picks
// whether the text is the whole configuration or is merged (mergeYaml(), as rosparam loads
// several files) onto the package's own files, so that mutations of one key reach validate().
// The loader must return errors or a configuration, never crash or throw; a configuration it
// accepts must be one the core can be built from (validate() of every part empty). The seed
// corpus is test/config_corpus plus the package's config files.
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "cbf_teleop/wrapper/flight/config/node_config.h"
#include "cbf_teleop/wrapper/flight/config/yaml_files.h"

namespace {

YAML::Node g_good;

void fail(const char* what) {
  std::fprintf(stderr, "fuzz_config: %s\n", what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  const std::vector<std::string> errors =
      cbf_teleop::wrapper::mergeYamlFiles(std::string(CBF_TELEOP_SOURCE_DIR) + "/config",
                                          cbf_teleop::wrapper::rectifierNodeFiles("box"), &g_good);
  if (!errors.empty()) fail(errors.front().c_str());
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  // '#' (a corpus file's comment) or anything even: merged onto the good files.
  const bool merged = size == 0 || bytes[0] == '#' || bytes[0] % 2 == 0;
  const std::string text(reinterpret_cast<const char*>(bytes), size);
  YAML::Node node;
  try {
    node = YAML::Load(text);
  } catch (const YAML::Exception&) {
    return 0;  // loadYamlFile() reports "not valid YAML"
  }
  const YAML::Node root = merged ? cbf_teleop::wrapper::mergeYaml(g_good, node) : node;
  cbf_teleop::wrapper::NodeConfig config;
  const std::vector<std::string> errors = cbf_teleop::wrapper::loadNodeConfig(root, &config);
  for (const std::string& e : errors) {
    if (e.find(": ") == std::string::npos) fail("an error without 'key: rule'");
  }
  if (errors.empty()) {
    if (!config.rectifier.rectifier.validate().empty() ||
        !config.rectifier.estimator.validate().empty() || !config.supervisor.validate().empty() ||
        !config.joystick.validate().empty() || config.rectifier.barriers.empty()) {
      fail("an accepted configuration that the core rejects");
    }
  }
  return 0;
}
