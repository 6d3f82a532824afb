// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/training/training_log.h"

#include <signal.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <ctime>
#include <map>
#include <utility>

#include "cbf_teleop/core/barrier.h"
#include "cbf_teleop/training/schema.h"

namespace cbf_teleop {
namespace training {
namespace {

/// Rounds kept for writing while the file cannot be written; the oldest go beyond this.
constexpr std::size_t kMaxWaitingRounds = 1000;
/// How often the writer looks at the queue [ms].
constexpr int kPollPeriodMs = 50;

double steadyS() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// "2026-05-01T14:03:07.250Z" for seconds since 1970 (UTC).
std::string isoUtc(double s) {
  if (!std::isfinite(s)) s = 0.0;
  double whole = std::floor(s);
  long ms = std::lround((s - whole) * 1000.0);
  if (ms == 1000) {
    whole += 1.0;
    ms = 0;
  }
  const std::time_t t = static_cast<std::time_t>(whole);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char text[64];
  std::snprintf(text, sizeof(text), "%04d-%02d-%02dT%02d:%02d:%02d.%03ldZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, ms);
  return text;
}

std::string hostName() {
  char name[256] = {0};
  if (gethostname(name, sizeof(name) - 1) != 0) return "unknown";
  return name;
}

bool processAlive(long pid) {
  if (pid <= 0) return false;
  return kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

LogState stateOf(int sqlite_code) {
  switch (sqlite_code & 0xff) {
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      return LogState::kLocked;
    case SQLITE_FULL:
      return LogState::kFull;
    default:
      return LogState::kError;
  }
}

/// A prepared statement, finalised when it goes.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK) stmt_ = nullptr;
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  bool ok() const { return stmt_ != nullptr; }
  Statement& text(int i, const std::string& v) {
    sqlite3_bind_text(stmt_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Statement& real(int i, double v) {
    if (std::isfinite(v)) {
      sqlite3_bind_double(stmt_, i, v);
    } else {
      sqlite3_bind_null(stmt_, i);
    }
    return *this;
  }
  Statement& integer(int i, long long v) {
    sqlite3_bind_int64(stmt_, i, v);
    return *this;
  }
  Statement& null(int i) {
    sqlite3_bind_null(stmt_, i);
    return *this;
  }
  /// Steps once: SQLITE_ROW, SQLITE_DONE or the error code.
  int step() { return stmt_ != nullptr ? sqlite3_step(stmt_) : sqlite3_errcode(db_); }
  long long column(int i) const { return sqlite3_column_int64(stmt_, i); }
  std::string columnText(int i) const {
    const unsigned char* t = sqlite3_column_text(stmt_, i);
    return t != nullptr ? reinterpret_cast<const char*>(t) : "";
  }
  void reset() {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
  }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

constexpr char kUpsertRound[] = R"sql(
INSERT INTO rounds (session_id, number, started_at, updated_at, ended_at, ending, duration_s,
  armed_s, airborne_s, steps, rectified_steps, overridden_steps, override_share,
  mean_deviation_mps2, max_deviation_mps2, expertise_roll_rad2, expertise_pitch_rad2,
  expertise_thrust_n2, expertise_acceleration_m2ps4, expertise_duration_s, relaxed_steps,
  failed_steps, failsafes, failsafes_pose_lost, failsafes_joystick_lost,
  failsafes_rectifier_failed, failsafes_link_lost)
VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, ?19,
  ?20, ?21, ?22, ?23, ?24, ?25, ?26, ?27)
ON CONFLICT (session_id, number) DO UPDATE SET
  updated_at = excluded.updated_at, ended_at = excluded.ended_at, ending = excluded.ending,
  duration_s = excluded.duration_s, armed_s = excluded.armed_s,
  airborne_s = excluded.airborne_s, steps = excluded.steps,
  rectified_steps = excluded.rectified_steps, overridden_steps = excluded.overridden_steps,
  override_share = excluded.override_share,
  mean_deviation_mps2 = excluded.mean_deviation_mps2,
  max_deviation_mps2 = excluded.max_deviation_mps2,
  expertise_roll_rad2 = excluded.expertise_roll_rad2,
  expertise_pitch_rad2 = excluded.expertise_pitch_rad2,
  expertise_thrust_n2 = excluded.expertise_thrust_n2,
  expertise_acceleration_m2ps4 = excluded.expertise_acceleration_m2ps4,
  expertise_duration_s = excluded.expertise_duration_s,
  relaxed_steps = excluded.relaxed_steps, failed_steps = excluded.failed_steps,
  failsafes = excluded.failsafes, failsafes_pose_lost = excluded.failsafes_pose_lost,
  failsafes_joystick_lost = excluded.failsafes_joystick_lost,
  failsafes_rectifier_failed = excluded.failsafes_rectifier_failed,
  failsafes_link_lost = excluded.failsafes_link_lost
RETURNING id
)sql";

constexpr char kUpsertConstraint[] = R"sql(
INSERT INTO round_constraints (round_id, idx, name, unit, engaged, min_h, min_h_t_s,
  deepest_excursion, time_in_violation_s)
VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)
ON CONFLICT (round_id, idx) DO UPDATE SET
  engaged = excluded.engaged, min_h = excluded.min_h, min_h_t_s = excluded.min_h_t_s,
  deepest_excursion = excluded.deepest_excursion,
  time_in_violation_s = excluded.time_in_violation_s
)sql";

}  // namespace

void describeConstraints(const std::vector<NamedBarrier>& barriers, SessionInfo* info) {
  info->constraint_names.clear();
  info->constraint_units.clear();
  for (const NamedBarrier& b : barriers) {
    info->constraint_names.push_back(b.name);
    info->constraint_units.push_back(b.barrier.shape == BarrierShape::kHorizontalSpeed ? "m/s"
                                                                                       : "m");
  }
}

std::vector<std::string> LogOptions::validate() const {
  std::vector<std::string> e;
  if (path.empty()) e.emplace_back("database: must not be empty");
  if (!(queue_capacity >= 2 && queue_capacity <= 4096)) {
    e.emplace_back("queue_capacity: must be in [2, 4096]");
  }
  if (!(busy_timeout_s >= 0.0 && busy_timeout_s <= 10.0)) {
    e.emplace_back("busy_timeout_s: must be in [0, 10]");
  }
  if (!(retry_period_s > 0.0 && retry_period_s <= 60.0)) {
    e.emplace_back("retry_period_s: must be in (0, 60]");
  }
  if (!(stop_timeout_s >= 0.0 && stop_timeout_s <= 30.0)) {
    e.emplace_back("stop_timeout_s: must be in [0, 30]");
  }
  if (max_page_count < 0) e.emplace_back("max_page_count: must be >= 0");
  return e;
}

const char* toString(LogState state) {
  switch (state) {
    case LogState::kOff:
      return "off";
    case LogState::kStarting:
      return "starting";
    case LogState::kOk:
      return "ok";
    case LogState::kLocked:
      return "database locked";
    case LogState::kFull:
      return "disk full";
    case LogState::kError:
      return "error";
    case LogState::kQueueFull:
      return "queue full";
  }
  return "unknown";
}

/// The writer's side: the connection and the rounds not yet in the file. Used on the writer's
/// thread only.
struct TrainingLog::Writer {
  struct Waiting {
    Update update;
    bool dirty = false;  ///< Has an update the file lacks.
  };

