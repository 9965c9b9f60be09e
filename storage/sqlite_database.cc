#include "storage/sqlite_database.h"

#include <sqlite3.h>

#include "absl/strings/str_cat.h"

namespace objmem::storage {
namespace {

absl::Status ReadOnlyError(const std::string& path) {
  return absl::FailedPreconditionError(absl::StrCat(
      "database ", path,
      " is read-only (no write permission on the file or its folder); "
      "objmem-server must be able to write it to keep what robots teach"));
}

}  // namespace

absl::StatusOr<std::unique_ptr<SqliteDatabase>> SqliteDatabase::Open(
    const std::string& path, bool create) {
  sqlite3* db = nullptr;
  const int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX |
                    (create ? SQLITE_OPEN_CREATE : 0);
  const int rc = sqlite3_open_v2(path.c_str(), &db, flags, nullptr);
  if (rc != SQLITE_OK) {
    std::string message =
        db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
    sqlite3_close(db);
    return absl::InternalError(
        absl::StrCat("cannot open database ", path, ": ", message));
  }
  if (sqlite3_db_readonly(db, "main") == 1) {
    sqlite3_close(db);
    return ReadOnlyError(path);
  }
  sqlite3_extended_result_codes(db, 1);
  // Readers on other connections briefly wait for the writer's lock.
  sqlite3_busy_timeout(db, 5000);
  return std::unique_ptr<SqliteDatabase>(new SqliteDatabase(db));
}

SqliteDatabase::~SqliteDatabase() { sqlite3_close_v2(db_); }

absl::Status SqliteDatabase::Execute(std::string_view sql) {
  char* error = nullptr;
  const std::string text(sql);
  if (sqlite3_exec(db_, text.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
    sqlite3_free(error);
    return Error(absl::StrCat("executing '", text.substr(0, 60), "'"));
  }
  return absl::OkStatus();
}

absl::Status SqliteDatabase::Error(std::string_view what) const {
  const int code = sqlite3_extended_errcode(db_);
  const std::string message =
      absl::StrCat(std::string(what), ": ", sqlite3_errmsg(db_));
  switch (code & 0xFF) {
    case SQLITE_FULL:
      return absl::ResourceExhaustedError(
          absl::StrCat(message, " (the disk or database is full)"));
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB:
      return absl::FailedPreconditionError(
          absl::StrCat(message, " (the database file is corrupt)"));
    case SQLITE_READONLY:
      return absl::FailedPreconditionError(
          absl::StrCat(message, " (the database is read-only)"));
    default:
      return absl::InternalError(message);
  }
}

int64_t SqliteDatabase::Changes() const { return sqlite3_changes64(db_); }

absl::Status SqliteDatabase::Attach(const std::string& path,
                                    std::string_view name) {
  sqlite3_stmt* attach = nullptr;
  if (sqlite3_prepare_v2(db_, "ATTACH DATABASE ?1 AS ?2", -1, &attach,
                         nullptr) != SQLITE_OK) {
    return Error("preparing ATTACH");
  }
  const std::string schema(name);
  sqlite3_bind_text(attach, 1, path.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(attach, 2, schema.c_str(), -1, SQLITE_TRANSIENT);
  const int rc = sqlite3_step(attach);
  sqlite3_finalize(attach);
  if (rc != SQLITE_DONE) {
    return Error(absl::StrCat("cannot open database ", path));
  }
  if (sqlite3_db_readonly(db_, schema.c_str()) == 1) {
    return ReadOnlyError(path);
  }
  return absl::OkStatus();
}

absl::StatusOr<SqliteStatement> SqliteStatement::Prepare(SqliteDatabase& db,
                                                         std::string_view sql) {
  sqlite3_stmt* statement = nullptr;
  if (sqlite3_prepare_v2(db.db_, sql.data(), static_cast<int>(sql.size()),
                         &statement, nullptr) != SQLITE_OK) {
    return db.Error(
        absl::StrCat("preparing '", std::string(sql.substr(0, 60)), "'"));
  }
  return SqliteStatement(&db, statement);
}

SqliteStatement::~SqliteStatement() { sqlite3_finalize(statement_); }

SqliteStatement::SqliteStatement(SqliteStatement&& other) noexcept
    : db_(other.db_),
      statement_(other.statement_),
      bind_error_(std::move(other.bind_error_)) {
  other.statement_ = nullptr;
}

void SqliteStatement::Check(int rc, int index) {
  if (rc == SQLITE_OK || !bind_error_.ok()) return;
  bind_error_ = db_->Error(absl::StrCat("binding parameter ", index));
}

void SqliteStatement::BindInt(int index, int64_t value) {
  Check(sqlite3_bind_int64(statement_, index, value), index);
}

void SqliteStatement::BindDouble(int index, double value) {
  Check(sqlite3_bind_double(statement_, index, value), index);
}

void SqliteStatement::BindText(int index, std::string_view value) {
  Check(sqlite3_bind_text(statement_, index, value.data(),
                          static_cast<int>(value.size()), SQLITE_TRANSIENT),
        index);
}

void SqliteStatement::BindBlob(int index, std::span<const uint8_t> value) {
  // An empty span must still bind a (zero-length) blob, never NULL.
  static const uint8_t kEmpty = 0;
  Check(sqlite3_bind_blob(statement_, index,
                          value.empty() ? &kEmpty : value.data(),
                          static_cast<int>(value.size()), SQLITE_TRANSIENT),
        index);
}

absl::StatusOr<bool> SqliteStatement::Step() {
  if (!bind_error_.ok()) return bind_error_;
  const int rc = sqlite3_step(statement_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  return db_->Error("stepping a statement");
}

absl::Status SqliteStatement::Run() {
  absl::StatusOr<bool> row = Step();
  Reset();
  return row.status();
}

void SqliteStatement::Reset() {
  // sqlite3_reset repeats the last Step's error, which Step has returned.
  (void)sqlite3_reset(statement_);
  sqlite3_clear_bindings(statement_);
  bind_error_ = absl::OkStatus();
}

int64_t SqliteStatement::ColumnInt(int column) const {
  return sqlite3_column_int64(statement_, column);
}

double SqliteStatement::ColumnDouble(int column) const {
  return sqlite3_column_double(statement_, column);
}

bool SqliteStatement::ColumnIsNull(int column) const {
  return sqlite3_column_type(statement_, column) == SQLITE_NULL;
}

std::string SqliteStatement::ColumnText(int column) const {
  const unsigned char* text = sqlite3_column_text(statement_, column);
  return text == nullptr
             ? std::string()
             : std::string(reinterpret_cast<const char*>(text),
                           sqlite3_column_bytes(statement_, column));
}

std::span<const uint8_t> SqliteStatement::ColumnBlob(int column) const {
  const void* data = sqlite3_column_blob(statement_, column);
  const int size = sqlite3_column_bytes(statement_, column);
  return {static_cast<const uint8_t*>(data), static_cast<size_t>(size)};
}

absl::StatusOr<SqliteTransaction> SqliteTransaction::Begin(SqliteDatabase& db) {
  if (absl::Status begun = db.Execute("BEGIN IMMEDIATE"); !begun.ok()) {
    return begun;
  }
  return SqliteTransaction(&db);
}

SqliteTransaction::SqliteTransaction(SqliteTransaction&& other) noexcept
    : db_(other.db_) {
  other.db_ = nullptr;
}

SqliteTransaction::~SqliteTransaction() {
  if (db_ != nullptr) (void)db_->Execute("ROLLBACK");
}

absl::Status SqliteTransaction::Commit() {
  absl::Status committed = db_->Execute("COMMIT");
  if (committed.ok()) db_ = nullptr;
  return committed;
}

}  // namespace objmem::storage
