#include "storage/token_store.h"

#include <openssl/evp.h>
#include <openssl/rand.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "memory/instance.h"

namespace objmem::storage {
namespace {

std::string Sha256Hex(std::string_view text) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  EVP_Digest(text.data(), text.size(), digest, &length, EVP_sha256(), nullptr);
  return absl::BytesToHexString(
      std::string(reinterpret_cast<const char*>(digest), length));
}

// How a token is named where people read it and in the audit trail
// (TokenRecord::sha256_prefix, Credential::token_id).
std::string TokenIdOf(const std::string& sha256) {
  return sha256.substr(0, 12);
}

}  // namespace

TokenStore::LimitColumns TokenStore::ColumnsOf(const CallLimits& limits) {
  LimitColumns columns;
  if (limits.max_calls_in_flight) {
    columns.max_calls_in_flight = *limits.max_calls_in_flight;
  }
  if (limits.max_calls_per_second) {
    // A positive rate stays one (at least a thousandth), never "no limit".
    columns.max_millicalls_per_second =
        *limits.max_calls_per_second > 0
            ? std::max<int64_t>(
                  1, std::llround(*limits.max_calls_per_second * 1000))
            : 0;
  }
  return columns;
}

CallLimits TokenStore::LimitsOf(const LimitColumns& columns) {
  CallLimits limits;
  if (columns.max_calls_in_flight >= 0) {
    limits.max_calls_in_flight = static_cast<int>(columns.max_calls_in_flight);
  }
  if (columns.max_millicalls_per_second >= 0) {
    limits.max_calls_per_second =
        static_cast<double>(columns.max_millicalls_per_second) / 1000;
  }
  return limits;
}

absl::StatusOr<NewToken> TokenStore::Add(std::string_view robot_id,
                                         std::string_view role,
                                         int64_t expires_unix_micros,
                                         CallLimits limits,
                                         const Requester& requester) {
  if (absl::Status valid = ValidateRobotId("robot id", robot_id); !valid.ok()) {
    return valid;
  }
  const int64_t now = UnixMicros();
  if (expires_unix_micros != 0 && expires_unix_micros <= now) {
    return absl::InvalidArgumentError(
        "a token's expiry must be in the future (or 0: never)");
  }
  if (limits.max_calls_in_flight.value_or(0) < 0 ||
      !(limits.max_calls_per_second.value_or(0) >= 0)) {
    return absl::InvalidArgumentError(
        "a token's max_calls_in_flight and max_calls_per_second must be 0 "
        "(no limit) or more");
  }
  limits = LimitsOf(ColumnsOf(limits));  // as stored
  unsigned char secret[24];
  if (RAND_bytes(secret, sizeof(secret)) != 1) {
    return absl::InternalError("the OS's random source failed");
  }
  NewToken made;
  made.secret = absl::StrCat(
      "objmem_", absl::BytesToHexString(std::string(
                     reinterpret_cast<const char*>(secret), sizeof(secret))));
  const StoredToken stored{
      Sha256Hex(made.secret),
      Credential{std::string(robot_id), std::string(role), "", limits}, now, 0,
      expires_unix_micros};
  const AuditRecord audit{.unix_micros = now,
                          .requester = requester,
                          .replica_id = replica_id_,
                          .action = AuditAction::kAddToken,
                          .count = 1,
                          .target = stored.credential.robot_id,
                          .instance_id = 0,
                          .role = stored.credential.role};
  std::lock_guard lock(mutex_);
  if (absl::Status inserted = Insert(stored, &audit); !inserted.ok()) {
    return inserted;
  }
  stale_ = true;  // a connection's own commits may leave Version() as is
  made.record = {stored.credential.robot_id,
                 stored.credential.role,
                 stored.created_unix_micros,
                 0,
                 expires_unix_micros,
                 TokenIdOf(stored.sha256),
                 limits};
  return made;
}

absl::StatusOr<int64_t> TokenStore::Revoke(std::string_view robot_id,
                                           const Requester& requester) {
  std::lock_guard lock(mutex_);
  absl::StatusOr<int64_t> revoked =
      Delete(robot_id, {.unix_micros = UnixMicros(),
                        .requester = requester,
                        .replica_id = replica_id_,
                        .action = AuditAction::kRevokeToken,
                        .count = 0,
                        .target = std::string(robot_id)});
  if (!revoked.ok()) return revoked.status();
  stale_ = true;
  if (*revoked == 0) {
    return absl::NotFoundError(
        absl::StrCat("robot '", std::string(robot_id), "' has no token"));
  }
  return revoked;
}

