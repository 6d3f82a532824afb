// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/replay/replay_writers.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace cbf_teleop {
namespace wrapper {

namespace {

void put(std::ostream& out, double v) {
  char text[40];
  if (std::isnan(v)) {
    out << "nan";
    return;
  }
  std::snprintf(text, sizeof(text), "%.17g", v);
  out << text;
}

}  // namespace

void writeReplayCsvHeader(std::ostream& out, const std::vector<std::string>& names, bool truth) {
  out << "tick,stamp_s,t_s,mode,estimator_initialized,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,yaw_rad,"
         "tilt_rad,pose_age_s,pilot_roll_rad,pilot_pitch_rad,pilot_yaw_rate_radps,"
         "pilot_thrust_pwm,pilot_thrust_n,roll_rad,pitch_rad,yaw_rate_radps,thrust_pwm,thrust_n,"
         "u_x_mps2,u_y_mps2,u_z_mps2,u_hat_x_mps2,u_hat_y_mps2,u_hat_z_mps2,rectified,"
         "overridden,qp_status,qp_iterations,qp_relaxation_mps2,active_set";
  for (const std::string& n : names) out << ",h_" << n;
  for (const std::string& n : names) out << ",active_" << n;
  if (truth) out << ",truth_x_m,truth_y_m,truth_z_m";
  out << ",match\n";
}

void writeReplayCsvRow(std::ostream& out, const ReplayRow& row,
                       const std::vector<std::string>& names, bool truth) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const RectifierResult& r = row.result;
  const bool s = row.estimator_initialized;
  out << row.tick << ',';
  put(out, row.stamp_s);
  out << ',';
  put(out, row.t_s);
  out << ',' << toString(row.mode) << ',' << (s ? 1 : 0);
  const double state[9] = {
      row.state.position_m.x(),   row.state.position_m.y(),   row.state.position_m.z(),
      row.state.velocity_mps.x(), row.state.velocity_mps.y(), row.state.velocity_mps.z(),
      row.state.yaw_rad,          row.state.tilt_rad,         row.pose_age_s};
  for (int i = 0; i < 9; ++i) {
    out << ',';
    put(out, s || i == 8 ? state[i] : nan);
  }
  const double commands[10] = {row.pilot.roll_rad,       row.pilot.pitch_rad,
                               row.pilot.yaw_rate_radps, row.pilot.thrust_pwm,
                               row.pilot_thrust_n,       row.command.roll_rad,
                               row.command.pitch_rad,    row.command.yaw_rate_radps,
                               row.command.thrust_pwm,   row.command_thrust_n};
  for (double v : commands) {
    out << ',';
    put(out, v);
  }
  const double u[6] = {r.u_mps2.x(),     r.u_mps2.y(),     r.u_mps2.z(),
                       r.u_hat_mps2.x(), r.u_hat_mps2.y(), r.u_hat_mps2.z()};
  for (double v : u) {
    out << ',';
    put(out, row.rectified ? v : nan);
  }
  out << ',' << (row.rectified ? 1 : 0) << ',' << (row.rectified && r.overridden ? 1 : 0) << ','
      << (row.rectified ? toString(r.qp.status) : "not_run") << ','
      << (row.rectified ? r.qp.iterations : 0) << ',';
  put(out, row.rectified ? r.qp.relaxation : 0.0);
  out << ',';
  bool first = true;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (row.rectified && static_cast<int>(i) < r.num_barriers && r.barriers[i].active) {
      out << (first ? "" : "|") << names[i];
      first = false;
    }
  }
  for (std::size_t i = 0; i < names.size(); ++i) {
    out << ',';
    put(out, i < row.h.size() ? row.h[i] : nan);
  }
  for (std::size_t i = 0; i < names.size(); ++i) {
    out << ','
        << (row.rectified && static_cast<int>(i) < r.num_barriers && r.barriers[i].active ? 1 : 0);
  }
  if (truth) {
    for (int i = 0; i < 3; ++i) {
      out << ',';
      put(out, row.has_truth ? row.truth_position_m[i] : nan);
    }
  }
  out << ',';
  if (row.matches >= 0) out << row.matches;
  out << '\n';
}

namespace {

void emitExpertise(YAML::Emitter& y, const Expertise& e) {
  y << YAML::BeginMap;
  y << YAML::Key << "roll_rad2" << YAML::Value << e.roll_rad2;
  y << YAML::Key << "pitch_rad2" << YAML::Value << e.pitch_rad2;
  y << YAML::Key << "thrust_n2" << YAML::Value << e.thrust_n2;
  y << YAML::Key << "total_acceleration_m2ps4" << YAML::Value << e.acceleration_m2ps4;
  y << YAML::Key << "duration_s" << YAML::Value << e.duration_s;
  y << YAML::EndMap;
}

void emitConstraints(YAML::Emitter& y, const std::vector<ConstraintReport>& reports) {
  y << YAML::BeginMap;
  for (const ConstraintReport& r : reports) {
    y << YAML::Key << r.name << YAML::Value << YAML::BeginMap;
    y << YAML::Key << "engaged" << YAML::Value << r.engaged;
    y << YAML::Key << "min_h" << YAML::Value;
    if (r.engaged) {
      y << r.min_h;
    } else {
      y << YAML::Null;
    }
    y << YAML::Key << "min_h_t_s" << YAML::Value << r.min_h_t_s;
    y << YAML::Key << "time_in_violation_s" << YAML::Value << r.time_in_violation_s;
    y << YAML::EndMap;
  }
  y << YAML::EndMap;
}

}  // namespace

