#ifndef OBJMEM_STORAGE_TOKEN_STORE_H_
#define OBJMEM_STORAGE_TOKEN_STORE_H_

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "absl/status/statusor.h"
#include "storage/sqlite_database.h"

namespace objmem::storage {

// A token's owner and role. The role is kept as the name it was given
// (server/auth.h defines the roles and what each may do).
struct Credential {
  std::string robot_id;
  std::string role;
};

struct TokenRecord {
  std::string robot_id;
  std::string role;
  int64_t created_unix_micros = 0;
  std::string sha256_prefix;  // the first 12 hex digits, to tell tokens apart
};

// The per-robot bearer tokens of one memory, in its database (table tokens):
// only each token's SHA-256 is stored, so the file reveals none. A token is
// "objmem_" and 48 hex digits from the OS's random source.
//
// Thread-safe. Authenticate serves from RAM and reloads when the table
// changed in any process (SQLite's data_version), so a token added or
// revoked with `objmem-server token` takes effect at the server's next call.
class TokenStore {
 public:
  // Opens DIR/objmem.db (which MemoryStore::Open must have created and
  // migrated). Errors as MemoryStore::Open.
  static absl::StatusOr<std::unique_ptr<TokenStore>> Open(
      const std::string& data_dir);
  TokenStore(const TokenStore&) = delete;
  TokenStore& operator=(const TokenStore&) = delete;

  // A new token for the robot; InvalidArgument for a robot id that is not 1
  // to 64 characters of [A-Za-z0-9._:-].
  absl::StatusOr<std::string> Add(std::string_view robot_id,
                                  std::string_view role);
  // Revokes every token of the robot and returns how many there were;
  // NotFound when it had none.
  absl::StatusOr<int64_t> Revoke(std::string_view robot_id);
  absl::StatusOr<std::vector<TokenRecord>> List();

  // Unauthenticated for an unknown or revoked token.
  absl::StatusOr<Credential> Authenticate(std::string_view token);

 private:
  explicit TokenStore(std::unique_ptr<SqliteDatabase> db);
  absl::Status ReloadIfChangedLocked();

  std::mutex mutex_;
  std::unique_ptr<SqliteDatabase> db_;
  int64_t data_version_ = -1;
  std::unordered_map<std::string, Credential> by_sha256_;
};

}  // namespace objmem::storage

#endif  // OBJMEM_STORAGE_TOKEN_STORE_H_