absl::StatusOr<std::vector<TokenRecord>> TokenStore::List() {
  std::lock_guard lock(mutex_);
  absl::StatusOr<std::vector<StoredToken>> tokens = LoadAll();
  if (!tokens.ok()) return tokens.status();
  std::vector<TokenRecord> records;
  for (const StoredToken& token : *tokens) {
    int64_t last_used = token.last_used_unix_micros;
    // This server's uses not written back yet.
    if (auto known = by_sha256_.find(token.sha256); known != by_sha256_.end()) {
      last_used = std::max(last_used, known->second.last_used_unix_micros);
    }
    records.push_back({token.credential.robot_id, token.credential.role,
                       token.created_unix_micros, last_used,
                       token.expires_unix_micros, TokenIdOf(token.sha256),
                       token.credential.limits});
  }
  return records;
}

absl::StatusOr<std::vector<TokenStore::StoredToken>> TokenStore::Export() {
  std::lock_guard lock(mutex_);
  return LoadAll();
}

absl::Status TokenStore::Import(const StoredToken& token) {
  std::lock_guard lock(mutex_);
  stale_ = true;
  return Insert(token, nullptr);
}

absl::Status TokenStore::RefreshLocked(Clock::duration interval) {
  const Clock::time_point now = Clock::now();
  if (loaded_ && !stale_ && now - version_read_ < interval) {
    return absl::OkStatus();
  }
  absl::StatusOr<int64_t> version = Version();
  if (!version.ok()) return version.status();
  version_read_ = now;
  if (loaded_ && !stale_ && *version == version_) return absl::OkStatus();
  absl::StatusOr<std::vector<StoredToken>> tokens = LoadAll();
  if (!tokens.ok()) return tokens.status();
  std::unordered_map<std::string, Known> loaded;
  for (StoredToken& token : *tokens) {
    Known& known = loaded[token.sha256];
    known.credential = std::move(token.credential);
    known.expires_unix_micros = token.expires_unix_micros;
    known.last_used_unix_micros = token.last_used_unix_micros;
    if (auto before = by_sha256_.find(token.sha256);
        before != by_sha256_.end()) {
      known.last_used_unix_micros = std::max(
          known.last_used_unix_micros, before->second.last_used_unix_micros);
      known.next_touch = before->second.next_touch;
    }
  }
  by_sha256_ = std::move(loaded);
  version_ = *version;
  loaded_ = true;
  stale_ = false;
  return absl::OkStatus();
}

absl::Status TokenStore::RefreshOrKeepLocked(Clock::duration interval) {
  absl::Status refreshed = RefreshLocked(interval);
  // Out of touch with the database: go on with the tokens last read.
  if (!refreshed.ok() && absl::IsUnavailable(refreshed) && loaded_) {
    return absl::OkStatus();
  }
  return refreshed;
}

absl::StatusOr<Credential> TokenStore::Authenticate(std::string_view token) {
  const std::string sha256 = Sha256Hex(token);
  std::lock_guard lock(mutex_);
  if (absl::Status refreshed = RefreshOrKeepLocked(kRefresh); !refreshed.ok()) {
    return refreshed;
  }
  auto it = by_sha256_.find(sha256);
  if (it == by_sha256_.end()) {
    // Perhaps made since the version was last read.
    if (absl::Status refreshed = RefreshOrKeepLocked(kMissRefresh);
        !refreshed.ok()) {
      return refreshed;
    }
    it = by_sha256_.find(sha256);
    if (it == by_sha256_.end()) {
      return absl::UnauthenticatedError(
          "the bearer token is unknown or revoked");
    }
  }
  Known& known = it->second;
  const int64_t now = UnixMicros();
  if (known.expires_unix_micros != 0 && now >= known.expires_unix_micros) {
    return absl::UnauthenticatedError(absl::StrCat(
        "the bearer token of robot ", known.credential.robot_id, " expired at ",
        UtcText(known.expires_unix_micros), " UTC"));
  }
  known.last_used_unix_micros = now;
  if (const Clock::time_point tick = Clock::now(); tick >= known.next_touch) {
    // Once per step whatever the outcome, so that an outage costs no write
    // per call; a failed write is made up at the next step.
    known.next_touch = tick + kLastUsedStep;
    (void)Touch(sha256, known.last_used_unix_micros);
  }
  Credential credential = known.credential;
  credential.token_id = TokenIdOf(sha256);
  return credential;
}

absl::StatusOr<size_t> TokenStore::Count() {
  std::lock_guard lock(mutex_);
  if (absl::Status refreshed = RefreshOrKeepLocked(kRefresh); !refreshed.ok()) {
    return refreshed;
  }
  return by_sha256_.size();
}

}  // namespace objmem::storage
