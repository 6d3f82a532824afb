// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// The training log against what a lab does to a database file: GIVEN rounds handed over by the
// control loop THEN they are in the file (WAL, versioned schema); GIVEN a node killed with
// SIGKILL mid-round THEN the file is intact and the round is marked interrupted with what it had;
// GIVEN another process reading the file during a round, a lock held by another writer, a full
// disk, a full queue, a file of a newer version or no database at all THEN the loop's post()
// never waits, the state says what is wrong, and nothing written before is lost; GIVEN clean
// stops at random moments, or behind another process' lock, THEN the rounds end in the file as
// they ended.
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "cbf_teleop/training/schema.h"
#include "cbf_teleop/training/spsc_queue.h"
#include "cbf_teleop/training/training_log.h"
#include "cbf_teleop/training/training_recorder.h"

namespace cbf_teleop {
namespace training {
namespace {

using Rows = std::vector<std::vector<std::string>>;

/// A fresh directory under TMPDIR for one test's files.
std::string freshDir() {
  std::string pattern = std::string(std::getenv("TMPDIR") ? std::getenv("TMPDIR") : "/tmp") +
                        "/cbf_training_log_XXXXXX";
  char* dir = mkdtemp(&pattern[0]);
  return dir != nullptr ? dir : "";
}

/// Runs `sql` on `path` in a read-only connection of its own; every row as text ("NULL").
Rows query(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  Rows rows;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    sqlite3_close(db);
    ADD_FAILURE() << "cannot open " << path;
    return rows;
  }
  sqlite3_busy_timeout(db, 2000);
  sqlite3_stmt* stmt = nullptr;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr) != SQLITE_OK) {
    ADD_FAILURE() << sql << ": " << sqlite3_errmsg(db);
  } else {
    while (sqlite3_step(stmt) == SQLITE_ROW) {
      std::vector<std::string> row;
      for (int i = 0; i < sqlite3_column_count(stmt); ++i) {
        const unsigned char* t = sqlite3_column_text(stmt, i);
        row.push_back(t != nullptr ? reinterpret_cast<const char*>(t) : "NULL");
      }
      rows.push_back(row);
    }
  }
  sqlite3_finalize(stmt);
  sqlite3_close(db);
  return rows;
}

std::string scalar(const std::string& path, const std::string& sql) {
  const Rows rows = query(path, sql);
  return rows.empty() || rows[0].empty() ? "" : rows[0][0];
}

SessionInfo session(const std::string& vehicle = "cf1") {
  SessionInfo info;
  info.pilot = "ada";
  info.vehicle = vehicle;
  info.scenario = "box";
  info.config_digest = "0123456789abcdef";
  info.config_yaml = "vehicle: {mass_kg: 0.033}\n";
  info.source = "test";
  info.constraint_names = {"floor", "speed_limit"};
  info.constraint_units = {"m", "m/s"};
  info.round.override_threshold_mps2 = 0.2;
  info.round.airborne_above_arming_m = 0.05;
  info.round.entry_margin_m = 0.05;
  return info;
}

LogOptions options(const std::string& path) {
  LogOptions o;
  o.path = path;
  o.busy_timeout_s = 0.05;
  o.retry_period_s = 0.05;
  return o;
}

/// A round as the tracker would give it, `steps` steps long.
RoundStats round(std::uint32_t number, long steps, RoundEnd end = RoundEnd::kInProgress) {
  RoundStats s;
  s.round = number;
  s.start_s = 100.0;
  s.end_s = 100.0 + 0.01 * steps;
  s.armed_s = s.end_s - s.start_s;
  s.airborne_s = 0.5 * s.armed_s;
  s.steps = steps;
  s.rectified_steps = steps;
  s.overridden_steps = steps / 4;
  s.deviation_sum_mps2 = 0.1 * steps;
  s.max_deviation_mps2 = 1.5;
  s.expertise.acceleration_m2ps4 = 0.25;
  s.expertise.roll_rad2 = 0.001;
  s.expertise.duration_s = s.armed_s;
  s.failsafes[static_cast<int>(FailsafeCause::kJoystickLost)] = 1;
  s.num_constraints = 2;
  s.constraints[0].engaged = true;
  s.constraints[0].min_h = -0.03;
  s.constraints[0].min_h_t_s = 1.5;
  s.constraints[0].time_in_violation_s = 0.2;
  s.end = end;
  return s;
}

