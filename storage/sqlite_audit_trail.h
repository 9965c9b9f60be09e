#ifndef OBJMEM_STORAGE_SQLITE_AUDIT_TRAIL_H_
#define OBJMEM_STORAGE_SQLITE_AUDIT_TRAIL_H_

#include <memory>
#include <string>

#include "storage/audit_trail.h"
#include "storage/sqlite_database.h"

namespace objmem::storage {

// Records audit records in a database's open transaction, each with the
// change log's head as it stands as the memory's version (so a change
// logged just before takes its own position); record.id and
// record.memory_version are not read. For the stores' writes
// (SqliteMemoryStore, SqliteTokenStore): prepared once for a commit's
// records.
class SqliteAuditWriter {
 public:
  static absl::StatusOr<SqliteAuditWriter> Prepare(SqliteDatabase& db);
  absl::Status Append(const AuditRecord& record);

 private:
  explicit SqliteAuditWriter(SqliteStatement insert)
      : insert_(std::move(insert)) {}
  SqliteStatement insert_;
};

// The audit trail in DIR/objmem.db, on a connection of its own.
class SqliteAuditTrail final : public AuditTrail {
 public:
  // Opens DIR/objmem.db, whose schema SqliteMemoryStore::Open must have
  // upgraded first (OpenStorage does): FailedPrecondition saying so when it
  // has not. Errors otherwise as SqliteMemoryStore::Open.
  static absl::StatusOr<std::unique_ptr<SqliteAuditTrail>> Open(
      const std::string& data_dir);

 private:
  explicit SqliteAuditTrail(std::unique_ptr<SqliteDatabase> db)
      : db_(std::move(db)) {}
  absl::StatusOr<std::vector<AuditRecord>> Select(
      const AuditQuery& query) override;
  absl::StatusOr<int64_t> DeleteBefore(int64_t cutoff_unix_micros,
                                       int limit) override;

  std::unique_ptr<SqliteDatabase> db_;
};

}  // namespace objmem::storage

#endif  // OBJMEM_STORAGE_SQLITE_AUDIT_TRAIL_H_
