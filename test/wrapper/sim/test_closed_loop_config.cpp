// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// The closed loop the tools fly (falsify, envelope) is the one the shipped files describe, and
// what they write reads back exactly: GIVEN config/ WHEN loadClosedLoopConfig() loads each
// scenario THEN it flies (nominal bang_bang: airborne, no crash); stick scripts and perturbations
// round-trip bit for bit through YAML; pilot_node reads a script and names a bad one by key; a
// tool's text file replaces what was there and a path it cannot write is named.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "cbf_teleop/sim/falsifier.h"
#include "cbf_teleop/wrapper/flight/config/yaml_files.h"
#include "cbf_teleop/wrapper/flight/config/yaml_reader.h"
#include "cbf_teleop/wrapper/sim/config/closed_loop_config.h"
#include "cbf_teleop/wrapper/sim/config/harness_yaml.h"
#include "cbf_teleop/wrapper/sim/config/pilot_node_config.h"
#include "cbf_teleop/wrapper/sim/text_file.h"

namespace cbf_teleop {
namespace wrapper {
namespace {

const std::string kConfigDir = std::string(CBF_TELEOP_SOURCE_DIR) + "/config";

TEST(ClosedLoopConfig, ShippedScenariosLoadAndFly) {
  for (const char* scenario : {"box", "tube", "obstacle"}) {
    SCOPED_TRACE(scenario);
    ClosedLoopConfig c;
    const std::vector<std::string> errors =
        loadClosedLoopConfig(kConfigDir, scenario, PilotProfile::kBangBang, 2, &c);
    ASSERT_TRUE(errors.empty()) << errors.front();
    EXPECT_EQ(c.pilot.profile, PilotProfile::kBangBang);
    EXPECT_EQ(c.pilot.seed, 2u);
    EXPECT_EQ(c.sim.seed, 2u);  // as sim.launch seed:=2 seeds both
    EXPECT_EQ(c.sim.obstacles.size(), std::string(scenario) == "obstacle" ? 1u : 0u);
    EXPECT_FALSE(c.barriers.empty());
    c.duration_s = 15.0;
    const FlightSummary s = runClosedLoop(c);
    EXPECT_GT(s.airborne_s, 8.0);
    EXPECT_FALSE(s.crashed) << s.crash;
  }
  ClosedLoopConfig c;
  EXPECT_FALSE(loadClosedLoopConfig(kConfigDir, "cube", PilotProfile::kNovice, 1, &c).empty());
  EXPECT_FALSE(loadClosedLoopConfig("/nonexistent", "box", PilotProfile::kNovice, 1, &c).empty());
}

TEST(ClosedLoopConfig, ScriptsAndPerturbationsRoundTripExactly) {
  const std::vector<StickSegment> script = bangBangScript(5, 20.0);
  Perturbation p = drawPerturbation(11, safetyEnvelopeRanges());
  YAML::Emitter y;
  y.SetDoublePrecision(17);
  y << YAML::BeginMap << YAML::Key << "script" << YAML::Value;
  emitStickScript(script, &y);
  y << YAML::Key << "perturbation" << YAML::Value;
  emitPerturbation(p, &y);
  y << YAML::EndMap;
  const YAML::Node root = YAML::Load(y.c_str());
  std::vector<std::string> errors;
  YamlReader top(root, "", &errors);
  const std::vector<StickSegment> back = readStickScript(top, "script");
  YamlReader pr = top.child("perturbation");
  const Perturbation q = readPerturbation(pr);
  ASSERT_TRUE(errors.empty()) << errors.front();
  ASSERT_EQ(back.size(), script.size());
  for (std::size_t i = 0; i < script.size(); ++i) {
    EXPECT_EQ(back[i].duration_s, script[i].duration_s);
    EXPECT_EQ(back[i].roll, script[i].roll);
    EXPECT_EQ(back[i].pitch, script[i].pitch);
    EXPECT_EQ(back[i].yaw, script[i].yaw);
    EXPECT_EQ(back[i].thrust, script[i].thrust);
  }
  EXPECT_EQ(q.format(), p.format());
  EXPECT_EQ(q.mocap_latency_s, p.mocap_latency_s);
  EXPECT_EQ(q.trim_rad, p.trim_rad);
  EXPECT_EQ(q.wind_mps2, p.wind_mps2);
}

TEST(ClosedLoopConfig, AFalsifierFlightFileReadsBackAndABrokenOneIsNamed) {
  const std::vector<StickSegment> script = bangBangScript(3, 10.0);
  const Perturbation p = drawPerturbation(3103, safetyEnvelopeRanges());
  YAML::Emitter y;
  y.SetDoublePrecision(17);
  y << YAML::BeginMap << YAML::Key << "falsifier" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "scenario" << YAML::Value << "tube";
  y << YAML::Key << "flight_s" << YAML::Value << 15.0;
  y << YAML::Key << "score_m" << YAML::Value << 0.0123;
  y << YAML::Key << "crash" << YAML::Value << "floor impact too fast";
  y << YAML::Key << "perturbation" << YAML::Value;
  emitPerturbation(p, &y);
  FalsifierAttack attack;
  attack.script = script;
  y << YAML::EndMap << YAML::Key << "pilot" << YAML::Value;
  emitFalsifierPilot(attack, &y);
  y << YAML::EndMap;
  const std::string path = ::testing::TempDir() + "falsifier_flight.yaml";
  {
    std::ofstream f(path);
    f << y.c_str();
  }
  FalsifierFlightFile file;
  const std::vector<std::string> errors = readFalsifierFlightFile(path, &file);
  ASSERT_TRUE(errors.empty()) << errors.front();
  EXPECT_EQ(file.scenario, "tube");
  EXPECT_EQ(file.flight_s, 15.0);
  EXPECT_EQ(file.score_m, 0.0123);
  EXPECT_EQ(file.perturbation.format(), p.format());
  EXPECT_TRUE(file.crashed);
  EXPECT_FALSE(file.attack.wall_relative);
  ASSERT_EQ(file.attack.script.size(), script.size());
  EXPECT_EQ(file.attack.script.back().thrust, script.back().thrust);

  {
    std::ofstream f(path);
    f << "falsifier: {scenario: box, flight_s: 15.0, score_m: 0.0}\npilot: {script: []}\n";
  }
  const std::vector<std::string> broken = readFalsifierFlightFile(path, &file);
  ASSERT_FALSE(broken.empty());
  EXPECT_NE(broken.front().find(path + ": falsifier.perturbation"), std::string::npos)
      << broken.front();
  const std::vector<std::string> missing = readFalsifierFlightFile("/nonexistent.yaml", &file);
  ASSERT_EQ(missing.size(), 1u);
  EXPECT_NE(missing.front().find("/nonexistent.yaml"), std::string::npos);
}

TEST(ClosedLoopConfig, ACommaListKeepsItsNonEmptyItemsInOrder) {
  EXPECT_EQ(splitCommaList("box,,tube,obstacle,"),
            (std::vector<std::string>{"box", "tube", "obstacle"}));
  EXPECT_TRUE(splitCommaList("").empty());
  EXPECT_EQ(splitCommaList("a.yaml"), std::vector<std::string>{"a.yaml"});
}

TEST(ToolTextFile, WritesTheTextReplacingTheFileAndNamesAPathItCannotWrite) {
  const std::string path = ::testing::TempDir() + "tool_text_file.txt";
  ASSERT_TRUE(writeTextFile(path, "an older, longer text\n").empty());
  EXPECT_TRUE(writeTextFile(path, "a,b\n1,2\n").empty());
  std::ifstream in(path);
  const std::string read((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(read, "a,b\n1,2\n");
  const std::string missing = ::testing::TempDir() + "no_such_folder/x.csv";
  EXPECT_EQ(writeTextFile(missing, "x"), std::vector<std::string>{"cannot write " + missing});
}

TEST(ClosedLoopConfig, MocapOutagesRoundTripExactlyAndAreOptional) {
  const std::vector<MocapOutage> outages = {{7.123456789012345, 0.1}, {12.5, 0.4999999999}};
  YAML::Emitter y;
  y.SetDoublePrecision(17);
  y << YAML::BeginMap << YAML::Key << "mocap_outages" << YAML::Value;
  emitMocapOutages(outages, &y);
  y << YAML::EndMap;
  std::vector<std::string> errors;
  const YAML::Node root = YAML::Load(y.c_str());
  YamlReader top(root, "", &errors);
  const std::vector<MocapOutage> back = readMocapOutages(top, "mocap_outages");
  ASSERT_TRUE(errors.empty()) << errors.front();
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].start_s, outages[0].start_s);
  EXPECT_EQ(back[1].duration_s, outages[1].duration_s);
  EXPECT_TRUE(readMocapOutages(top, "absent").empty());  // A file from before outages.
  EXPECT_TRUE(errors.empty());

  // A whole attack: the pilot map and the outages of the falsifier map.
  FalsifierAttack attack;
  attack.script = bangBangScript(3, 5.0);
  attack.outages = outages;
  attack.wall_relative = true;
  YAML::Emitter file;
  file.SetDoublePrecision(17);
  file << YAML::BeginMap << YAML::Key << "falsifier" << YAML::Value << YAML::BeginMap << YAML::Key
       << "mocap_outages" << YAML::Value;
  emitMocapOutages(attack.outages, &file);
  file << YAML::EndMap << YAML::Key << "pilot" << YAML::Value;
  emitFalsifierPilot(attack, &file);
  file << YAML::EndMap;
  const YAML::Node file_root = YAML::Load(file.c_str());
  YamlReader file_top(file_root, "", &errors);
  YamlReader falsifier = file_top.child("falsifier");
  YamlReader pilot = file_top.child("pilot");
  const FalsifierAttack read = readFalsifierAttack(falsifier, pilot);
  ASSERT_TRUE(errors.empty()) << errors.front();
  EXPECT_TRUE(read.wall_relative);
  ASSERT_EQ(read.script.size(), attack.script.size());
  EXPECT_EQ(read.script.back().thrust, attack.script.back().thrust);
  ASSERT_EQ(read.outages.size(), 2u);
  EXPECT_EQ(read.outages[1].start_s, outages[1].start_s);

  const YAML::Node bad = YAML::Load("mocap_outages: [{start_s: 1.0, duration_s: -0.1}]");
  YamlReader reader(bad, "falsifier", &errors);
  readMocapOutages(reader, "mocap_outages");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0], "falsifier.mocap_outages[0].duration_s: must be in (0, 600]");
}

YAML::Node pilotTree() {
  YAML::Node tree;
  EXPECT_TRUE(mergeYamlFiles(kConfigDir, pilotNodeFiles("tube"), &tree).empty());
  tree["pilot"]["profile"] = "script";
  tree["pilot"]["seed"] = 1;
  return tree;
}

TEST(PilotNodeConfig, ReadsAStickScriptAndNamesABadOne) {
  YAML::Node tree = pilotTree();
  PilotNodeConfig config;
  std::vector<std::string> errors = loadPilotNodeConfig(tree, &config);
  ASSERT_EQ(errors.size(), 1u);  // The script profile without a script.
  EXPECT_NE(errors[0].find("script"), std::string::npos) << errors[0];

  tree["pilot"]["script"] = YAML::Load(
      "[{duration_s: 0.5, roll: 1, pitch: -1, yaw: 0.5, thrust: 0.3},"
      " {duration_s: 1.5, roll: 0, pitch: 0, yaw: 0, thrust: 0.9}]");
  errors = loadPilotNodeConfig(tree, &config);
  ASSERT_TRUE(errors.empty()) << errors.front();
  ASSERT_EQ(config.pilot.script.size(), 2u);
  EXPECT_EQ(config.pilot.script[1].duration_s, 1.5);
  EXPECT_EQ(config.pilot.script[0].pitch, -1.0);

  tree["pilot"]["script"][1]["thrust"] = 1.5;
  errors = loadPilotNodeConfig(tree, &config);
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors[0], "pilot.script[1].thrust: must be in [0, 1]");
}

}  // namespace
}  // namespace wrapper
}  // namespace cbf_teleop
