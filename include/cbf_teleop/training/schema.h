// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <sqlite3.h>

#include <string>
#include <vector>

// The training log's schema and how a file is brought to it (training_log.h describes the
// tables).

namespace cbf_teleop {
namespace training {

/// The schema this code writes (PRAGMA user_version).
constexpr int kTrainingSchemaVersion = 1;

/// One schema step: the SQL that takes a file from version `version` − 1 to `version`.
struct Migration {
  int version = 0;
  const char* sql = "";
};

/// This code's migrations, in order; the last one's version is kTrainingSchemaVersion.
const std::vector<Migration>& trainingMigrations();

/// Brings the file open on `db` to the last of `migrations` (versions 1, 2, ... in order), each
/// step in its own transaction with the version it reaches: a file is never left between two
/// versions. A file at a higher version than the last (written by newer code) is refused. Returns
/// the version the file is at, or −1 with *error set (and *code, if given, to the SQLite result
/// code of the failure: SQLITE_FULL for a full disk, SQLITE_BUSY for a lock).
int migrateSchema(sqlite3* db, const std::vector<Migration>& migrations, std::string* error,
                  int* code = nullptr);

}  // namespace training
}  // namespace cbf_teleop
