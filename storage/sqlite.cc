#include "storage/sqlite.h"

#include <sqlite3.h>

#include <utility>

namespace conelab::storage {
namespace {

Status SqliteError(sqlite3* db, int rc, std::string_view what) {
  const StatusCode code = (rc == SQLITE_FULL)                          ? StatusCode::kResourceExhausted
                          : (rc == SQLITE_IOERR || rc == SQLITE_BUSY || rc == SQLITE_LOCKED)
                              ? StatusCode::kUnavailable
                          : (rc == SQLITE_CONSTRAINT)                  ? StatusCode::kAlreadyExists
                          : (rc == SQLITE_CORRUPT)                     ? StatusCode::kDataLoss
                                                                       : StatusCode::kInternal;
  return Status(code, "sqlite: " + std::string(db ? sqlite3_errmsg(db) : sqlite3_errstr(rc)) +
                          " (" + std::string(what.substr(0, 120)) + ")");
}

}  // namespace

StatusOr<std::unique_ptr<Database>> Database::Open(const std::string& path, const std::string& vfs) {
  sqlite3* db = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &db,
                                 SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX,
                                 vfs.empty() ? nullptr : vfs.c_str());
  if (rc != SQLITE_OK) {
    Status s = SqliteError(db, rc, "open " + path);
    sqlite3_close(db);
    return s;
  }
  std::unique_ptr<Database> out(new Database(db, path));
  sqlite3_busy_timeout(db, 5000);
  CONELAB_RETURN_IF_ERROR(out->Execute(
      "PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL; PRAGMA foreign_keys=ON;"));
  return out;
}

StatusOr<std::unique_ptr<Database>> Database::OpenReadOnly(const std::string& path) {
  sqlite3* db = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY | SQLITE_OPEN_NOMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    Status s = SqliteError(db, rc, "open " + path + " read-only");
    sqlite3_close(db);
    return s;
  }
  std::unique_ptr<Database> out(new Database(db, path));
  sqlite3_busy_timeout(db, 5000);
  CONELAB_RETURN_IF_ERROR(out->Execute("PRAGMA query_only=ON;"));
  return out;
}

// close_v2: a statement still alive (destroyed after its database) defers the close to its own
// finalization instead of leaving the connection open for good.
Database::~Database() { sqlite3_close_v2(db_); }

Status Database::Execute(std::string_view sql) {
  char* error = nullptr;
  const std::string text(sql);
  const int rc = sqlite3_exec(db_, text.c_str(), nullptr, nullptr, &error);
  if (rc == SQLITE_OK) return Status::Ok();
  sqlite3_free(error);
  return SqliteError(db_, rc, sql);
}

StatusOr<Statement> Database::Prepare(std::string_view sql) {
  sqlite3_stmt* stmt = nullptr;
  const int rc = sqlite3_prepare_v2(db_, sql.data(), static_cast<int>(sql.size()), &stmt, nullptr);
  if (rc != SQLITE_OK) return SqliteError(db_, rc, sql);
  return Statement(stmt, db_);
}

int64_t Database::LastInsertRowId() const { return sqlite3_last_insert_rowid(db_); }
int Database::Changes() const { return sqlite3_changes(db_); }

Statement::Statement(Statement&& other) noexcept
    : stmt_(std::exchange(other.stmt_, nullptr)), db_(other.db_), bind_error_(other.bind_error_) {}

Statement& Statement::operator=(Statement&& other) noexcept {
  if (this != &other) {
    sqlite3_finalize(stmt_);
    stmt_ = std::exchange(other.stmt_, nullptr);
    db_ = other.db_;
    bind_error_ = other.bind_error_;
  }
  return *this;
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

Statement& Statement::Bind(int index, double value) {
  const int rc = sqlite3_bind_double(stmt_, index, value);
  if (rc != SQLITE_OK) bind_error_ = rc;
  return *this;
}
Statement& Statement::Bind(int index, int64_t value) {
  const int rc = sqlite3_bind_int64(stmt_, index, value);
  if (rc != SQLITE_OK) bind_error_ = rc;
  return *this;
}
Statement& Statement::Bind(int index, std::string_view text) {
  const int rc = sqlite3_bind_text(stmt_, index, text.data(), static_cast<int>(text.size()),
                                   SQLITE_TRANSIENT);
  if (rc != SQLITE_OK) bind_error_ = rc;
  return *this;
}
Statement& Statement::BindBlob(int index, const void* data, size_t size) {
  const int rc = sqlite3_bind_blob64(stmt_, index, data, size, SQLITE_TRANSIENT);
  if (rc != SQLITE_OK) bind_error_ = rc;
  return *this;
}
Statement& Statement::BindNull(int index) {
  const int rc = sqlite3_bind_null(stmt_, index);
  if (rc != SQLITE_OK) bind_error_ = rc;
  return *this;
}

Status Statement::Error(int rc) const { return SqliteError(db_, rc, sqlite3_sql(stmt_)); }

StatusOr<bool> Statement::Step() {
  if (bind_error_ != 0) return Error(bind_error_);
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  return Error(rc);
}

Status Statement::Run() {
  while (true) {
    StatusOr<bool> row = Step();
    if (!row.ok()) return row.status();
    if (!*row) return Status::Ok();
  }
}

void Statement::Reset() {
  sqlite3_reset(stmt_);
  bind_error_ = 0;
}

double Statement::ColumnDouble(int i) const { return sqlite3_column_double(stmt_, i); }
int64_t Statement::ColumnInt(int i) const { return sqlite3_column_int64(stmt_, i); }
std::string Statement::ColumnText(int i) const {
  const auto* text = sqlite3_column_text(stmt_, i);
  return text ? std::string(reinterpret_cast<const char*>(text),
                            static_cast<size_t>(sqlite3_column_bytes(stmt_, i)))
              : std::string();
}
std::string Statement::ColumnBlob(int i) const {
  const void* blob = sqlite3_column_blob(stmt_, i);
  return blob ? std::string(static_cast<const char*>(blob),
                            static_cast<size_t>(sqlite3_column_bytes(stmt_, i)))
              : std::string();
}
bool Statement::ColumnIsNull(int i) const { return sqlite3_column_type(stmt_, i) == SQLITE_NULL; }
int Statement::ColumnCount() const { return sqlite3_column_count(stmt_); }
std::string Statement::ColumnName(int i) const {
  const char* name = sqlite3_column_name(stmt_, i);
  return name != nullptr ? name : "";
}
bool Statement::ColumnIsNumber(int i) const {
  const int type = sqlite3_column_type(stmt_, i);
  return type == SQLITE_INTEGER || type == SQLITE_FLOAT;
}

Transaction::~Transaction() {
  if (open_) (void)db_->Execute("ROLLBACK");
}

Status Transaction::Begin() {
  // A transaction that a failed COMMIT and a failed ROLLBACK left open (memory exhausted, an I/O
  // error) is rolled back first: the connection never wedges on "a transaction within a
  // transaction" (found by tests/unit/storage/malloc_failure_test.cc).
  if (sqlite3_get_autocommit(db_->handle()) == 0) CONELAB_RETURN_IF_ERROR(db_->Execute("ROLLBACK"));
  CONELAB_RETURN_IF_ERROR(db_->Execute("BEGIN IMMEDIATE"));
  open_ = true;
  return Status::Ok();
}

Status Transaction::Commit() {
  CONELAB_RETURN_IF_ERROR(db_->Execute("COMMIT"));
  open_ = false;
  return Status::Ok();
}

}  // namespace conelab::storage
