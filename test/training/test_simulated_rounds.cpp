// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// Practice rounds of the scripted pilots through the core's lock-step closed loop into a training
// log, as a lab's week would fill it: GIVEN a trainee whose rounds go novice -> circler -> expert
// (a synthetic learning curve) and one who stays a novice, THEN the log holds every round with
// its figures, the novice scores worse than the expert on eq. (21) and overrides, the progress
// report (scripts/training_report.py) draws the page and the CSV from it, and the curriculum
// sends each pilot to the right scenario next (scripts/training_next.py).
// CBF_TELEOP_TRAINING_REPORT_DIR=<dir> keeps the database and the report there (the picture in
// doc/training.md is drawn so).
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cbf_teleop/sim/closed_loop.h"
#include "cbf_teleop/training/training_log.h"
#include "cbf_teleop/training/training_recorder.h"
#include "flight_day.h"

namespace cbf_teleop {
namespace training {
namespace {

const std::string kSource = CBF_TELEOP_SOURCE_DIR;

ClosedLoopConfig flight(const std::string& scenario, PilotProfile profile, std::uint64_t seed) {
  ClosedLoopConfig c = test::flightDayConfig(scenario, profile, seed);
  // The trainee flies for 40 s from the start and disarms (the vehicle drops from the box's
  // floor, 0.6 m): a scripted landing would push into the floor barrier for seconds and count
  // as overridden, for the expert as for the novice.
  c.pilot.duration_s = 60.0;
  c.disarm_at_s = 40.0;
  c.duration_s = 42.0;
  return c;
}

struct Practice {
  std::string pilot;
  std::string scenario;
  PilotProfile profile;
  std::uint64_t seed;
};

/// ada learns: the box as a novice, then circling, then as an expert; then the tube. bob stays a
/// novice in the box. Interleaved as a lab's days are, four rounds a morning.
std::vector<Practice> week() {
  using P = PilotProfile;
  return {
      {"ada", "box", P::kNovice, 1},   {"bob", "box", P::kNovice, 11},
      {"ada", "box", P::kNovice, 2},   {"bob", "box", P::kNovice, 12},
      {"ada", "box", P::kNovice, 3},   {"bob", "box", P::kNovice, 13},
      {"ada", "box", P::kCircler, 5},  {"ada", "box", P::kExpert, 6},
      {"bob", "box", P::kNovice, 14},  {"ada", "box", P::kExpert, 7},
      {"ada", "box", P::kExpert, 8},   {"bob", "box", P::kNovice, 15},
      {"ada", "tube", P::kNovice, 9},  {"ada", "tube", P::kExpert, 11},
      {"ada", "tube", P::kExpert, 12}, {"bob", "box", P::kNovice, 16},
  };
}

constexpr double kMonday = 1777878000.0;  // 2026-05-04T07:00:00Z

std::string outputDir() {
  if (const char* keep = std::getenv("CBF_TELEOP_TRAINING_REPORT_DIR")) return keep;
  std::string pattern = "/tmp/cbf_simulated_rounds_XXXXXX";
  return mkdtemp(&pattern[0]);
}

std::string scalar(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  std::string out;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_stmt* stmt = nullptr;
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr) == SQLITE_OK &&
        sqlite3_step(stmt) == SQLITE_ROW && sqlite3_column_text(stmt, 0) != nullptr) {
      out = reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0));
    }
    sqlite3_finalize(stmt);
  }
  sqlite3_close(db);
  return out;
}

