// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// One source for what the package ships, checked where it must be written twice:
// - the launch files load, for each node, the files rectifierNodeFiles(), simNodeFiles() and
//   pilotNodeFiles() list, in that order (what the tools and tests load in their place);
// - the harness's fixtures (test/support/flight_day.h, which the ROS-free tests must use in place
//   of the files) fly the same flights bit for bit as loadClosedLoopConfig() of config/;
// - the simulated Crazyflie is the vehicle config/crazyflie2.yaml describes (mass, eq. (13)),
//   and the xbox360 file is xbox360Mapping().
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "cbf_teleop/wrapper/flight/config/joystick_config.h"
#include "cbf_teleop/wrapper/flight/config/node_config.h"
#include "cbf_teleop/wrapper/flight/config/yaml_files.h"
#include "cbf_teleop/wrapper/sim/config/closed_loop_config.h"
#include "flight_day.h"

namespace cbf_teleop {
namespace wrapper {
namespace {

const std::string kSource = CBF_TELEOP_SOURCE_DIR;

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string attribute(const std::string& tag, const std::string& name) {
  std::smatch m;
  return std::regex_search(tag, m, std::regex("\\b" + name + "=\"([^\"]*)\"")) ? m[1].str() : "";
}

/// The files `node` of a launch file loads with its $(arg ...) at their defaults
/// (`<rosparam command="load">`, conditions of the form $(eval ARG == 'VALUE') evaluated),
/// relative to the package's config/.
std::vector<std::string> filesLoadedBy(const std::string& launch_file, const std::string& node) {
  const std::string text = readText(kSource + "/launch/" + launch_file);
  std::map<std::string, std::string> args;
  const std::regex arg_tag("<arg\\b[^>]*>");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), arg_tag);
       it != std::sregex_iterator(); ++it) {
    // The launch file's own arguments; an include's <arg name= value=> passes one on.
    const std::string name = attribute(it->str(), "name");
    if (it->str().find(" default=") != std::string::npos && !args.count(name)) {
      args[name] = attribute(it->str(), "default");
    }
  }
  auto resolve = [&args](std::string s) {
    const std::regex use("\\$\\(arg ([a-z_]+)\\)");
    std::smatch m;
    while (std::regex_search(s, m, use)) s.replace(m.position(0), m.length(0), args[m[1].str()]);
    const std::string prefix = "$(find cbf_teleop)/config/";
    return s.rfind(prefix, 0) == 0 ? s.substr(prefix.size()) : s;
  };
  std::smatch block;
  const std::regex node_block("<node\\b[^>]*\\bname=\"" + node + "\"[^>]*>([\\s\\S]*?)</node>");
  if (!std::regex_search(text, block, node_block)) return {"(no node " + node + ")"};
  std::vector<std::string> files;
  const std::string body = block[1].str();
  const std::regex rosparam_tag("<rosparam\\b[^>]*>");
  for (auto it = std::sregex_iterator(body.begin(), body.end(), rosparam_tag);
       it != std::sregex_iterator(); ++it) {
    const std::string tag = it->str();
    if (attribute(tag, "command") != "load") continue;
    // A condition of the form $(eval ARG == 'VALUE') is evaluated at the defaults; a tag with
    // any other condition is left out.
    bool load = true;
    for (const char* condition : {"if", "unless"}) {
      const std::string c = attribute(tag, condition);
      if (c.empty()) continue;
      std::smatch m;
      if (!std::regex_match(c, m, std::regex("\\$\\(eval ([a-z_]+) == '([^']*)'\\)"))) {
        load = false;
        continue;
      }
      const bool holds = args[m[1].str()] == m[2].str();
      load = load && (std::string(condition) == "if" ? holds : !holds);
    }
    if (load) files.push_back(resolve(attribute(tag, "file")));
  }
  return files;
}

TEST(ShippedFiles, TheLaunchFilesLoadTheListedFilesInOrder) {
  EXPECT_EQ(filesLoadedBy("rectifier.launch", "rectifier_node"), rectifierNodeFiles("box"));
  EXPECT_EQ(filesLoadedBy("sim.launch", "quadrotor_sim_node"), simNodeFiles("box"));
  EXPECT_EQ(filesLoadedBy("sim.launch", "pilot_node"), pilotNodeFiles("box"));
}