  const LogOptions& options;
  const SessionInfo& info;
  sqlite3* db = nullptr;
  long long session_id = -1;
  std::map<std::uint32_t, Waiting> waiting;  ///< By round number.
  LogState state = LogState::kStarting;
  std::string message;
  long errors = 0;
  long rounds_written = 0;
  long interrupted = 0;
  long evicted = 0;

  Writer(const LogOptions& o, const SessionInfo& i) : options(o), info(i) {}
  ~Writer() { close(); }

  void close() {
    if (db != nullptr) sqlite3_close_v2(db);
    db = nullptr;
  }

  /// Records a failure with the connection's current error (call before anything else runs on
  /// it: a later call resets it).
  void fail(const std::string& what) {
    if (db == nullptr) {
      failWith(what, SQLITE_CANTOPEN, "");
    } else {
      failWith(what, sqlite3_extended_errcode(db), sqlite3_errmsg(db));
    }
  }
  void failWith(const std::string& what, int code, const std::string& detail) {
    state = stateOf(code);
    message = options.path + ": " + what + (detail.empty() ? "" : ": " + detail);
    ++errors;
  }

  bool exec(const char* sql) {
    return sqlite3_exec(db, sql, nullptr, nullptr, nullptr) == SQLITE_OK;
  }

  void take(const Update& u) {
    Waiting& w = waiting[u.stats.round];
    w.update = u;
    w.dirty = true;
    if (waiting.size() > kMaxWaitingRounds) {
      waiting.erase(waiting.begin());
      ++evicted;
    }
  }

