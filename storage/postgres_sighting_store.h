#ifndef OBJMEM_STORAGE_POSTGRES_SIGHTING_STORE_H_
#define OBJMEM_STORAGE_POSTGRES_SIGHTING_STORE_H_

#include <chrono>
#include <memory>

#include "storage/postgres_connection.h"
#include "storage/sighting_store.h"

namespace objmem::storage {

// The fleet's sightings in the shared PostgreSQL database, on a connection
// of their own: every replica writes its sessions' and answers for all.
class PostgresSightingStore final : public SightingStore {
 public:
  // The memory's schema holds the sighting table, so
  // PostgresMemoryStore::Open must have upgraded the database first
  // (OpenStorage does): FailedPrecondition saying so when it has not.
  // Unavailable naming the host when the database does not answer within
  // `timeout`.
  static absl::StatusOr<std::unique_ptr<PostgresSightingStore>> Open(
      const PostgresAddress& address, std::chrono::milliseconds timeout);

 private:
  explicit PostgresSightingStore(std::unique_ptr<PostgresConnection> db)
      : db_(std::move(db)) {}
  absl::Status Upsert(std::span<const Sighting> sightings) override;
  absl::StatusOr<std::vector<Sighting>> Select(
      const SightingQuery& query) override;
  absl::StatusOr<int64_t> DeleteBefore(int64_t cutoff_unix_micros,
                                       int limit) override;

  std::unique_ptr<PostgresConnection> db_;
};

}  // namespace objmem::storage

#endif  // OBJMEM_STORAGE_POSTGRES_SIGHTING_STORE_H_