/// Runs a shell command; its exit code, and its standard output in *out.
int run(const std::string& command, std::string* out) {
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return -1;
  char buffer[4096];
  std::size_t n;
  out->clear();
  while ((n = std::fread(buffer, 1, sizeof(buffer), pipe)) > 0) out->append(buffer, n);
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(SimulatedRounds, AWeekOfPracticeGivesAReportAndTheNextScenario) {
  const std::string dir = outputDir();
  const std::string db = dir + "/lab.sqlite";
  std::remove(db.c_str());
  RoundParams round;
  round.override_threshold_mps2 = 0.2;
  round.airborne_above_arming_m = 0.05;
  round.entry_margin_m = 0.05;

  int k = 0;
  for (const Practice& p : week()) {
    const ClosedLoopConfig c = flight(p.scenario, p.profile, p.seed);
    SessionInfo info;
    info.pilot = p.pilot;
    info.vehicle = "sim";
    info.scenario = p.scenario;
    info.config_digest = p.scenario == "box" ? "5eed0b0x" : "5eed70be";
    info.config_yaml = "scenario: {name: " + p.scenario + "}\n";
    info.source =
        std::string("simulation, ") + toString(p.profile) + " seed " + std::to_string(p.seed);
    info.round = round;
    describeConstraints(c.barriers, &info);
    LogOptions options;
    options.path = db;
    TrainingLog log(options, info);
    log.start();
    TrainingRecorder recorder(round, c.barriers, 1.0, &log);
    // Four rounds a morning, Monday to Thursday, 20 minutes apart.
    const double wall0 = kMonday + 86400.0 * (k / 4) + 1200.0 * (k % 4);
    runClosedLoop(
        c, [&](const ClosedLoopStep& step) { recorder.add(*step.supervised, wall0 + step.t_s); });
    recorder.stop(wall0 + c.duration_s);
    ASSERT_TRUE(log.flush(30.0)) << log.status().message;
    ++k;
  }

  const int n = static_cast<int>(week().size());
  EXPECT_EQ(scalar(db, "SELECT count(*) FROM rounds"), std::to_string(n));
  EXPECT_EQ(scalar(db, "SELECT count(*) FROM rounds WHERE ending = 'disarmed'"), std::to_string(n));
  EXPECT_EQ(scalar(db, "PRAGMA integrity_check"), "ok");
  // The learning curve is in the figures: in the box ada's novice rounds score worse than her
  // expert rounds on eq. (21) and on overrides, and the expert is never overridden.
  const double novice = std::stod(
      scalar(db,
             "SELECT avg(expertise_acceleration_m2ps4) FROM round_view WHERE pilot = 'ada' AND "
             "scenario = 'box' AND source LIKE '%novice%'"));
  const double expert = std::stod(
      scalar(db,
             "SELECT avg(expertise_acceleration_m2ps4) FROM round_view WHERE pilot = 'ada' AND "
             "scenario = 'box' AND source LIKE '%expert%'"));
  EXPECT_GT(novice, 10.0 * expert) << "novice " << novice << ", expert " << expert;
  EXPECT_EQ(scalar(db, "SELECT max(overridden_steps) FROM round_view WHERE source LIKE '%expert%'"),
            "0");
  EXPECT_GT(std::stod(scalar(db, "SELECT min(airborne_s) FROM rounds")), 25.0);

  const std::string curriculum = kSource + "/config/curriculum.yaml";
  std::string out;
  const std::string report = dir + "/report.html";
  ASSERT_EQ(run("/usr/bin/python3 " + kSource + "/scripts/training_report.py --db " + db +
                    " --curriculum " + curriculum + " -o " + report,
                &out),
            0)
      << out;
  const std::string page = slurp(report);
  EXPECT_NE(page.find("<h2 id='ada'>ada</h2>"), std::string::npos);
  EXPECT_NE(page.find("<h2 id='bob'>bob</h2>"), std::string::npos);
  std::size_t images = 0;
  for (std::size_t at = page.find("data:image/png;base64,"); at != std::string::npos;
       at = page.find("data:image/png;base64,", at + 1)) {
    ++images;
  }
  EXPECT_EQ(images, 2u);  // one figure per pilot
  const std::string csv = slurp(dir + "/report.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), n + 1);
  EXPECT_EQ(csv.rfind("pilot,vehicle,scenario,", 0), 0u);

  // ada passed the box and works on the tube; bob is still in the box.
  ASSERT_EQ(run("/usr/bin/python3 " + kSource + "/scripts/training_next.py --db " + db +
                    " --pilot ada --curriculum " + curriculum + " 2>/dev/null",
                &out),
            0);
  EXPECT_EQ(out, "tube\n");
  ASSERT_EQ(run("/usr/bin/python3 " + kSource + "/scripts/training_next.py --db " + db +
                    " --pilot bob --curriculum " + curriculum + " 2>/dev/null",
                &out),
            0);
  EXPECT_EQ(out, "box\n");
  ASSERT_EQ(run("/usr/bin/python3 " + kSource + "/scripts/training_next.py --db " + db +
                    " --pilot carol --curriculum " + curriculum + " --print scenario 2>/dev/null",
                &out),
            0);
  EXPECT_EQ(out.rfind("name: box\n", 0), 0u) << out;
  EXPECT_NE(out.find("constraints:"), std::string::npos);
}

}  // namespace
}  // namespace training
}  // namespace cbf_teleop