  /// Opens the file, brings the schema up to date, records the session and marks rounds of
  /// processes that are gone as interrupted. False (state, message) on any failure.
  bool open() {
    if (sqlite3_open_v2(options.path.c_str(), &db,
                        SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX,
                        nullptr) != SQLITE_OK) {
      fail("cannot open");
      close();
      return false;
    }
    sqlite3_busy_timeout(db, static_cast<int>(options.busy_timeout_s * 1000.0));
    sqlite3_extended_result_codes(db, 1);
    if (!exec("PRAGMA journal_mode = WAL") || !exec("PRAGMA synchronous = NORMAL") ||
        !exec("PRAGMA foreign_keys = ON")) {
      fail("cannot set WAL mode");
      close();
      return false;
    }
    if (options.max_page_count > 0) {
      exec(("PRAGMA max_page_count = " + std::to_string(options.max_page_count)).c_str());
    }
    std::string error;
    int code = SQLITE_OK;
    if (migrateSchema(db, trainingMigrations(), &error, &code) < 0) {
      failWith("schema", code, error);
      close();
      return false;
    }
    if (!recordSession() || !markInterrupted()) {
      close();
      return false;
    }
    state = LogState::kOk;
    message.clear();
    return true;
  }

  bool recordSession() {
    if (session_id >= 0) return true;
    if (!exec("BEGIN IMMEDIATE")) {
      fail("cannot record the session");
      return false;
    }
    Statement config(db, "INSERT OR IGNORE INTO configurations (digest, yaml) VALUES (?1, ?2)");
    config.text(1, info.config_digest).text(2, info.config_yaml);
    Statement session(db,
                      "INSERT INTO sessions (started_at, pilot, vehicle, scenario, config_digest, "
                      "source, host, pid, override_threshold_mps2, airborne_above_arming_m, "
                      "entry_margin_m) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)");
    const double now_s =
        std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    session.text(1, isoUtc(now_s))
        .text(2, info.pilot)
        .text(3, info.vehicle)
        .text(4, info.scenario)
        .text(5, info.config_digest)
        .text(6, info.source)
        .text(7, hostName())
        .integer(8, getpid())
        .real(9, info.round.override_threshold_mps2)
        .real(10, info.round.airborne_above_arming_m)
        .real(11, info.round.entry_margin_m);
    if (config.step() != SQLITE_DONE || session.step() != SQLITE_DONE) {
      fail("cannot record the session");
      exec("ROLLBACK");
      return false;
    }
    const long long id = sqlite3_last_insert_rowid(db);
    if (!exec("COMMIT")) {
      fail("cannot record the session");
      exec("ROLLBACK");
      return false;
    }
    session_id = id;
    return true;
  }

  bool markInterrupted() {
    Statement open_sessions(db,
                            "SELECT DISTINCT s.id, s.vehicle, s.host, s.pid FROM rounds r "
                            "JOIN sessions s ON s.id = r.session_id "
                            "WHERE r.ending = 'in progress' AND s.id != ?1");
    open_sessions.integer(1, session_id);
    const std::string host = hostName();
    std::vector<long long> gone;
    int rc;
    while ((rc = open_sessions.step()) == SQLITE_ROW) {
      const bool same_vehicle =
          !info.vehicle.empty() && open_sessions.columnText(1) == info.vehicle;
      const bool dead_here =
          open_sessions.columnText(2) == host && !processAlive(open_sessions.column(3));
      if (same_vehicle || dead_here) gone.push_back(open_sessions.column(0));
    }
    if (rc != SQLITE_DONE) {
      fail("cannot look for interrupted rounds");
      return false;
    }
    if (gone.empty()) return true;
    if (!exec("BEGIN IMMEDIATE")) {
      fail("cannot mark interrupted rounds");
      return false;
    }
    Statement mark(db,
                   "UPDATE rounds SET ending = ?1, ended_at = updated_at "
                   "WHERE session_id = ?2 AND ending = 'in progress'");
    long marked = 0;
    for (long long id : gone) {
      mark.text(1, toString(RoundEnd::kInterrupted)).integer(2, id);
      if (mark.step() != SQLITE_DONE) {
        fail("cannot mark interrupted rounds");
        exec("ROLLBACK");
        return false;
      }
      marked += sqlite3_changes(db);
      mark.reset();
    }
    if (!exec("COMMIT")) {
      fail("cannot mark interrupted rounds");
      exec("ROLLBACK");
      return false;
    }
    interrupted += marked;
    return true;
  }