constexpr double kWall = 1777636800.0;  // 2026-05-01T12:00:00Z

bool waitFor(const std::function<bool()>& done, double timeout_s = 10.0) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return done();
}

TEST(SpscQueue, BoundedAndInOrder) {
  SpscQueue<int> q(3);
  EXPECT_EQ(q.capacity(), 3u);
  int v = 0;
  EXPECT_FALSE(q.pop(&v));
  EXPECT_TRUE(q.push(1));
  EXPECT_TRUE(q.push(2));
  EXPECT_TRUE(q.push(3));
  EXPECT_FALSE(q.push(4));
  ASSERT_TRUE(q.pop(&v));
  EXPECT_EQ(v, 1);
  EXPECT_TRUE(q.push(5));
  for (int expected : {2, 3, 5}) {
    ASSERT_TRUE(q.pop(&v));
    EXPECT_EQ(v, expected);
  }
  EXPECT_FALSE(q.pop(&v));
}

TEST(SpscQueue, TwoThreadsLoseNothing) {
  SpscQueue<long> q(8);
  constexpr long kCount = 20000;
  std::thread producer([&q] {
    for (long i = 0; i < kCount; ++i) {
      while (!q.push(i)) std::this_thread::yield();
    }
  });
  long expected = 0, v = 0;
  while (expected < kCount) {
    if (q.pop(&v)) {
      ASSERT_EQ(v, expected);
      ++expected;
    } else {
      std::this_thread::yield();
    }
  }
  producer.join();
}

TEST(LogOptions, ValidatesEachKey) {
  EXPECT_TRUE(options("/tmp/x.sqlite").validate().empty());
  LogOptions o;
  o.queue_capacity = 1;
  o.busy_timeout_s = -1.0;
  o.retry_period_s = 0.0;
  o.max_page_count = -1;
  const std::vector<std::string> e = o.validate();
  ASSERT_EQ(e.size(), 5u);
  EXPECT_EQ(e[0], "database: must not be empty");
  EXPECT_EQ(e[1], "queue_capacity: must be in [2, 4096]");
}

TEST(TrainingLog, WritesRoundsWithTheirSessionInWalMode) {
  const std::string path = freshDir() + "/lab.sqlite";
  {
    TrainingLog log(options(path), session());
    log.start();
    EXPECT_TRUE(log.post(round(1, 0), kWall, kWall));
    EXPECT_TRUE(log.post(round(1, 100), kWall, kWall + 1.0));
    EXPECT_TRUE(log.post(round(1, 200, RoundEnd::kDisarmed), kWall, kWall + 2.0));
    EXPECT_TRUE(log.post(round(2, 50), kWall + 10.0, kWall + 10.5));
    ASSERT_TRUE(log.flush(10.0)) << log.status().message;
    EXPECT_EQ(log.state(), LogState::kOk);
    const LogStatus status = log.status();
    EXPECT_EQ(status.updates_posted, 4);
    EXPECT_EQ(status.rounds_written, 1);  // round 2 is still running
    EXPECT_EQ(status.dropped, 0);
    EXPECT_EQ(status.write_errors, 0);
  }
  EXPECT_EQ(scalar(path, "PRAGMA journal_mode"), "wal");
  EXPECT_EQ(scalar(path, "PRAGMA user_version"), std::to_string(kTrainingSchemaVersion));
  EXPECT_EQ(scalar(path, "PRAGMA integrity_check"), "ok");
  const Rows rounds = query(path,
                            "SELECT number, pilot, vehicle, scenario, ending, steps, "
                            "overridden_steps, override_share, started_at, ended_at, duration_s, "
                            "failsafes, failsafes_joystick_lost, config_digest "
                            "FROM round_view ORDER BY number");
  ASSERT_EQ(rounds.size(), 2u);
  EXPECT_EQ(rounds[0][0], "1");
  EXPECT_EQ(rounds[0][1], "ada");
  EXPECT_EQ(rounds[0][2], "cf1");
  EXPECT_EQ(rounds[0][3], "box");
  EXPECT_EQ(rounds[0][4], "disarmed");
  EXPECT_EQ(rounds[0][5], "200");
  EXPECT_EQ(rounds[0][6], "50");
  EXPECT_EQ(rounds[0][7], "0.25");
  EXPECT_EQ(rounds[0][8], "2026-05-01T12:00:00.000Z");
  EXPECT_EQ(rounds[0][9], "2026-05-01T12:00:02.000Z");
  EXPECT_EQ(rounds[0][10], "2.0");
  EXPECT_EQ(rounds[0][11], "1");
  EXPECT_EQ(rounds[0][12], "1");
  EXPECT_EQ(rounds[0][13], "0123456789abcdef");
  EXPECT_EQ(rounds[1][4], "in progress");
  EXPECT_EQ(rounds[1][9], "NULL");
  const Rows constraints = query(path,
                                 "SELECT name, unit, engaged, min_h, deepest_excursion "
                                 "FROM round_constraints JOIN rounds ON rounds.id = round_id "
                                 "WHERE number = 1 ORDER BY idx");
  ASSERT_EQ(constraints.size(), 2u);
  EXPECT_EQ(constraints[0], (std::vector<std::string>{"floor", "m", "1", "-0.03", "0.03"}));
  EXPECT_EQ(constraints[1], (std::vector<std::string>{"speed_limit", "m/s", "0", "NULL", "0.0"}));
  EXPECT_EQ(scalar(path, "SELECT yaml FROM configurations"), "vehicle: {mass_kg: 0.033}\n");
  EXPECT_EQ(scalar(path, "SELECT count(*) FROM sessions"), "1");
}

