#ifndef OBJMEM_STORAGE_SQLITE_SIGHTING_STORE_H_
#define OBJMEM_STORAGE_SQLITE_SIGHTING_STORE_H_

#include <memory>
#include <string>

#include "storage/sighting_store.h"
#include "storage/sqlite_database.h"

namespace objmem::storage {

// The sightings in DIR/objmem.db, on a connection of their own.
class SqliteSightingStore final : public SightingStore {
 public:
  // Opens DIR/objmem.db, whose schema SqliteMemoryStore::Open must have
  // upgraded first (OpenStorage does): FailedPrecondition saying so when it
  // has not. Errors otherwise as SqliteMemoryStore::Open.
  static absl::StatusOr<std::unique_ptr<SqliteSightingStore>> Open(
      const std::string& data_dir);

 private:
  explicit SqliteSightingStore(std::unique_ptr<SqliteDatabase> db)
      : db_(std::move(db)) {}
  absl::Status Upsert(std::span<const Sighting> sightings) override;
  absl::StatusOr<std::vector<Sighting>> Select(
      const SightingQuery& query) override;
  absl::StatusOr<int64_t> DeleteBefore(int64_t cutoff_unix_micros,
                                       int limit) override;

  std::unique_ptr<SqliteDatabase> db_;
};

}  // namespace objmem::storage

#endif  // OBJMEM_STORAGE_SQLITE_SIGHTING_STORE_H_
