// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// identify_vehicle: the effective mass (or a scale on eq. (13)) and the attitude time constant
// of a vehicle from a recorded flight, printed as the lines to put in its vehicle file. See
// include/cbf_teleop/analysis/vehicle_identification.h and doc/flight_day.md ("Calibration").
//   Exit code 0: both identified, 1: error, 2: read, but a fit failed (it says why).
#include <ros/time.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "cbf_teleop/wrapper/flight/config/rectifier_config.h"
#include "cbf_teleop/wrapper/flight/config/yaml_files.h"
#include "cbf_teleop/wrapper/flight/config/yaml_reader.h"
#include "cbf_teleop/wrapper/replay/identification_bag.h"

namespace {

constexpr char kUsage[] =
    "usage: identify_vehicle BAG --vehicle crazyflie2.yaml [--pose-topic T] [--cmd-topic T]\n"
    "                        [--pose-latency S]\n"
    "Fits the effective mass (hover: a few seconds below 0.1 m/s) and the first-order attitude\n"
    "time constant (a few roll and pitch stick steps) of the vehicle flown in BAG, with the\n"
    "thrust map and mass of the vehicle file, and prints the vehicle file lines.\n"
    "  topics         defaults /pose (PoseStamped) /cmd_vel (Twist)\n"
    "  --pose-latency subtracted from the pose stamps [s] (vrpn_client_ros stamps at arrival)\n"
    "exit code: 0 identified, 1 error, 2 a fit failed\n";

}  // namespace

int main(int argc, char** argv) {
  ros::Time::init();
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0) {
    std::fputs(kUsage, argc < 2 ? stderr : stdout);
    return argc < 2 ? 1 : 0;
  }
  const std::string bag = argv[1];
  std::string vehicle_file;
  cbf_teleop::wrapper::IdentificationBagOptions options;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) {
      std::fprintf(stderr, "identify_vehicle: %s needs a value\n%s", a.c_str(), kUsage);
      return 1;
    }
    const std::string v = argv[++i];
    if (a == "--vehicle") {
      vehicle_file = v;
    } else if (a == "--pose-topic") {
      options.pose_topic = v;
    } else if (a == "--cmd-topic") {
      options.cmd_topic = v;
    } else if (a == "--pose-latency") {
      options.pose_latency_s = std::atof(v.c_str());
    } else {
      std::fprintf(stderr, "identify_vehicle: unknown option %s\n%s", a.c_str(), kUsage);
      return 1;
    }
  }

  if (vehicle_file.empty()) {
    std::fprintf(stderr, "identify_vehicle: --vehicle is required\n%s", kUsage);
    return 1;
  }
  YAML::Node root;
  std::string error;
  if (!cbf_teleop::wrapper::loadYamlFile(vehicle_file, &root, &error)) {
    std::fprintf(stderr, "identify_vehicle: %s\n", error.c_str());
    return 1;
  }
  std::vector<std::string> errors;
  cbf_teleop::wrapper::YamlReader vehicle =
      cbf_teleop::wrapper::YamlReader(root, "", &errors).child("vehicle");
  cbf_teleop::IdentificationParams params;
  params.configured_mass_kg = vehicle.number("mass_kg");
  params.thrust_map = cbf_teleop::wrapper::readThrustMap(vehicle.child("thrust_map"));
  for (const std::string& e : params.validate()) errors.push_back("vehicle." + e);
  if (!errors.empty()) {
    for (const std::string& e : errors)
      std::fprintf(stderr, "%s: %s\n", vehicle_file.c_str(), e.c_str());
    return 1;
  }

  std::vector<cbf_teleop::TimedPose> poses;
  std::vector<cbf_teleop::TimedCommand> commands;
  if (!cbf_teleop::wrapper::readIdentificationBag(bag, options, &poses, &commands, &error)) {
    std::fprintf(stderr, "identify_vehicle: %s\n", error.c_str());
    return 1;
  }
  const cbf_teleop::HoverFit hover = cbf_teleop::identifyHover(poses, commands, params);
  const cbf_teleop::AttitudeFit attitude = cbf_teleop::identifyAttitude(poses, commands, params);
  std::printf("# identify_vehicle %s: %zu poses, %zu commands\n# %s\n# %s\n%s", bag.c_str(),
              poses.size(), commands.size(), hover.message.c_str(), attitude.message.c_str(),
              cbf_teleop::wrapper::vehicleFileLines(hover, attitude, params).c_str());
  return hover.ok && attitude.ok ? 0 : 2;
}
