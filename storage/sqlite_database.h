#ifndef OBJMEM_STORAGE_SQLITE_DATABASE_H_
#define OBJMEM_STORAGE_SQLITE_DATABASE_H_

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

struct sqlite3;
struct sqlite3_stmt;

namespace objmem::storage {

// A thin RAII layer over SQLite: a connection, prepared statements and a
// transaction that rolls back unless committed. sqlite3.h stays in the .cc.
// Not thread-safe: one thread uses a connection at a time.
class SqliteDatabase {
 public:
  // Opens (creating if asked) the database file for reading and writing.
  // Returns Internal with SQLite's message when the file cannot be opened,
  // FailedPrecondition when it can only be read (no write permission on it
  // or its folder).
  static absl::StatusOr<std::unique_ptr<SqliteDatabase>> Open(
      const std::string& path, bool create);
  ~SqliteDatabase();
  SqliteDatabase(const SqliteDatabase&) = delete;
  SqliteDatabase& operator=(const SqliteDatabase&) = delete;

  // Runs one or more statements without results.
  absl::Status Execute(std::string_view sql);

  // Rows changed by the last INSERT, UPDATE or DELETE.
  int64_t Changes() const;

  // Attaches the database file `path` as schema `name` (creating the file
  // when absent). FailedPrecondition when it can only be read or is no
  // database (as Error), Internal when it cannot be opened.
  absl::Status Attach(const std::string& path, std::string_view name);

  // The status for the connection's last error, with `what` in front.
  // SQLITE_FULL becomes ResourceExhausted, SQLITE_CORRUPT / NOTADB
  // FailedPrecondition, SQLITE_READONLY FailedPrecondition, others Internal.
  absl::Status Error(std::string_view what) const;

 private:
  friend class SqliteStatement;  // prepares on db_
  explicit SqliteDatabase(sqlite3* db) : db_(db) {}
  sqlite3* db_;
};

// A prepared statement. Bind parameters are 1-based as in SQLite. A bind
// that fails (an index out of range, no memory) is kept, and the next Step
// or Run returns it without running the statement: no error is dropped.
class SqliteStatement {
 public:
  static absl::StatusOr<SqliteStatement> Prepare(SqliteDatabase& db,
                                                 std::string_view sql);
  ~SqliteStatement();
  SqliteStatement(SqliteStatement&& other) noexcept;
  SqliteStatement& operator=(SqliteStatement&&) = delete;
  SqliteStatement(const SqliteStatement&) = delete;

  // A parameter left unbound is NULL.
  void BindInt(int index, int64_t value);
  void BindDouble(int index, double value);
  void BindText(int index, std::string_view value);
  void BindBlob(int index, std::span<const uint8_t> value);

  // Advances: true with a row, false when done, or the error.
  absl::StatusOr<bool> Step();
  // Step() for statements without rows; resets the statement afterwards.
  absl::Status Run();
  // Back to the start, bindings and any kept bind error cleared.
  void Reset();

  int64_t ColumnInt(int column) const;
  double ColumnDouble(int column) const;
  bool ColumnIsNull(int column) const;
  std::string ColumnText(int column) const;
  std::span<const uint8_t> ColumnBlob(int column) const;

 private:
  SqliteStatement(SqliteDatabase* db, sqlite3_stmt* statement)
      : db_(db), statement_(statement) {}
  // Keeps the first failed bind's error.
  void Check(int rc, int index);
  SqliteDatabase* db_;
  sqlite3_stmt* statement_;
  absl::Status bind_error_;
};

// BEGIN IMMEDIATE ... COMMIT; the destructor rolls back unless Commit()
// succeeded, so an early return never leaves half a write.
class SqliteTransaction {
 public:
  static absl::StatusOr<SqliteTransaction> Begin(SqliteDatabase& db);
  ~SqliteTransaction();
  SqliteTransaction(SqliteTransaction&& other) noexcept;
  SqliteTransaction(const SqliteTransaction&) = delete;
  SqliteTransaction& operator=(const SqliteTransaction&) = delete;
  SqliteTransaction& operator=(SqliteTransaction&&) = delete;

  absl::Status Commit();

 private:
  explicit SqliteTransaction(SqliteDatabase* db) : db_(db) {}
  SqliteDatabase* db_;
};

}  // namespace objmem::storage

#endif  // OBJMEM_STORAGE_SQLITE_DATABASE_H_
