#ifndef OBJMEM_STORAGE_POSTGRES_AUDIT_TRAIL_H_
#define OBJMEM_STORAGE_POSTGRES_AUDIT_TRAIL_H_

#include <chrono>
#include <memory>
#include <span>

#include "storage/audit_trail.h"
#include "storage/postgres_connection.h"

namespace objmem::storage {

// The statement that records `records`, the changes of the last
// records.size() positions of the change log, in order (the i-th of n takes
// the head's position - n + 1 + i): to run in a change's transaction after
// the change has moved the log's head (for a token change, which moves no
// position, one record takes the head as it stands). Their id and
// memory_version are not read. For the stores' writes
// (PostgresMemoryStore, PostgresTokenStore).
PostgresStatement AuditStatement(std::span<const AuditRecord> records);

// The fleet's audit trail in the shared PostgreSQL database, on a
// connection of its own: every replica writes its changes', and answers
// for all.
class PostgresAuditTrail final : public AuditTrail {
 public:
  // The memory's schema holds the audit table, so PostgresMemoryStore::Open
  // must have upgraded the database first (OpenStorage does):
  // FailedPrecondition saying so when it has not. Unavailable naming the
  // host when the database does not answer within `timeout`.
  static absl::StatusOr<std::unique_ptr<PostgresAuditTrail>> Open(
      const PostgresAddress& address, std::chrono::milliseconds timeout);

 private:
  explicit PostgresAuditTrail(std::unique_ptr<PostgresConnection> db)
      : db_(std::move(db)) {}
  absl::StatusOr<std::vector<AuditRecord>> Select(
      const AuditQuery& query) override;
  absl::StatusOr<int64_t> DeleteBefore(int64_t cutoff_unix_micros,
                                       int limit) override;

  std::unique_ptr<PostgresConnection> db_;
};

}  // namespace objmem::storage

#endif  // OBJMEM_STORAGE_POSTGRES_AUDIT_TRAIL_H_