  /// One round's latest update in one transaction.
  bool write(const Update& u) {
    const RoundStats& s = u.stats;
    if (!exec("BEGIN IMMEDIATE")) {
      fail("cannot write round " + std::to_string(s.round));
      return false;
    }
    const bool ended = s.end != RoundEnd::kInProgress;
    Statement round(db, kUpsertRound);
    round.integer(1, session_id)
        .integer(2, s.round)
        .text(3, isoUtc(u.wall_start_s))
        .text(4, isoUtc(u.wall_now_s));
    if (ended) {
      round.text(5, isoUtc(u.wall_now_s));
    } else {
      round.null(5);
    }
    const int fs = s.totalFailsafes();
    round.text(6, toString(s.end))
        .real(7, s.durationS())
        .real(8, s.armed_s)
        .real(9, s.airborne_s)
        .integer(10, s.steps)
        .integer(11, s.rectified_steps)
        .integer(12, s.overridden_steps)
        .real(13, s.overriddenShare())
        .real(14, s.meanDeviationMps2())
        .real(15, s.max_deviation_mps2)
        .real(16, s.expertise.roll_rad2)
        .real(17, s.expertise.pitch_rad2)
        .real(18, s.expertise.thrust_n2)
        .real(19, s.expertise.acceleration_m2ps4)
        .real(20, s.expertise.duration_s)
        .integer(21, s.relaxed_steps)
        .integer(22, s.failed_steps)
        .integer(23, fs)
        .integer(24, s.failsafes[static_cast<int>(FailsafeCause::kPoseLost)])
        .integer(25, s.failsafes[static_cast<int>(FailsafeCause::kJoystickLost)])
        .integer(26, s.failsafes[static_cast<int>(FailsafeCause::kRectifierFailed)])
        .integer(27, s.failsafes[static_cast<int>(FailsafeCause::kLinkLost)]);
    int code = SQLITE_OK;
    std::string detail;
    auto check = [&](bool ok) {
      if (!ok && code == SQLITE_OK) {
        code = sqlite3_extended_errcode(db);
        detail = sqlite3_errmsg(db);
      }
      return ok;
    };
    bool ok = check(round.step() == SQLITE_ROW);
    const long long round_id = ok ? round.column(0) : -1;
    ok = ok && check(round.step() == SQLITE_DONE);
    Statement constraint(db, kUpsertConstraint);
    ok = ok && check(constraint.ok());
    const int n = std::min<int>(s.num_constraints, static_cast<int>(info.constraint_names.size()));
    for (int i = 0; ok && i < n; ++i) {
      const ConstraintRound& c = s.constraints[i];
      constraint.integer(1, round_id)
          .integer(2, i)
          .text(3, info.constraint_names[i])
          .text(4, info.constraint_units[i])
          .integer(5, c.engaged ? 1 : 0);
      // No closest approach yet (+∞) is NULL.
      constraint.real(6, c.min_h).real(7, std::isfinite(c.min_h) ? c.min_h_t_s : NAN);
      constraint.real(8, c.deepestExcursion()).real(9, c.time_in_violation_s);
      ok = check(constraint.step() == SQLITE_DONE);
      constraint.reset();
    }
    if (ok) ok = check(exec("COMMIT"));
    if (!ok) {
      failWith("cannot write round " + std::to_string(s.round), code, detail);
      exec("ROLLBACK");
      return false;
    }
    return true;
  }

  /// Writes every dirty round, oldest first; stops at the first failure. Rounds that ended and
  /// are in the file are forgotten.
  bool writeWaiting() {
    for (auto it = waiting.begin(); it != waiting.end();) {
      if (it->second.dirty) {
        if (!write(it->second.update)) return false;
        it->second.dirty = false;
        if (it->second.update.stats.end != RoundEnd::kInProgress) ++rounds_written;
      }
      if (it->second.update.stats.end != RoundEnd::kInProgress) {
        it = waiting.erase(it);
      } else {
        ++it;
      }
    }
    state = LogState::kOk;
    message.clear();
    return true;
  }

