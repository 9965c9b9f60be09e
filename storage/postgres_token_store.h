#ifndef OBJMEM_STORAGE_POSTGRES_TOKEN_STORE_H_
#define OBJMEM_STORAGE_POSTGRES_TOKEN_STORE_H_

#include <chrono>
#include <memory>

#include "storage/postgres_connection.h"
#include "storage/token_store.h"

namespace objmem::storage {

// The tokens in the shared PostgreSQL database; its version is
// meta.tokens_version, which every change moves in the same transaction, so
// every replica sees a new or revoked token at its next call.
class PostgresTokenStore final : public TokenStore {
 public:
  // The memory's schema holds the token table, so PostgresMemoryStore::Open
  // must have created and upgraded the database first (OpenStorage does):
  // FailedPrecondition saying so when it has not. Unavailable naming the
  // host when the database does not answer within `timeout`.
  // Changes are audited as made by `replica_id`.
  static absl::StatusOr<std::unique_ptr<PostgresTokenStore>> Open(
      const PostgresAddress& address, std::chrono::milliseconds timeout,
      const std::string& replica_id = "");

 private:
  PostgresTokenStore(std::unique_ptr<PostgresConnection> db,
                     std::string replica_id)
      : TokenStore(std::move(replica_id)), db_(std::move(db)) {}
  absl::Status Insert(const StoredToken& token,
                      const AuditRecord* audit) override;
  absl::StatusOr<int64_t> Delete(std::string_view robot_id,
                                 AuditRecord audit) override;
  absl::StatusOr<std::vector<StoredToken>> LoadAll() override;
  absl::StatusOr<int64_t> Version() override;
  absl::Status Touch(const std::string& sha256, int64_t unix_micros) override;

  std::unique_ptr<PostgresConnection> db_;
};

}  // namespace objmem::storage

#endif  // OBJMEM_STORAGE_POSTGRES_TOKEN_STORE_H_