std::string replayReportYaml(const ReplayReport& report, const ReplayOptions& options) {
  const ReplaySummary& s = report.summary;
  const ReplayComparison& c = report.comparison;
  YAML::Emitter y;
  y.SetDoublePrecision(17);
  y << YAML::BeginMap;
  y << YAML::Key << "bag" << YAML::Value << options.bag_path;
  y << YAML::Key << "label" << YAML::Value << options.label;
  y << YAML::Key << "scenario" << YAML::Value << report.scenario;
  y << YAML::Key << "config_source" << YAML::Value << report.config_source;
  y << YAML::Key << "state_source" << YAML::Value << report.state_source;
  y << YAML::Key << "summary" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "duration_s" << YAML::Value << s.duration_s;
  y << YAML::Key << "armed_s" << YAML::Value << s.armed_s;
  y << YAML::Key << "ticks" << YAML::Value << s.ticks;
  y << YAML::Key << "armed_ticks" << YAML::Value << s.armed_ticks;
  y << YAML::Key << "flights" << YAML::Value << s.flights;
  y << YAML::Key << "rectified_ticks" << YAML::Value << s.rectified_ticks;
  y << YAML::Key << "overridden_ticks" << YAML::Value << s.overridden_ticks;
  y << YAML::Key << "fraction_overridden" << YAML::Value << s.overriddenFraction();
  y << YAML::Key << "qp_relaxed_ticks" << YAML::Value << s.relaxed_ticks;
  y << YAML::Key << "rectifier_failed_ticks" << YAML::Value << s.failed_ticks;
  y << YAML::Key << "deepest_violation" << YAML::Value << s.deepest_violation;
  y << YAML::Key << "deepest_constraint" << YAML::Value << s.deepest_constraint;
  y << YAML::Key << "constraints" << YAML::Value;
  emitConstraints(y, s.constraints);
  y << YAML::Key << "expertise" << YAML::Value;
  emitExpertise(y, s.expertise);
  if (s.has_truth) {
    y << YAML::Key << "truth" << YAML::Value << YAML::BeginMap;
    y << YAML::Key << "deepest_violation_m" << YAML::Value << s.truth_deepest_violation_m;
    y << YAML::Key << "constraints" << YAML::Value;
    emitConstraints(y, s.truth_constraints);
    y << YAML::EndMap;
  }
  y << YAML::EndMap;
  y << YAML::Key << "comparison" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "result" << YAML::Value
    << (c.has_mismatch ? "mismatched"
        : c.matched()  ? "matched"
                       : "not_compared");
  y << YAML::Key << "message" << YAML::Value << c.message;
  y << YAML::Key << "ticks_compared" << YAML::Value << c.ticks_compared;
  y << YAML::Key << "ticks_mismatched" << YAML::Value << c.ticks_mismatched;
  y << YAML::Key << "skipped_ticks" << YAML::Value << report.skipped_ticks;
  y << YAML::Key << "cmd_vel_checked" << YAML::Value << c.cmd_vel_checked;
  y << YAML::Key << "cmd_vel_matched" << YAML::Value << c.cmd_vel_matched;
  y << YAML::Key << "cmd_vel_exit_zeros" << YAML::Value << c.cmd_vel_exit_zeros;
  y << YAML::Key << "cmd_vel_unchecked" << YAML::Value << c.cmd_vel_unchecked;
  y << YAML::Key << "ticks_after_recording_end" << YAML::Value << c.ticks_after_recording_end;
  if (c.has_mismatch) {
    y << YAML::Key << "first_mismatch" << YAML::Value << YAML::BeginMap;
    y << YAML::Key << "index" << YAML::Value << c.first.index;
    y << YAML::Key << "tick" << YAML::Value << c.first.tick;
    y << YAML::Key << "stamp_s" << YAML::Value << c.first.stamp_s;
    y << YAML::Key << "t_s" << YAML::Value << c.first.t_s;
    y << YAML::Key << "field" << YAML::Value << c.first.field;
    y << YAML::Key << "recorded" << YAML::Value << c.first.recorded;
    y << YAML::Key << "replayed" << YAML::Value << c.first.replayed;
    y << YAML::EndMap;
  }
  if (c.has_recorded_expertise) {
    y << YAML::Key << "recorded_expertise_last_armed" << YAML::Value;
    emitExpertise(y, c.recorded_expertise);
  }
  y << YAML::EndMap;
  if (!report.config_differences.empty()) {
    y << YAML::Key << "config_differences" << YAML::Value << report.config_differences;
  }
  if (!report.notes.empty()) y << YAML::Key << "notes" << YAML::Value << report.notes;
  y << YAML::Key << "performance" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "messages_read" << YAML::Value << report.messages_read;
  y << YAML::Key << "read_s" << YAML::Value << report.read_s;
  y << YAML::Key << "replay_s" << YAML::Value << report.replay_s;
  y << YAML::Key << "ticks_per_s" << YAML::Value
    << (report.replay_s > 0.0 ? s.ticks / report.replay_s : 0.0);
  y << YAML::EndMap;
  y << YAML::EndMap;
  return std::string(y.c_str()) + "\n";
}

