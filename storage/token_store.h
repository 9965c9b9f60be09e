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

// The per-robot bearer tokens of one memory, in its database (table
// tokens): only each token's SHA-256 is stored, so the database reveals
// none. A token is "objmem_" and 48 hex digits from the OS's random source.
//
// Thread-safe. Authenticate serves from RAM and reloads when the table's
// version moved (another process, or another replica, added or revoked a
// token), so a change takes effect at every server's next call. When the
// database cannot be reached, Authenticate goes on with the tokens it last
// read, so recognition goes on through an outage.
//
// The backends (SqliteTokenStore, PostgresTokenStore) supply the table's
// rows and version; this class does the rest.
class TokenStore {
 public:
  virtual ~TokenStore() = default;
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

  // A token as stored: its hash, never the token.
  struct StoredToken {
    std::string sha256;
    Credential credential;
    int64_t created_unix_micros = 0;
  };
  // For `objmem-server migrate`: every stored token, and one stored as is.
  absl::StatusOr<std::vector<StoredToken>> Export();
  absl::Status Import(const StoredToken& token);

 protected:
  TokenStore() = default;

  // The backend's part; called with the store's mutex held.
  virtual absl::Status Insert(const StoredToken& token) = 0;
  // How many tokens of the robot were deleted.
  virtual absl::StatusOr<int64_t> Delete(std::string_view robot_id) = 0;
  // Every token, ordered by robot id and creation time.
  virtual absl::StatusOr<std::vector<StoredToken>> LoadAll() = 0;
  // A number that moves whenever another connection changes the table.
  virtual absl::StatusOr<int64_t> Version() = 0;

 private:
  absl::Status ReloadIfChangedLocked();

  std::mutex mutex_;
  bool loaded_ = false;
  int64_t version_ = 0;
  std::unordered_map<std::string, Credential> by_sha256_;
};

}  // namespace objmem::storage

#endif  // OBJMEM_STORAGE_TOKEN_STORE_H_
