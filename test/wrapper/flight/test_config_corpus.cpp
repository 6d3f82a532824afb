// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// The hostile-configuration corpus (test/config_corpus/*.yaml): every file is rejected by
// loadNodeConfig() with a message naming the key and the rule the file expects.
//
// A corpus file starts with comment lines:
//   # <what is wrong>
//   # base: none        (optional: the file is the whole configuration; otherwise it is merged
//                        like rosparam onto the package's own files, a `~` deleting a key)
//   # expect: <key>: <rule>   (a substring of one of the errors)
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cbf_teleop/wrapper/flight/config/node_config.h"
#include "cbf_teleop/wrapper/flight/config/yaml_files.h"

namespace cbf_teleop {
namespace wrapper {
namespace {

const std::string kSource = CBF_TELEOP_SOURCE_DIR;

struct CorpusFile {
  std::string path;
  bool merged = true;
  std::string expect;
};

CorpusFile readHeader(const std::string& path) {
  CorpusFile c;
  c.path = path;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line) && line.rfind("#", 0) == 0) {
    if (line == "# base: none") c.merged = false;
    if (line.rfind("# expect: ", 0) == 0) c.expect = line.substr(10);
  }
  return c;
}

std::vector<CorpusFile> corpus() {
  std::vector<CorpusFile> files;
  for (const auto& entry : std::filesystem::directory_iterator(kSource + "/test/config_corpus")) {
    if (entry.path().extension() == ".yaml") files.push_back(readHeader(entry.path().string()));
  }
  std::sort(files.begin(), files.end(),
            [](const CorpusFile& a, const CorpusFile& b) { return a.path < b.path; });
  return files;
}

/// The files launch/rectifier.launch loads, merged in its order.
YAML::Node goodConfig() {
  YAML::Node merged;
  const std::vector<std::string> errors =
      mergeYamlFiles(kSource + "/config", rectifierNodeFiles("box"), &merged);
  EXPECT_TRUE(errors.empty()) << errors.front();
  return merged;
}

/// loadYamlFile()'s message, or loadNodeConfig()'s errors.
std::vector<std::string> load(const CorpusFile& c) {
  YAML::Node node;
  std::string error;
  if (!loadYamlFile(c.path, &node, &error)) return {error};
  const YAML::Node root = c.merged ? mergeYaml(goodConfig(), node) : node;
  return loadNodeConfig(root, nullptr);
}

std::string joined(const std::vector<std::string>& errors) {
  std::string s;
  for (const std::string& e : errors) s += "\n  " + e;
  return s;
}

TEST(ConfigCorpus, ThePackagesOwnFilesAreAccepted) {
  EXPECT_EQ(joined(loadNodeConfig(goodConfig(), nullptr)), "");
}

TEST(ConfigCorpus, HasAtLeastFortyFilesEachWithAnExpectedKeyAndRule) {
  const std::vector<CorpusFile> files = corpus();
  EXPECT_GE(files.size(), 40u);
  for (const CorpusFile& c : files) {
    // "key: rule", or for a file that is not YAML at all, the loader's rule.
    EXPECT_TRUE(c.expect.find(": ") != std::string::npos || c.expect == "not valid YAML")
        << c.path << ": no '# expect: <key>: <rule>' line";
  }
}

TEST(ConfigCorpus, EveryFileIsRejectedNamingTheKeyAndTheRule) {
  for (const CorpusFile& c : corpus()) {
    SCOPED_TRACE(c.path);
    const std::vector<std::string> errors = load(c);
    EXPECT_FALSE(errors.empty()) << "accepted";
    const bool named = std::any_of(errors.begin(), errors.end(), [&](const std::string& e) {
      return e.find(c.expect) != std::string::npos;
    });
    EXPECT_TRUE(named) << "expected an error containing '" << c.expect << "', got"
                       << joined(errors);
  }
}

}  // namespace
}  // namespace wrapper
}  // namespace cbf_teleop
