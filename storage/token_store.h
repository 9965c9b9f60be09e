#ifndef OBJMEM_STORAGE_TOKEN_STORE_H_
#define OBJMEM_STORAGE_TOKEN_STORE_H_

#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "absl/status/statusor.h"
#include "storage/audit_trail.h"

namespace objmem::storage {

// A token's own limits on its robot's share of the server, in place of the
// server's flags (server/robot_admission.h says what each bounds and checks
// their ranges); unset: the flag's. 0: no limit, as for the flags.
struct CallLimits {
  std::optional<int> max_calls_in_flight = std::nullopt;
  std::optional<double> max_calls_per_second = std::nullopt;

  bool operator==(const CallLimits&) const = default;
};

// A token's owner, role and limits. The role is kept as the name it was
// given (server/auth.h defines the roles and what each may do).
struct Credential {
  std::string robot_id;
  std::string role;
  // TokenStore::Authenticate's: the token's id in the audit trail
  // (TokenRecord::sha256_prefix).
  std::string token_id;
  CallLimits limits = {};
};

struct TokenRecord {
  std::string robot_id;
  std::string role;
  int64_t created_unix_micros = 0;
  // When a server last let the token in, to TokenStore::kLastUsedStep; 0
  // when never.
  int64_t last_used_unix_micros = 0;
  int64_t expires_unix_micros = 0;  // 0: never
  std::string sha256_prefix;  // the first 12 hex digits, to tell tokens apart
  CallLimits limits = {};
};

// A token just made: its secret, shown once and stored nowhere, and its row.
struct NewToken {
  std::string secret;
  TokenRecord record;
};

// The per-robot bearer tokens of one memory, in its database (table
// tokens): only each token's SHA-256 is stored, so the database reveals
// none. A token is "objmem_" and 48 hex digits from the OS's random source.
//
// Thread-safe. Authenticate serves from RAM. A change made through this
// store counts at its next call; one made by another process or replica
// (the table's version moved) within kRefresh, since the version is read
// at most that often (and at once for a token not known yet, at most every
// kMissRefresh, so that a new token works at its first call). When the
// database cannot be reached, Authenticate goes on with the tokens it last
// read, so recognition goes on through an outage. A token's use is written
// back at most once per kLastUsedStep.
//
// The backends (SqliteTokenStore, PostgresTokenStore) supply the table's
// rows and version; this class does the rest.
class TokenStore {
 public:
  virtual ~TokenStore() = default;
  TokenStore(const TokenStore&) = delete;
  TokenStore& operator=(const TokenStore&) = delete;

  static constexpr std::chrono::milliseconds kRefresh{500};
  static constexpr std::chrono::milliseconds kMissRefresh{50};
  static constexpr std::chrono::seconds kLastUsedStep{60};

  // A new token for the robot, valid until `expires_unix_micros` (0:
  // always), with its `limits` and its audit record (kAddToken) for
  // `requester`; InvalidArgument for a robot id that is not 1 to 64
  // characters of [A-Za-z0-9._:-], an expiry not in the future, or a
  // negative limit (the caller checks the upper bounds, which are the
  // server's).
  absl::StatusOr<NewToken> Add(std::string_view robot_id, std::string_view role,
                               int64_t expires_unix_micros, CallLimits limits,
                               const Requester& requester);
  // Revokes every token of the robot, with its audit record
  // (kRevokeToken) for `requester`, and returns how many there were;
  // NotFound when it had none.
  absl::StatusOr<int64_t> Revoke(std::string_view robot_id,
                                 const Requester& requester);
  absl::StatusOr<std::vector<TokenRecord>> List();

  // Unauthenticated for an unknown, revoked or expired token (saying
  // which, never the token).
  absl::StatusOr<Credential> Authenticate(std::string_view token);
  // How many tokens the memory has (read as Authenticate reads).
  absl::StatusOr<size_t> Count();

  // A token as stored: its hash, never the token.
  struct StoredToken {
    std::string sha256;
    Credential credential;
    int64_t created_unix_micros = 0;
    int64_t last_used_unix_micros = 0;
    int64_t expires_unix_micros = 0;
  };
  // For `objmem-server migrate`: every stored token, and one stored as is
  // (no audit record: the token was made before).
  absl::StatusOr<std::vector<StoredToken>> Export();
  absl::Status Import(const StoredToken& token);

 protected:
  // The changes' audit records name `replica_id` (MemoryStore::replica_id).
  explicit TokenStore(std::string replica_id)
      : replica_id_(std::move(replica_id)) {}

  // How both backends keep a token's CallLimits: columns
  // max_calls_in_flight and max_millicalls_per_second (the rate in
  // thousandths of a call a second, so that it is an integer; a positive
  // rate at least one), -1 where unset.
  struct LimitColumns {
    int64_t max_calls_in_flight = -1;
    int64_t max_millicalls_per_second = -1;
  };
  static LimitColumns ColumnsOf(const CallLimits& limits);
  static CallLimits LimitsOf(const LimitColumns& columns);

  // The backend's part; called with the store's mutex held.
  // Stores the token and, unless null, `audit` in one transaction.
  virtual absl::Status Insert(const StoredToken& token,
                              const AuditRecord* audit) = 0;
  // How many tokens of the robot were deleted; when some were, `audit`
  // with that count is stored in the same transaction.
  virtual absl::StatusOr<int64_t> Delete(std::string_view robot_id,
                                         AuditRecord audit) = 0;
  // Every token, ordered by robot id and creation time.
  virtual absl::StatusOr<std::vector<StoredToken>> LoadAll() = 0;
  // A number that moves whenever another connection adds or deletes a
  // token.
  virtual absl::StatusOr<int64_t> Version() = 0;
  // Records that the token was used at `unix_micros` (never moving its
  // last use back); no version change.
  virtual absl::Status Touch(const std::string& sha256,
                             int64_t unix_micros) = 0;

 private:
  using Clock = std::chrono::steady_clock;
  // Reads the version when it is due (`interval` after the last read, or
  // at once after a change through this store), and the tokens when it
  // moved.
  absl::Status RefreshLocked(Clock::duration interval);
  // RefreshLocked(kRefresh), going on with the tokens last read through an
  // outage.
  absl::Status RefreshOrKeepLocked(Clock::duration interval);

  const std::string replica_id_;
  std::mutex mutex_;
  bool loaded_ = false;  // the tokens were read once
  bool stale_ = false;   // changed through this store since
  int64_t version_ = 0;
  Clock::time_point version_read_;
  struct Known {
    Credential credential;
    int64_t expires_unix_micros = 0;
    // The last use a server of this store recorded, and when it may write
    // the next.
    int64_t last_used_unix_micros = 0;
    Clock::time_point next_touch;
  };
  std::unordered_map<std::string, Known> by_sha256_;
};

}  // namespace objmem::storage

#endif  // OBJMEM_STORAGE_TOKEN_STORE_H_
