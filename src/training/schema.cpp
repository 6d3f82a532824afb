// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/training/schema.h"

namespace cbf_teleop {
namespace training {
namespace {

constexpr char kVersion1[] = R"sql(
CREATE TABLE configurations (
  digest TEXT PRIMARY KEY,
  yaml   TEXT NOT NULL
);
CREATE TABLE sessions (
  id                       INTEGER PRIMARY KEY,
  started_at               TEXT NOT NULL,
  pilot                    TEXT NOT NULL,
  vehicle                  TEXT NOT NULL,
  scenario                 TEXT NOT NULL,
  config_digest            TEXT NOT NULL REFERENCES configurations(digest),
  source                   TEXT NOT NULL,
  host                     TEXT NOT NULL,
  pid                      INTEGER NOT NULL,
  override_threshold_mps2  REAL NOT NULL,
  airborne_above_arming_m  REAL NOT NULL,
  entry_margin_m           REAL NOT NULL
);
CREATE TABLE rounds (
  id                            INTEGER PRIMARY KEY,
  session_id                    INTEGER NOT NULL REFERENCES sessions(id),
  number                        INTEGER NOT NULL,
  started_at                    TEXT NOT NULL,
  updated_at                    TEXT NOT NULL,
  ended_at                      TEXT,
  ending                        TEXT NOT NULL,
  duration_s                    REAL NOT NULL,
  armed_s                       REAL NOT NULL,
  airborne_s                    REAL NOT NULL,
  steps                         INTEGER NOT NULL,
  rectified_steps               INTEGER NOT NULL,
  overridden_steps              INTEGER NOT NULL,
  override_share                REAL NOT NULL,
  mean_deviation_mps2           REAL NOT NULL,
  max_deviation_mps2            REAL NOT NULL,
  expertise_roll_rad2           REAL NOT NULL,
  expertise_pitch_rad2          REAL NOT NULL,
  expertise_thrust_n2           REAL NOT NULL,
  expertise_acceleration_m2ps4  REAL NOT NULL,
  expertise_duration_s          REAL NOT NULL,
  relaxed_steps                 INTEGER NOT NULL,
  failed_steps                  INTEGER NOT NULL,
  failsafes                     INTEGER NOT NULL,
  failsafes_pose_lost           INTEGER NOT NULL,
  failsafes_joystick_lost       INTEGER NOT NULL,
  failsafes_rectifier_failed    INTEGER NOT NULL,
  failsafes_link_lost           INTEGER NOT NULL,
  UNIQUE (session_id, number)
);
CREATE TABLE round_constraints (
  round_id             INTEGER NOT NULL REFERENCES rounds(id) ON DELETE CASCADE,
  idx                  INTEGER NOT NULL,
  name                 TEXT NOT NULL,
  unit                 TEXT NOT NULL,
  engaged              INTEGER NOT NULL,
  min_h                REAL,
  min_h_t_s            REAL,
  deepest_excursion    REAL NOT NULL,
  time_in_violation_s  REAL NOT NULL,
  PRIMARY KEY (round_id, idx)
);
CREATE INDEX rounds_by_start ON rounds(started_at);
CREATE INDEX sessions_by_pilot ON sessions(pilot);
CREATE VIEW round_view AS
  SELECT r.*, s.pilot, s.vehicle, s.scenario, s.config_digest, s.source,
         s.override_threshold_mps2
  FROM rounds r JOIN sessions s ON s.id = r.session_id;
)sql";

bool exec(sqlite3* db, const char* sql, std::string* error, int* code = nullptr) {
  char* message = nullptr;
  const int rc = sqlite3_exec(db, sql, nullptr, nullptr, &message);
  if (rc == SQLITE_OK) return true;
  *error = message != nullptr ? message : sqlite3_errmsg(db);
  if (code != nullptr) *code = rc;
  sqlite3_free(message);
  return false;
}

int userVersion(sqlite3* db, std::string* error) {
  sqlite3_stmt* stmt = nullptr;
  if (sqlite3_prepare_v2(db, "PRAGMA user_version", -1, &stmt, nullptr) != SQLITE_OK) {
    *error = sqlite3_errmsg(db);
    return -1;
  }
  int version = -1;
  if (sqlite3_step(stmt) == SQLITE_ROW) {
    version = sqlite3_column_int(stmt, 0);
  } else {
    *error = sqlite3_errmsg(db);
  }
  sqlite3_finalize(stmt);
  return version;
}

}  // namespace

const std::vector<Migration>& trainingMigrations() {
  static const std::vector<Migration> migrations = {{1, kVersion1}};
  return migrations;
}

int migrateSchema(sqlite3* db, const std::vector<Migration>& migrations, std::string* error,
                  int* code) {
  int ignored_code = SQLITE_OK;
  if (code == nullptr) code = &ignored_code;
  *code = SQLITE_ERROR;
  // The check and each step under one write lock (BEGIN IMMEDIATE), so two processes opening a
  // new file at once do not both create the tables.
  const int target = migrations.empty() ? 0 : migrations.back().version;
  int version = -1;
  for (const Migration& m : migrations) {
    if (!exec(db, "BEGIN IMMEDIATE", error, code)) return -1;
    version = userVersion(db, error);
    if (version < 0) {
      exec(db, "ROLLBACK", error);
      return -1;
    }
    if (version > target) {
      exec(db, "ROLLBACK", error);
      *error = "schema version " + std::to_string(version) + " is newer than this code's " +
               std::to_string(target) + " (written by a newer cbf_teleop)";
      return -1;
    }
    if (version >= m.version) {
      exec(db, "COMMIT", error);
      continue;
    }
    if (version != m.version - 1) {
      exec(db, "ROLLBACK", error);
      *error = "no migration from schema version " + std::to_string(version) + " to " +
               std::to_string(m.version);
      return -1;
    }
    const std::string set_version = "PRAGMA user_version = " + std::to_string(m.version);
    if (!exec(db, m.sql, error, code) || !exec(db, set_version.c_str(), error, code) ||
        !exec(db, "COMMIT", error, code)) {
      const std::string failed =
          "migration to schema version " + std::to_string(m.version) + ": " + *error;
      std::string ignored;
      exec(db, "ROLLBACK", &ignored);
      *error = failed;
      return -1;
    }
    version = m.version;
  }
  if (migrations.empty()) version = userVersion(db, error);
  return version;
}

}  // namespace training
}  // namespace cbf_teleop
