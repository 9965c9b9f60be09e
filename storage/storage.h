#ifndef OBJMEM_STORAGE_STORAGE_H_
#define OBJMEM_STORAGE_STORAGE_H_

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "storage/audit_trail.h"
#include "storage/memory_store.h"
#include "storage/review_queue.h"
#include "storage/sighting_store.h"
#include "storage/token_store.h"

namespace objmem::storage {

// Where a memory lives: an SQLite folder (the embedded default) or a
// PostgreSQL database that replicas share.
struct StorageLocation {
  std::string data_dir = "./data";
  // A libpq URI, postgresql://USER@HOST:PORT/DBNAME; when set, data_dir is
  // not used. The password comes from the URI, PGPASSWORD or ~/.pgpass.
  std::string database;
  // SQLite only: the most bytes objmem.db may hold (0: as many as the disk
  // has).
  int64_t max_bytes = 0;
  // PostgreSQL only: how long the database may be silent, connecting or
  // owing an answer, before the connection is given up (Unavailable).
  std::chrono::milliseconds connect_timeout{10'000};
};

struct Storage {
  std::unique_ptr<MemoryStore> memory;
  std::unique_ptr<TokenStore> tokens;
  std::unique_ptr<SightingStore> sightings;
  std::unique_ptr<AuditTrail> audit;
  std::unique_ptr<ReviewQueue> review;
};

// Opens (creating and upgrading the schemas of) the memory, its tokens, its
// sightings, its audit trail and its review queue, each on a connection of its
// own; the memory and the tokens commit as `replica_id`
// (MemoryStore::replica_id). Errors as the backends' Open; InvalidArgument for
// a URI that does not parse or an option the backend does not have.
absl::StatusOr<Storage> OpenStorage(const StorageLocation& location,
                                    const std::string& replica_id = "");

}  // namespace objmem::storage

#endif  // OBJMEM_STORAGE_STORAGE_H_
