// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "cbf_teleop/analysis/training_round.h"
#include "cbf_teleop/training/spsc_queue.h"

// The training log: every practice round in a SQLite database (one file per lab), written on a
// thread of its own so that the control loop only enqueues. ROS-free (std + SQLite).
//
// The file (schema version kTrainingSchemaVersion of schema.h in PRAGMA user_version; older
// files are migrated in place, newer ones refused):
//   configurations(digest, yaml)                  the parameter tree of each configuration flown
//   sessions(id, started_at, pilot, vehicle, scenario, config_digest, source, host, pid,
//            override_threshold_mps2, airborne_above_arming_m, entry_margin_m)
//                                                  one per log opened (a node's run)
//   rounds(id, session_id, number, started_at, updated_at, ended_at, ending, duration_s,
//          armed_s, airborne_s, steps, rectified_steps, overridden_steps, override_share,
//          mean_deviation_mps2, max_deviation_mps2, expertise_*, relaxed_steps, failed_steps,
//          failsafes, failsafes_pose_lost, failsafes_joystick_lost, failsafes_rectifier_failed,
//          failsafes_link_lost)                  one per arming
//   round_constraints(round_id, idx, name, unit, engaged, min_h, min_h_t_s, deepest_excursion,
//                     time_in_violation_s)        closest approach per constraint and round
//   round_view                                    rounds joined with their session
// Times are ISO 8601 UTC text ("2026-05-01T14:03:07.250Z"); ending is toString(RoundEnd).

namespace cbf_teleop {
namespace training {

/// Who flew what, with what: the same for every round of one log.
struct SessionInfo {
  std::string pilot = "unknown";
  std::string vehicle;
  std::string scenario;
  std::string config_digest;  ///< configDigest() of the parameter tree, hex.
  std::string config_yaml;    ///< The parameter tree itself (stored once per digest).
  std::string source;         ///< "live", "replay <bag>", "simulation", ...
  std::vector<std::string> constraint_names;  ///< In RoundStats::constraints' order.
  std::vector<std::string> constraint_units;  ///< "m" or "m/s", the same order.
  RoundParams round;                          ///< How the rounds are scored.
};

/// SessionInfo::constraint_names and constraint_units from the rectifier's barriers.
void describeConstraints(const std::vector<NamedBarrier>& barriers, SessionInfo* info);

/// Where the log is and how it behaves.
struct LogOptions {
  std::string path;  ///< The database file (created with its tables if missing).
  /// Rounds the control loop can hand over before the writer takes them, in [2, 4096].
  int queue_capacity = 64;
  /// How long one write waits for another process' lock before it counts as locked [s], in
  /// [0, 10]. It runs on the writer's thread; the control loop never waits for it.
  double busy_timeout_s = 0.2;
  /// A failed open or write is tried again this often [s], in (0, 60].
  double retry_period_s = 1.0;
  /// On stop, what is not yet in the file (the round's end) is tried again for at most this
  /// long [s], in [0, 30]: a lock another process holds for a moment (a reader recovering the
  /// WAL, a checkpoint, another writer) must not leave the round "in progress".
  double stop_timeout_s = 2.0;
  /// Most database pages the writer may use (PRAGMA max_page_count), 0 = no limit: caps the
  /// file (and lets a test fill the "disk").
  long max_page_count = 0;

