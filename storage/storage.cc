#include "storage/storage.h"

#include "absl/strings/str_cat.h"
#include "storage/postgres_audit_trail.h"
#include "storage/postgres_memory_store.h"
#include "storage/postgres_review_queue.h"
#include "storage/postgres_sighting_store.h"
#include "storage/postgres_token_store.h"
#include "storage/sqlite_audit_trail.h"
#include "storage/sqlite_memory_store.h"
#include "storage/sqlite_review_queue.h"
#include "storage/sqlite_sighting_store.h"
#include "storage/sqlite_token_store.h"

namespace objmem::storage {

absl::StatusOr<Storage> OpenStorage(const StorageLocation& location,
                                    const std::string& replica_id) {
  Storage storage;
  if (location.database.empty()) {
    absl::StatusOr<std::unique_ptr<SqliteMemoryStore>> memory =
        SqliteMemoryStore::Open(location.data_dir, location.max_bytes,
                                replica_id);
    if (!memory.ok()) return memory.status();
    storage.memory = *std::move(memory);
    absl::StatusOr<std::unique_ptr<SqliteTokenStore>> tokens =
        SqliteTokenStore::Open(location.data_dir, replica_id);
    if (!tokens.ok()) return tokens.status();
    storage.tokens = *std::move(tokens);
    absl::StatusOr<std::unique_ptr<SqliteSightingStore>> sightings =
        SqliteSightingStore::Open(location.data_dir);
    if (!sightings.ok()) return sightings.status();
    storage.sightings = *std::move(sightings);
    absl::StatusOr<std::unique_ptr<SqliteAuditTrail>> audit =
        SqliteAuditTrail::Open(location.data_dir);
    if (!audit.ok()) return audit.status();
    storage.audit = *std::move(audit);
    absl::StatusOr<std::unique_ptr<SqliteReviewQueue>> review =
        SqliteReviewQueue::Open(location.data_dir);
    if (!review.ok()) return review.status();
    storage.review = *std::move(review);
    return storage;
  }
  if (location.max_bytes > 0) {
    return absl::InvalidArgumentError(
        "storage.max_bytes is a quota on SQLite's files; PostgreSQL's space "
        "is managed by PostgreSQL");
  }
  absl::StatusOr<PostgresAddress> address = ParsePostgresUri(location.database);
  if (!address.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("storage.database: ", address.status().message()));
  }
  absl::StatusOr<std::unique_ptr<PostgresMemoryStore>> memory =
      PostgresMemoryStore::Open(*address, location.connect_timeout, replica_id);
  if (!memory.ok()) return memory.status();
  storage.memory = *std::move(memory);
  absl::StatusOr<std::unique_ptr<PostgresTokenStore>> tokens =
      PostgresTokenStore::Open(*address, location.connect_timeout, replica_id);
  if (!tokens.ok()) return tokens.status();
  storage.tokens = *std::move(tokens);
  absl::StatusOr<std::unique_ptr<PostgresSightingStore>> sightings =
      PostgresSightingStore::Open(*address, location.connect_timeout);
  if (!sightings.ok()) return sightings.status();
  storage.sightings = *std::move(sightings);
  absl::StatusOr<std::unique_ptr<PostgresAuditTrail>> audit =
      PostgresAuditTrail::Open(*address, location.connect_timeout);
  if (!audit.ok()) return audit.status();
  storage.audit = *std::move(audit);
  absl::StatusOr<std::unique_ptr<PostgresReviewQueue>> review =
      PostgresReviewQueue::Open(*address, location.connect_timeout);
  if (!review.ok()) return review.status();
  storage.review = *std::move(review);
  return storage;
}

}  // namespace objmem::storage