  long dirtyRounds() const {
    long n = 0;
    for (const auto& w : waiting) n += w.second.dirty ? 1 : 0;
    return n;
  }
};

TrainingLog::TrainingLog(const LogOptions& options, const SessionInfo& info)
    : options_(options),
      info_(info),
      queue_(static_cast<std::size_t>(options.queue_capacity)),
      writer_(std::make_unique<Writer>(options_, info_)) {}

TrainingLog::~TrainingLog() { stop(); }

void TrainingLog::start() {
  if (started_.exchange(true)) return;
  thread_ = std::thread(&TrainingLog::run, this);
}

void TrainingLog::stop() {
  stop_.store(true);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    wake_.notify_all();
  }
  if (thread_.joinable()) thread_.join();
}

bool TrainingLog::post(const RoundStats& stats, double wall_start_s, double wall_now_s) {
  Update u;
  u.stats = stats;
  u.wall_start_s = wall_start_s;
  u.wall_now_s = wall_now_s;
  if (!queue_.push(u)) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    last_post_failed_.store(true, std::memory_order_relaxed);
    return false;
  }
  last_post_failed_.store(false, std::memory_order_relaxed);
  posted_.fetch_add(1, std::memory_order_release);
  return true;
}

LogState TrainingLog::state() const {
  if (last_post_failed_.load(std::memory_order_relaxed)) return LogState::kQueueFull;
  return static_cast<LogState>(writer_state_.load(std::memory_order_relaxed));
}

LogStatus TrainingLog::status() const {
  LogStatus s;
  s.state = state();
  s.updates_posted = posted_.load();
  s.dropped = dropped_.load();
  s.write_errors = write_errors_.load();
  s.rounds_written = rounds_written_.load();
  s.rounds_waiting = rounds_waiting_.load();
  s.interrupted_marked = interrupted_marked_.load();
  std::lock_guard<std::mutex> lock(mutex_);
  s.message = message_;
  return s;
}

bool TrainingLog::flush(double timeout_s) {
  const double end = steadyS() + timeout_s;
  for (;;) {
    const bool taken = drained_.load(std::memory_order_acquire) == posted_.load();
    if (taken && rounds_waiting_.load() == 0 &&
        writer_state_.load() == static_cast<std::uint8_t>(LogState::kOk)) {
      return true;
    }
    if (steadyS() >= end) return false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      wake_.notify_all();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

void TrainingLog::run() {
  Writer& w = *writer_;
  double next_try_s = 0.0;
  double give_up_s = 0.0;  ///< Once stopping: the last moment to try.
  for (;;) {
    const bool stopping = stop_.load();
    Update u;
    long taken = 0;
    while (queue_.pop(&u)) {
      w.take(u);
      ++taken;
    }
    const double now = steadyS();
    if (stopping && give_up_s == 0.0) give_up_s = now + options_.stop_timeout_s;
    if (stopping || now >= next_try_s) {
      const long errors_before = w.errors;
      if (w.db == nullptr) w.open();
      if (w.db != nullptr) {
        if (!w.writeWaiting() && (w.state == LogState::kError)) {
          // A connection in a bad state is reopened on the next try.
          w.close();
        }
      }
      if (w.errors != errors_before) next_try_s = now + options_.retry_period_s;
    }
    write_errors_.store(w.errors);
    rounds_written_.store(w.rounds_written);
    rounds_waiting_.store(w.dirtyRounds());
    interrupted_marked_.store(w.interrupted);
    if (w.evicted > 0) {
      dropped_.fetch_add(w.evicted);
      w.evicted = 0;
    }
    writer_state_.store(static_cast<std::uint8_t>(w.state));
    {
      std::lock_guard<std::mutex> lock(mutex_);
      message_ = w.message;
    }
    drained_.fetch_add(taken, std::memory_order_release);
    if (stopping) {
      // What is not written (the round's end, behind another process' lock) is tried again
      // until it is in the file or the stop's time is up.
      if (w.dirtyRounds() == 0 || steadyS() >= give_up_s) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(kPollPeriodMs));
      continue;
    }
    std::unique_lock<std::mutex> lock(mutex_);
    wake_.wait_for(lock, std::chrono::milliseconds(kPollPeriodMs), [this] { return stop_.load(); });
  }
  w.close();
}

}  // namespace training
}  // namespace cbf_teleop
