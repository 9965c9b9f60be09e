#ifndef OBJMEM_STORAGE_SQLITE_TOKEN_STORE_H_
#define OBJMEM_STORAGE_SQLITE_TOKEN_STORE_H_

#include <memory>
#include <string>

#include "storage/sqlite_database.h"
#include "storage/token_store.h"

namespace objmem::storage {

// The tokens in DIR/objmem.db; its version is SQLite's data_version, which
// moves with other connections' commits.
class SqliteTokenStore final : public TokenStore {
 public:
  // Opens DIR/objmem.db. The memory's schema holds the token table, so
  // SqliteMemoryStore::Open must have created and upgraded the file first
  // (OpenStorage does): FailedPrecondition saying so when it has not.
  // Errors otherwise as SqliteMemoryStore::Open.
  // Changes are audited as made by `replica_id`.
  static absl::StatusOr<std::unique_ptr<SqliteTokenStore>> Open(
      const std::string& data_dir, const std::string& replica_id = "");

 private:
  SqliteTokenStore(std::unique_ptr<SqliteDatabase> db, std::string replica_id)
      : TokenStore(std::move(replica_id)), db_(std::move(db)) {}
  absl::Status Insert(const StoredToken& token,
                      const AuditRecord* audit) override;
  absl::StatusOr<int64_t> Delete(std::string_view robot_id,
                                 AuditRecord audit) override;
  absl::StatusOr<std::vector<StoredToken>> LoadAll() override;
  absl::StatusOr<int64_t> Version() override;
  absl::Status Touch(const std::string& sha256, int64_t unix_micros) override;

  std::unique_ptr<SqliteDatabase> db_;
};

}  // namespace objmem::storage

#endif  // OBJMEM_STORAGE_SQLITE_TOKEN_STORE_H_