// GIVEN a writer that has not started (stalled), THEN post() fails when the queue is full, says
// so, and counts it; an end that did not get in is handed over at the next step.
TEST(TrainingLog, AFullQueueIsCountedAndTheEndIsHandedOverLater) {
  const std::string path = freshDir() + "/lab.sqlite";
  LogOptions o = options(path);
  o.queue_capacity = 2;
  TrainingLog log(o, session());
  EXPECT_TRUE(log.post(round(1, 0), kWall, kWall));
  EXPECT_TRUE(log.post(round(1, 10), kWall, kWall));
  EXPECT_FALSE(log.post(round(1, 20, RoundEnd::kDisarmed), kWall, kWall));
  EXPECT_EQ(log.state(), LogState::kQueueFull);
  EXPECT_EQ(log.dropped(), 1);
  EXPECT_FALSE(logHealthy(log.state()));
  log.start();
  EXPECT_TRUE(log.flush(10.0));
  EXPECT_EQ(scalar(path, "SELECT ending FROM rounds"), "in progress");
  EXPECT_TRUE(log.post(round(1, 20, RoundEnd::kDisarmed), kWall, kWall));
  EXPECT_TRUE(log.flush(10.0));
  EXPECT_EQ(scalar(path, "SELECT ending FROM rounds"), "disarmed");
}

TEST(TrainingRecorder, RetriesAnEndTheQueueRefused) {
  const std::string path = freshDir() + "/lab.sqlite";
  LogOptions o = options(path);
  o.queue_capacity = 2;
  TrainingLog log(o, session());
  RoundParams rp = session().round;
  TrainingRecorder recorder(rp, {}, 1.0, &log);
  SupervisorDecision armed, disarmed;
  armed.mode = FlightMode::kArmed;
  disarmed.mode = FlightMode::kDisarmed;
  disarmed.events[0].event = SupervisorEvent::kDisarmedByButton;
  disarmed.num_events = 1;
  SupervisedStep step;
  step.decision = &armed;
  step.just_armed = true;
  step.t_s = 0.0;
  EXPECT_EQ(recorder.add(step, kWall), RoundUpdate::kStarted);
  step.just_armed = false;
  step.t_s = 1.5;
  recorder.add(step, kWall + 1.5);  // a checkpoint: the queue is now full
  step.decision = &disarmed;
  step.t_s = 2.0;
  EXPECT_EQ(recorder.add(step, kWall + 2.0), RoundUpdate::kEnded);
  EXPECT_TRUE(recorder.endPending());
  log.start();
  ASSERT_TRUE(waitFor([&] { return log.flush(0.0); }));
  step.t_s = 2.01;
  recorder.add(step, kWall + 2.01);
  EXPECT_FALSE(recorder.endPending());
  ASSERT_TRUE(log.flush(10.0));
  EXPECT_EQ(scalar(path, "SELECT ending || ' ' || ended_at FROM rounds"),
            "disarmed 2026-05-01T12:00:02.000Z");
}

