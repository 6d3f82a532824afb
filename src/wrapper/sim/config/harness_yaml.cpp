// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/sim/config/harness_yaml.h"

#include <sstream>

#include "cbf_teleop/wrapper/flight/config/yaml_files.h"

namespace cbf_teleop {
namespace wrapper {

std::vector<StickSegment> readStickScript(YamlReader& parent, const std::string& key) {
  std::vector<StickSegment> script;
  for (YamlReader& item : parent.sequence(key)) {
    StickSegment s;
    s.duration_s = item.number("duration_s");
    s.roll = item.number("roll");
    s.pitch = item.number("pitch");
    s.yaw = item.number("yaw");
    s.thrust = item.number("thrust");
    item.rejectUnknownKeys();
    item.failEach(s.validate());
    script.push_back(s);
  }
  return script;
}

void emitStickScript(const std::vector<StickSegment>& script, YAML::Emitter* out) {
  *out << YAML::BeginSeq;
  for (const StickSegment& s : script) {
    *out << YAML::Flow << YAML::BeginMap << YAML::Key << "duration_s" << YAML::Value << s.duration_s
         << YAML::Key << "roll" << YAML::Value << s.roll << YAML::Key << "pitch" << YAML::Value
         << s.pitch << YAML::Key << "yaw" << YAML::Value << s.yaw << YAML::Key << "thrust"
         << YAML::Value << s.thrust << YAML::EndMap;
  }
  *out << YAML::EndSeq;
}

std::vector<MocapOutage> readMocapOutages(YamlReader& parent, const std::string& key) {
  std::vector<MocapOutage> outages;
  if (!parent.has(key)) return outages;
  for (YamlReader& item : parent.sequence(key)) {
    MocapOutage o;
    o.start_s = item.number("start_s");
    o.duration_s = item.number("duration_s");
    item.rejectUnknownKeys();
    item.failEach(o.validate());
    outages.push_back(o);
  }
  return outages;
}

void emitMocapOutages(const std::vector<MocapOutage>& outages, YAML::Emitter* out) {
  *out << YAML::BeginSeq;
  for (const MocapOutage& o : outages) {
    *out << YAML::Flow << YAML::BeginMap << YAML::Key << "start_s" << YAML::Value << o.start_s
         << YAML::Key << "duration_s" << YAML::Value << o.duration_s << YAML::EndMap;
  }
  *out << YAML::EndSeq;
}

FalsifierAttack readFalsifierAttack(YamlReader& falsifier, YamlReader& pilot) {
  FalsifierAttack attack;
  attack.outages = readMocapOutages(falsifier, "mocap_outages");
  const std::string profile = pilot.text("profile");
  if (profile != toString(PilotProfile::kScript) &&
      profile != toString(PilotProfile::kWallScript)) {
    pilot.fail("profile", "must be script or wall_script (got '" + profile + "')");
  }
  attack.wall_relative = profile == toString(PilotProfile::kWallScript);
  attack.script = readStickScript(pilot, "script");
  return attack;
}

void emitFalsifierPilot(const FalsifierAttack& attack, YAML::Emitter* out) {
  *out << YAML::BeginMap << YAML::Key << "profile" << YAML::Value
       << toString(attack.wall_relative ? PilotProfile::kWallScript : PilotProfile::kScript);
  *out << YAML::Key << "script" << YAML::Value;
  emitStickScript(attack.script, out);
  *out << YAML::EndMap;
}

Perturbation readPerturbation(YamlReader& r) {
  Perturbation p;
  p.mocap_latency_s = r.number("mocap_latency_s");
  p.mocap_rate_hz = r.number("mocap_rate_hz");
  p.pose_dropout_fraction = r.number("pose_dropout_fraction");
  p.radio_latency_s = r.number("radio_latency_s");
  p.latency_config_error_s = r.number("latency_config_error_s");
  p.mass_scale = r.number("mass_scale");
  p.thrust_scale = r.number("thrust_scale");
  p.motor_lag_scale = r.number("motor_lag_scale");
  p.attitude_time_scale = r.number("attitude_time_scale");
  p.trim_rad = r.vector2("trim_rad");
  p.wind_mps2 = r.vector2("wind_mps2");
  p.mocap_noise_m = r.number("mocap_noise_m");
  r.rejectUnknownKeys();
  r.failEach(p.validate());
  return p;
}

std::vector<std::string> readFalsifierFlightFile(const std::string& path,
                                                 FalsifierFlightFile* out) {
  YAML::Node root;
  std::string why;
  if (!loadYamlFile(path, &root, &why)) return {why};
  std::vector<std::string> errors;
  YamlReader top(root, "", &errors);
  YamlReader f = top.child("falsifier");
  out->scenario = f.text("scenario");
  out->flight_s = f.number("flight_s");
  out->score_m = f.number("score_m");
  out->crashed = f.has("crash") && !f.text("crash").empty();
  YamlReader perturbation = f.child("perturbation");
  out->perturbation = readPerturbation(perturbation);
  YamlReader pilot = top.child("pilot");
  out->attack = readFalsifierAttack(f, pilot);
  for (std::string& e : errors) e = path + ": " + e;
  return errors;
}

std::vector<std::string> splitCommaList(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

void emitPerturbation(const Perturbation& p, YAML::Emitter* out) {
  auto field = [out](const char* key, double value) {
    *out << YAML::Key << key << YAML::Value << value;
  };
  auto pair = [out](const char* key, const Eigen::Vector2d& v) {
    *out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq << v.x() << v.y()
         << YAML::EndSeq;
  };
  *out << YAML::BeginMap;
  field("mocap_latency_s", p.mocap_latency_s);
  field("mocap_rate_hz", p.mocap_rate_hz);
  field("pose_dropout_fraction", p.pose_dropout_fraction);
  field("radio_latency_s", p.radio_latency_s);
  field("latency_config_error_s", p.latency_config_error_s);
  field("mass_scale", p.mass_scale);
  field("thrust_scale", p.thrust_scale);
  field("motor_lag_scale", p.motor_lag_scale);
  field("attitude_time_scale", p.attitude_time_scale);
  pair("trim_rad", p.trim_rad);
  pair("wind_mps2", p.wind_mps2);
  field("mocap_noise_m", p.mocap_noise_m);
  *out << YAML::EndMap;
}

}  // namespace wrapper
}  // namespace cbf_teleop
