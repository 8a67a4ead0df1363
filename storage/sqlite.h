// A thin RAII wrapper over the SQLite C API (after Chromium's sql::Database / sql::Statement):
// Database owns a sqlite3*, Statement a sqlite3_stmt*; failures come back as conelab::Status with
// SQLite's message and the SQL that failed. Not thread-safe: one Database per thread.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "core/common/status.h"

struct sqlite3;
struct sqlite3_stmt;

namespace conelab::storage {

class Statement;

class Database {
 public:
  // Opens (creating) the file with WAL, foreign keys and a busy timeout.
  // `vfs`: an SQLite VFS name (storage/fault_vfs.h in tests); empty = the default.
  static StatusOr<std::unique_ptr<Database>> Open(const std::string& path,
                                                  const std::string& vfs = "");
  // Opens an existing file for reading only (a dashboard reading the public views beside the
  // server's writer); query_only, so not even a PRAGMA writes.
  static StatusOr<std::unique_ptr<Database>> OpenReadOnly(const std::string& path);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  // Runs one or more statements without results.
  Status Execute(std::string_view sql);
  StatusOr<Statement> Prepare(std::string_view sql);
  int64_t LastInsertRowId() const;
  int Changes() const;
  sqlite3* handle() { return db_; }
  const std::string& path() const { return path_; }

 private:
  Database(sqlite3* db, std::string path) : db_(db), path_(std::move(path)) {}
  sqlite3* db_;
  std::string path_;
};

class Statement {
 public:
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&& other) noexcept;
  ~Statement();

  // Binds by 1-based index.
  Statement& Bind(int index, double value);
  Statement& Bind(int index, int64_t value);
  Statement& Bind(int index, int value) { return Bind(index, static_cast<int64_t>(value)); }
  Statement& Bind(int index, std::string_view text);
  Statement& BindBlob(int index, const void* data, size_t size);
  Statement& BindNull(int index);

  // Steps once: true with a row, false when done; errors as status.
  StatusOr<bool> Step();
  // Steps to completion (for INSERT/UPDATE/DELETE).
  Status Run();
  // Resets for reuse (bindings kept unless cleared).
  void Reset();

  double ColumnDouble(int index) const;
  int64_t ColumnInt(int index) const;
  std::string ColumnText(int index) const;
  std::string ColumnBlob(int index) const;
  bool ColumnIsNull(int index) const;
  // The result's shape: its column count and names, and whether a value is a number.
  int ColumnCount() const;
  std::string ColumnName(int index) const;
  bool ColumnIsNumber(int index) const;

 private:
  friend class Database;
  Statement(sqlite3_stmt* stmt, sqlite3* db) : stmt_(stmt), db_(db) {}
  Status Error(int rc) const;
  sqlite3_stmt* stmt_;
  sqlite3* db_;
  int bind_error_ = 0;
};

// BEGIN IMMEDIATE ... COMMIT; rolls back when destroyed uncommitted.
class Transaction {
 public:
  explicit Transaction(Database* db) : db_(db) {}
  ~Transaction();
  Status Begin();
  Status Commit();

 private:
  Database* db_;
  bool open_ = false;
};

}  // namespace conelab::storage