std::string formatReplayReport(const ReplayReport& report) {
  const ReplaySummary& s = report.summary;
  const ReplayComparison& c = report.comparison;
  std::ostringstream out;
  char line[512];
  std::snprintf(line, sizeof(line),
                "scenario %s, config from %s, state from %s\n"
                "%ld ticks over %.2f s, %.2f s armed in %ld flight(s); overridden %.1f %% of "
                "rectified ticks, QP relaxed on %ld, rectifier failed on %ld\n",
                report.scenario.c_str(), report.config_source.c_str(), report.state_source.c_str(),
                s.ticks, s.duration_s, s.armed_s, s.flights, 100.0 * s.overriddenFraction(),
                s.relaxed_ticks, s.failed_ticks);
  out << line;
  for (const ConstraintReport& r : s.constraints) {
    if (r.engaged) {
      std::snprintf(line, sizeof(line), "  %-20s min h %+9.4f at t = %7.2f s, %.2f s violated\n",
                    r.name.c_str(), r.min_h, r.min_h_t_s, r.time_in_violation_s);
    } else {
      std::snprintf(line, sizeof(line), "  %-20s never satisfied while armed\n", r.name.c_str());
    }
    out << line;
  }
  std::snprintf(line, sizeof(line),
                "expertise (eq. 21): roll %.4g rad^2, pitch %.4g rad^2, thrust %.4g N^2, "
                "total %.4g (m/s^2)^2 over %.2f s\n",
                s.expertise.roll_rad2, s.expertise.pitch_rad2, s.expertise.thrust_n2,
                s.expertise.acceleration_m2ps4, s.expertise.duration_s);
  out << line;
  if (s.has_truth) {
    std::snprintf(line, sizeof(line), "ground truth: deepest violation %.4f m\n",
                  s.truth_deepest_violation_m);
    out << line;
  }
  for (const std::string& n : report.notes) out << "note: " << n << "\n";
  for (const std::string& d : report.config_differences) out << "config differs: " << d << "\n";
  if (!c.has_recording) {
    out << c.message << "\n";
  } else if (c.has_mismatch && c.first.field == "cmd_vel") {
    std::snprintf(line, sizeof(line),
                  "MISMATCH: every tick matches its status, but %ld of %ld recorded cmd_vel "
                  "messages match no replayed command nearby; first near tick %u (stamp %.9f): "
                  "recorded %s, replayed %s\n",
                  c.cmd_vel_checked - c.cmd_vel_matched, c.cmd_vel_checked, c.first.tick,
                  c.first.stamp_s, c.first.recorded.c_str(), c.first.replayed.c_str());
    out << line;
  } else if (c.has_mismatch) {
    std::snprintf(line, sizeof(line),
                  "MISMATCH: %ld of %ld ticks differ; first at tick %u (row %ld, stamp %.9f, "
                  "t = %.3f s): %s recorded %s, replayed %s\n",
                  c.ticks_mismatched, c.ticks_compared, c.first.tick, c.first.index,
                  c.first.stamp_s, c.first.t_s, c.first.field.c_str(), c.first.recorded.c_str(),
                  c.first.replayed.c_str());
    out << line;
  } else if (c.ticks_compared > 0) {
    std::snprintf(line, sizeof(line),
                  "reproduced bit for bit: %ld ticks (and %ld of %ld cmd_vel messages)\n",
                  c.ticks_compared, c.cmd_vel_matched, c.cmd_vel_checked);
    out << line;
  } else {
    out << c.message << "\n";
  }
  if (c.has_recording && (c.ticks_after_recording_end > 0 || c.cmd_vel_unchecked > 0)) {
    std::snprintf(line, sizeof(line),
                  "not checked (the recording started or stopped while the node ran): %ld "
                  "tick(s), %ld cmd_vel message(s)\n",
                  c.ticks_after_recording_end, c.cmd_vel_unchecked);
    out << line;
  }
  return out.str();
}

}  // namespace wrapper
}  // namespace cbf_teleop