  /// Every violated rule as "key: rule" (empty when valid).
  std::vector<std::string> validate() const;
};

/// What the log is doing, for ~status and diagnostics.
enum class LogState : std::uint8_t {
  kOff = 0,    ///< No log configured.
  kStarting,   ///< The writer has not opened the database yet.
  kOk,         ///< Open; every round handed over so far is written.
  kLocked,     ///< Another process holds the database locked; writes are retried.
  kFull,       ///< The disk (or max_page_count) is full; writes are retried.
  kError,      ///< Cannot open or write (see LogStatus::message); retried.
  kQueueFull,  ///< The writer fell behind and updates were dropped (LogStatus::dropped).
};
/// "off", "starting", "ok", "database locked", "disk full", "error", "queue full".
const char* toString(LogState state);
/// True for kOff, kStarting and kOk: nothing is lost or waiting.
inline bool logHealthy(LogState state) {
  return state == LogState::kOff || state == LogState::kStarting || state == LogState::kOk;
}

/// A snapshot of the log for people (diagnostics); takes a lock, so not for the control loop.
struct LogStatus {
  LogState state = LogState::kOff;
  long updates_posted = 0;      ///< Round updates the control loop handed over.
  long dropped = 0;             ///< Updates dropped because the queue was full.
  long write_errors = 0;        ///< Failed opens and writes (each retry counts).
  long rounds_written = 0;      ///< Rounds whose last update is in the file.
  long rounds_waiting = 0;      ///< Rounds with updates not yet in the file.
  long interrupted_marked = 0;  ///< Rounds of dead processes marked interrupted at open.
  std::string message;          ///< The last error, or "".
};

/// The training log. post() is for the control loop: lock-free, no allocation, never waits. All
/// database work (open, migrate, write, retry) is on the writer's thread, which keeps the latest
/// update of every round until it is in the file, so a locked or full database delays the log
/// without losing rounds or touching the loop. Each update is one small transaction (WAL,
/// synchronous=NORMAL): a process killed mid-round leaves the file consistent with that round as
/// of its last update, marked "in progress"; the next log opened for the same vehicle, or on the
/// same host after that process is gone, marks it interrupted.
class TrainingLog {
 public:
  /// Preconditions: options.validate() and info.round.validate() are empty. start() begins
  /// writing; until then updates wait in the queue.
  TrainingLog(const LogOptions& options, const SessionInfo& info);
  /// Stops the writer after it has written what it has, trying for at most about
  /// options.stop_timeout_s (what is still not written then stays as it is in the file).
  ~TrainingLog();
  TrainingLog(const TrainingLog&) = delete;
  TrainingLog& operator=(const TrainingLog&) = delete;

  /// Starts the writer's thread.
  void start();
  /// Stops it as the destructor does (idempotent).
  void stop();

  /// Hands a round's state over: `stats` as of now, the wall-clock time [s since 1970, UTC] at
  /// which it started and now. Lock-free; false (and counted) when the queue is full.
  bool post(const RoundStats& stats, double wall_start_s, double wall_now_s);

  /// The state, lock-free (for the control loop's status message).
  LogState state() const;
  long dropped() const { return dropped_.load(std::memory_order_relaxed); }
  long writeErrors() const { return write_errors_.load(std::memory_order_relaxed); }
  /// Everything, with the last error text (takes a lock).
  LogStatus status() const;

  /// Blocks (the caller's thread, not the loop's) until every update posted so far is in the
  /// file or the writer reports an error, or timeout_s passes. True when all is written.
  bool flush(double timeout_s);

  const SessionInfo& info() const { return info_; }

 private:
  struct Update {
    RoundStats stats;
    double wall_start_s = 0.0;
    double wall_now_s = 0.0;
  };
  struct Writer;

  void run();

  LogOptions options_;
  SessionInfo info_;
  SpscQueue<Update> queue_;
  std::unique_ptr<Writer> writer_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> started_{false};
  std::atomic<std::uint8_t> writer_state_{static_cast<std::uint8_t>(LogState::kStarting)};
  std::atomic<long> posted_{0};
  std::atomic<long> dropped_{0};
  std::atomic<bool> last_post_failed_{false};  ///< The latest post() found the queue full.
  std::atomic<long> write_errors_{0};
  std::atomic<long> drained_{0};  ///< Updates the writer has taken from the queue.
  std::atomic<long> rounds_written_{0};
  std::atomic<long> rounds_waiting_{0};
  std::atomic<long> interrupted_marked_{0};
  mutable std::mutex mutex_;  ///< Guards message_ and the wake-up.
  std::condition_variable wake_;
  std::string message_;
};

}  // namespace training
}  // namespace cbf_teleop