/// What one flight came to, to the bit.
std::string fingerprint(const FlightSummary& s) {
  std::ostringstream out;
  out.precision(17);
  out << s.steps << " steps, " << s.overridden_steps << " overridden, " << s.relaxed_steps
      << " relaxed, airborne " << s.airborne_s << " s, deepest " << s.deepest_violation_m
      << ", expertise " << s.expertise.acceleration_m2ps4 << (s.crashed ? ", crash " : "")
      << s.crash;
  for (const BarrierRecord& b : s.barriers) out << "; " << b.name << " " << b.min_h_m;
  return out.str();
}

TEST(ShippedFiles, TheHarnessFixturesFlyAsTheShippedFiles) {
  const std::string config_dir = kSource + "/config";
  for (const char* scenario : {"box", "tube", "obstacle"}) {
    for (PilotProfile profile :
         {PilotProfile::kWallPusher, PilotProfile::kExpert, PilotProfile::kBangBang}) {
      SCOPED_TRACE(std::string(scenario) + " " + toString(profile));
      ClosedLoopConfig shipped;
      const std::vector<std::string> errors =
          loadClosedLoopConfig(config_dir, scenario, profile, 3, &shipped);
      ASSERT_TRUE(errors.empty()) << errors.front();
      ClosedLoopConfig fixture = test::flightDayConfig(scenario, profile, 3);
      fixture.pilot.duration_s = shipped.pilot.duration_s;  // the tools' pilots never land
      EXPECT_EQ(fixture.start_m, shipped.start_m);
      EXPECT_EQ(fixture.control_rate_hz, shipped.control_rate_hz);
      shipped.duration_s = fixture.duration_s = 20.0;
      EXPECT_EQ(fingerprint(runClosedLoop(fixture)), fingerprint(runClosedLoop(shipped)));
    }
  }
}

TEST(ShippedFiles, TheSimulatedVehicleIsTheConfiguredOne) {
  NodeConfig node;
  YAML::Node tree;
  ASSERT_TRUE(mergeYamlFiles(kSource + "/config", rectifierNodeFiles("box"), &tree).empty());
  const std::vector<std::string> errors = loadNodeConfig(tree, &node);
  ASSERT_TRUE(errors.empty()) << errors.front();
  const QuadrotorSimParams sim = crazyflie2SimParams();
  const RectifierParams& r = node.rectifier.rectifier;
  EXPECT_EQ(r.acceleration_map.mass_kg, sim.mass_kg);
  for (const ThrustMapParams* m : {&r.thrust_map, &sim.thrust_map}) {
    const ThrustMapParams paper = crazyflie2ThrustMap();
    EXPECT_EQ(m->c2_n_per_pwm2, paper.c2_n_per_pwm2);
    EXPECT_EQ(m->c1_n_per_pwm, paper.c1_n_per_pwm);
    EXPECT_EQ(m->c0_n, paper.c0_n);
    EXPECT_EQ(m->num_rotors, paper.num_rotors);
    EXPECT_EQ(m->pwm_min, paper.pwm_min);
    EXPECT_EQ(m->pwm_max, paper.pwm_max);
  }
  const JoystickMapping& j = node.joystick;
  const JoystickMapping x = xbox360Mapping();
  const int file_ints[] = {j.roll_axis,     j.roll_sign,     j.pitch_axis,      j.pitch_sign,
                           j.yaw_rate_axis, j.yaw_rate_sign, j.thrust_axis,     j.thrust_sign,
                           j.arm_button,    j.disarm_button, j.emergency_button};
  const int code_ints[] = {x.roll_axis,     x.roll_sign,     x.pitch_axis,      x.pitch_sign,
                           x.yaw_rate_axis, x.yaw_rate_sign, x.thrust_axis,     x.thrust_sign,
                           x.arm_button,    x.disarm_button, x.emergency_button};
  for (int i = 0; i < 11; ++i) EXPECT_EQ(file_ints[i], code_ints[i]) << i;
  const double file_numbers[] = {j.max_roll_rad,   j.max_pitch_rad,     j.max_yaw_rate_radps,
                                 j.deadzone,       j.thrust_zero_below, j.thrust_pwm_min_flying,
                                 j.thrust_pwm_max, j.thrust_exponent};
  const double code_numbers[] = {x.max_roll_rad,   x.max_pitch_rad,     x.max_yaw_rate_radps,
                                 x.deadzone,       x.thrust_zero_below, x.thrust_pwm_min_flying,
                                 x.thrust_pwm_max, x.thrust_exponent};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(file_numbers[i], code_numbers[i]) << i;
}

}  // namespace
}  // namespace wrapper
}  // namespace cbf_teleop