// GIVEN another process that holds the file open read-only, inside a read transaction, for the
// whole round, THEN every update is written meanwhile, and that reader sees them once it starts
// a new transaction.
TEST(TrainingLog, AnotherProcessReadingDuringTheRoundDoesNotStopTheLog) {
  const std::string path = freshDir() + "/lab.sqlite";
  TrainingLog log(options(path), session());
  log.start();
  ASSERT_TRUE(log.post(round(1, 0), kWall, kWall));
  ASSERT_TRUE(log.flush(10.0));

  int to_child[2], to_parent[2];
  ASSERT_EQ(pipe(to_child), 0);
  ASSERT_EQ(pipe(to_parent), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // The reader: read-only, a read transaction held open across the writer's updates.
    sqlite3* db = nullptr;
    if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) _exit(10);
    sqlite3_stmt* count = nullptr;
    sqlite3_prepare_v2(db, "SELECT max(steps) FROM rounds", -1, &count, nullptr);
    auto steps = [&] {
      sqlite3_reset(count);
      return sqlite3_step(count) == SQLITE_ROW ? sqlite3_column_int(count, 0) : -1;
    };
    sqlite3_exec(db, "BEGIN", nullptr, nullptr, nullptr);
    const int at_start = steps();
    char c = 'r';
    if (write(to_parent[1], &c, 1) != 1) _exit(11);
    if (read(to_child[0], &c, 1) != 1) _exit(12);
    const int in_snapshot = steps();  // still the snapshot of the transaction's start
    sqlite3_reset(count);
    sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr);
    const int after = steps();
    sqlite3_finalize(count);
    sqlite3_close(db);
    _exit(at_start == 0 && in_snapshot == 0 && after == 300 ? 0 : 13);
  }
  char c = 0;
  ASSERT_EQ(read(to_parent[0], &c, 1), 1);
  for (long steps = 100; steps <= 300; steps += 100) {
    ASSERT_TRUE(log.post(round(1, steps), kWall, kWall + steps * 0.01));
    ASSERT_TRUE(log.flush(10.0)) << log.status().message;
  }
  EXPECT_EQ(log.state(), LogState::kOk);
  EXPECT_EQ(log.writeErrors(), 0);
  ASSERT_EQ(write(to_child[1], &c, 1), 1);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "the reader saw the wrong rounds";
}

// GIVEN another writer holding the file locked, THEN the log says "database locked" and counts
// its failed tries while post() goes on at once; once the lock is gone, everything is written.
TEST(TrainingLog, ALockedDatabaseIsAStateAndRetried) {
  const std::string path = freshDir() + "/lab.sqlite";
  TrainingLog log(options(path), session());
  log.start();
  ASSERT_TRUE(log.post(round(1, 0), kWall, kWall));
  ASSERT_TRUE(log.flush(10.0));

  sqlite3* other = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &other), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(other, "BEGIN EXCLUSIVE", nullptr, nullptr, nullptr), SQLITE_OK);
  // post() takes no lock of the file's: it only queues.
  for (long steps = 10; steps <= 50; steps += 10) {
    EXPECT_TRUE(log.post(round(1, steps), kWall, kWall + 1.0));
  }
  EXPECT_TRUE(log.post(round(1, 60, RoundEnd::kDisarmed), kWall, kWall + 1.0));
  ASSERT_TRUE(waitFor([&] { return log.state() == LogState::kLocked && log.writeErrors() > 0; }));
  EXPECT_NE(log.status().message.find("locked"), std::string::npos) << log.status().message;
  EXPECT_FALSE(log.flush(0.2));
  ASSERT_EQ(sqlite3_exec(other, "COMMIT", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(other);
  ASSERT_TRUE(log.flush(10.0)) << log.status().message;
  EXPECT_EQ(log.state(), LogState::kOk);
  EXPECT_EQ(scalar(path, "SELECT steps || ' ' || ending FROM rounds"), "60 disarmed");
}

// GIVEN a file that cannot grow (PRAGMA max_page_count, as a full disk), THEN the log says
// "disk full", the rounds already in the file stay, and the file stays intact.
TEST(TrainingLog, AFullDiskIsAStateAndLosesNothingWritten) {
  const std::string path = freshDir() + "/lab.sqlite";
  {
    TrainingLog log(options(path), session());
    log.start();
    ASSERT_TRUE(log.post(round(1, 10, RoundEnd::kDisarmed), kWall, kWall));
    ASSERT_TRUE(log.flush(10.0));
  }
  const long pages = std::stol(scalar(path, "PRAGMA page_count"));
  LogOptions o = options(path);
  o.max_page_count = pages + 1;
  TrainingLog log(o, session());
  log.start();
  // Each round adds rows; a few pages' worth does not fit.
  for (std::uint32_t n = 1; n <= 60; ++n) {
    log.post(round(n, 10 * n, RoundEnd::kDisarmed), kWall + n, kWall + n + 1.0);
  }
  ASSERT_TRUE(waitFor([&] { return log.state() == LogState::kFull; }))
      << toString(log.state()) << ": " << log.status().message;
  EXPECT_GT(log.writeErrors(), 0);
  EXPECT_GT(log.status().rounds_waiting, 0);
  EXPECT_FALSE(log.flush(0.2));
  EXPECT_EQ(scalar(path, "PRAGMA integrity_check"), "ok");
  EXPECT_EQ(scalar(path, "SELECT steps FROM rounds WHERE session_id = 1"), "10");
}

// GIVEN a process writing a round that is killed with SIGKILL mid-round, THEN the file is
// intact, the round is in it as of its last update, "in progress"; AND the next log opened for
// that vehicle (or on this host after the process is gone) marks it interrupted.
void killMidRound(const std::string& vehicle_after) {
  const std::string path = freshDir() + "/lab.sqlite";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    LogOptions o = options(path);
    TrainingLog log(o, session("cf1"));
    log.start();
    for (long steps = 0;; steps += 10) {
      log.post(round(1, steps), kWall, kWall + 0.01 * steps);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  // Killed while it writes, once it has written a good part of the round.
  ASSERT_TRUE(waitFor([&] {
    if (access(path.c_str(), F_OK) != 0 ||
        scalar(path, "SELECT count(*) FROM sqlite_master WHERE name = 'rounds'") != "1") {
      return false;
    }
    const std::string steps = scalar(path, "SELECT coalesce(max(steps), 0) FROM rounds");
    return !steps.empty() && std::stol(steps) >= 500;
  }));
  ASSERT_EQ(kill(child, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status));

  EXPECT_EQ(scalar(path, "PRAGMA integrity_check"), "ok");
  EXPECT_EQ(scalar(path, "SELECT ending FROM rounds"), "in progress");
  const long steps_at_kill = std::stol(scalar(path, "SELECT steps FROM rounds"));
  EXPECT_GE(steps_at_kill, 500);
  const std::string updated_at = scalar(path, "SELECT updated_at FROM rounds");

  TrainingLog log(options(path), session(vehicle_after));
  log.start();
  ASSERT_TRUE(log.flush(10.0)) << log.status().message;
  EXPECT_EQ(log.status().interrupted_marked, 1);
  EXPECT_EQ(scalar(path, "SELECT ending FROM rounds"), "interrupted");
  EXPECT_EQ(scalar(path, "SELECT ended_at FROM rounds"), updated_at);
  EXPECT_EQ(std::stol(scalar(path, "SELECT steps FROM rounds")), steps_at_kill);
  EXPECT_EQ(scalar(path, "SELECT count(*) FROM round_constraints"), "2");
}

TEST(TrainingLog, AKilledNodeLeavesItsRoundInterruptedForTheSameVehicle) { killMidRound("cf1"); }

TEST(TrainingLog, AKilledNodeLeavesItsRoundInterruptedOnTheSameHost) { killMidRound("cf2"); }

/// A round of 100 steps in the file; then another connection locks the file, the round's end
/// (200 steps, stopped) is posted and the log stops while the lock is held for lock_held_s.
/// Returns the round as the file has it afterwards ("steps ending") and the log's state.
std::pair<std::string, LogState> stopBehindALock(double lock_held_s, double stop_timeout_s) {
  const std::string path = freshDir() + "/lab.sqlite";
  LogOptions o = options(path);
  o.stop_timeout_s = stop_timeout_s;
  TrainingLog log(o, session());
  log.start();
  EXPECT_TRUE(log.post(round(1, 100), kWall, kWall + 1.0));
  EXPECT_TRUE(log.flush(10.0)) << log.status().message;
  sqlite3* other = nullptr;
  EXPECT_EQ(sqlite3_open(path.c_str(), &other), SQLITE_OK);
  EXPECT_EQ(sqlite3_exec(other, "BEGIN EXCLUSIVE", nullptr, nullptr, nullptr), SQLITE_OK);
  EXPECT_TRUE(log.post(round(1, 200, RoundEnd::kStopped), kWall, kWall + 2.0));
  std::thread release([other, lock_held_s] {
    std::this_thread::sleep_for(std::chrono::duration<double>(lock_held_s));
    sqlite3_exec(other, "COMMIT", nullptr, nullptr, nullptr);
  });
  log.stop();  // returns (the test would hang otherwise)
  const LogState state = log.state();
  release.join();
  sqlite3_close(other);
  return {scalar(path, "SELECT steps || ' ' || ending FROM rounds"), state};
}

// GIVEN another process holding the file locked when the log stops (a reader recovering the WAL,
// a last connection checkpointing, a second writer: under load for longer than one busy
// timeout), THEN the stop keeps trying within stop_timeout_s and the round ends in the file as
// it ended, not "in progress".
TEST(TrainingLog, AStopWaitsOutAnotherProcessLockWithinItsTimeout) {
  const auto [round_in_file, state] = stopBehindALock(0.5, 5.0);
  EXPECT_EQ(round_in_file, "200 stopped while armed");
  EXPECT_EQ(state, LogState::kOk);
}

// GIVEN a lock that outlasts stop_timeout_s, THEN the stop gives up (a node on its way out is
// not held forever) and the round is left "in progress", to be marked interrupted by the next
// log.
TEST(TrainingLog, AStopGivesUpAfterItsTimeout) {
  const auto [round_in_file, state] = stopBehindALock(2.0, 0.3);
  EXPECT_EQ(round_in_file, "100 in progress");
  EXPECT_EQ(state, LogState::kLocked);
}

// GIVEN many processes, each flying rounds into the same file and stopped cleanly at a random
// moment relative to its writer's cycle (the last checkpoint, the end and the exit close
// together or far apart), while another process keeps opening the file to read it (as the
// sqlite3 CLI or the report do), THEN every round that ended is in the file as it ended: none
// is left "in progress" by a clean stop.
TEST(TrainingLog, CleanStopsAtRandomMomentsLeaveNoRoundInProgress) {
  const std::string path = freshDir() + "/lab.sqlite";
  {  // The schema first, so the children race on rounds, not on its creation.
    TrainingLog log(options(path), session("setup"));
    log.start();
    ASSERT_TRUE(log.flush(10.0)) << log.status().message;
  }
  constexpr int kChildren = 24;
  constexpr int kRoundsEach = 3;
  std::vector<pid_t> children;
  for (int c = 0; c < kChildren; ++c) {
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      std::srand(static_cast<unsigned>(1000 + c));
      auto sleepUpToMs = [](int ms) {
        std::this_thread::sleep_for(std::chrono::microseconds(std::rand() % (1000 * ms + 1)));
      };
      sleepUpToMs(20 * c);  // overlapping lives
      {
        LogOptions o;  // as the node has them
        o.path = path;
        TrainingLog log(o, session("cf" + std::to_string(c)));
        log.start();
        for (std::uint32_t n = 1; n <= kRoundsEach; ++n) {
          const long checkpoints = std::rand() % 4;
          for (long k = 0; k <= checkpoints; ++k) {
            log.post(round(n, 10 * k), kWall + n, kWall + n + 0.1 * k);
            sleepUpToMs(60);
          }
          const RoundEnd end = n == kRoundsEach ? RoundEnd::kStopped : RoundEnd::kDisarmed;
          log.post(round(n, 10 * checkpoints + 5, end), kWall + n, kWall + n + 1.0);
          if (n < kRoundsEach) sleepUpToMs(60);
        }
        sleepUpToMs(120);  // the stop anywhere in the writer's cycle
      }
      _exit(0);
    }
    children.push_back(child);
  }
  // A reader opening the file again and again while they write and stop.
  int done = 0;
  while (done < kChildren) {
    scalar(path, "SELECT count(*) FROM rounds");
    for (pid_t& child : children) {
      int status = 0;
      if (child > 0 && waitpid(child, &status, WNOHANG) == child) {
        EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
        child = -1;
        ++done;
      }
    }
  }
  EXPECT_EQ(scalar(path, "PRAGMA integrity_check"), "ok");
  EXPECT_EQ(scalar(path, "SELECT count(*) FROM rounds"), std::to_string(kChildren * kRoundsEach));
  const Rows open_rounds =
      query(path, "SELECT vehicle, number, steps FROM round_view WHERE ending = 'in progress'");
  EXPECT_TRUE(open_rounds.empty()) << open_rounds.size() << " rounds left in progress, the first "
                                   << open_rounds[0][0] << " round " << open_rounds[0][1];
  EXPECT_EQ(scalar(path, "SELECT count(*) FROM rounds WHERE ending = 'stopped while armed'"),
            std::to_string(kChildren));
}

TEST(TrainingLog, AFileOfANewerVersionIsRefused) {
  const std::string path = freshDir() + "/lab.sqlite";
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "PRAGMA user_version = 99", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
  TrainingLog log(options(path), session());
  log.start();
  log.post(round(1, 0), kWall, kWall);
  ASSERT_TRUE(waitFor([&] { return log.state() == LogState::kError; }));
  EXPECT_NE(log.status().message.find("newer"), std::string::npos) << log.status().message;
  EXPECT_EQ(scalar(path, "PRAGMA user_version"), "99");
}

TEST(TrainingLog, NotADatabaseIsAnErrorNotACrash) {
  const std::string path = freshDir() + "/lab.sqlite";
  FILE* f = std::fopen(path.c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fputs("this is a spreadsheet, not a database; it is long enough to have a header....\n", f);
  std::fclose(f);
  TrainingLog log(options(path), session());
  log.start();
  EXPECT_TRUE(log.post(round(1, 0), kWall, kWall));
  ASSERT_TRUE(waitFor([&] { return log.state() == LogState::kError; }));
  EXPECT_GT(log.writeErrors(), 0);
  EXPECT_FALSE(log.status().message.empty());
}

TEST(TrainingLog, AMissingDirectoryIsAnError) {
  TrainingLog log(options(freshDir() + "/no/such/dir/lab.sqlite"), session());
  log.start();
  ASSERT_TRUE(waitFor([&] { return log.state() == LogState::kError; }));
  EXPECT_NE(log.status().message.find("cannot open"), std::string::npos);
}

// The migration mechanism on a made-up second version: a file at version 1 with rounds in it is
// brought to version 2 in place, keeping its rows; a step that fails leaves the file as it was.
TEST(Schema, MigratesInPlaceAndAtomically) {
  const std::string path = freshDir() + "/lab.sqlite";
  {
    TrainingLog log(options(path), session());
    log.start();
    ASSERT_TRUE(log.post(round(1, 10, RoundEnd::kDisarmed), kWall, kWall));
    ASSERT_TRUE(log.flush(10.0));
  }
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  std::string error;
  std::vector<Migration> migrations = trainingMigrations();
  migrations.push_back(
      {2, "ALTER TABLE rounds ADD COLUMN note TEXT; UPDATE rounds SET note = 'x';"});
  std::vector<Migration> broken = migrations;
  broken.push_back({3, "ALTER TABLE rounds ADD COLUMN other TEXT; SELECT * FROM no_such_table;"});
  EXPECT_EQ(migrateSchema(db, broken, &error), -1);
  EXPECT_NE(error.find("no_such_table"), std::string::npos) << error;
  sqlite3_close(db);
  EXPECT_EQ(scalar(path, "PRAGMA user_version"), "2");  // steps 1 and 2 went in, 3 did not
  EXPECT_EQ(scalar(path, "SELECT count(*) FROM pragma_table_info('rounds') WHERE name = 'other'"),
            "0");
  EXPECT_EQ(scalar(path, "SELECT note || steps FROM rounds"), "x10");
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  EXPECT_EQ(migrateSchema(db, migrations, &error), 2);
  // This code's own list cannot open it now: version 2 is newer.
  EXPECT_EQ(migrateSchema(db, trainingMigrations(), &error), -1);
  EXPECT_NE(error.find("newer"), std::string::npos);
  sqlite3_close(db);
}

}  // namespace
}  // namespace training
}  // namespace cbf_teleop
