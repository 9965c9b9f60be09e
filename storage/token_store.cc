#include "storage/token_store.h"

#include <openssl/evp.h>
#include <openssl/rand.h>

#include <chrono>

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

}  // namespace

absl::StatusOr<std::string> TokenStore::Add(std::string_view robot_id,
                                            std::string_view role) {
  if (!IsValidRobotId(robot_id)) {
    return absl::InvalidArgumentError(
        absl::StrCat("robot id must be 1 to ", kMaxRobotIdBytes,
                     " characters of [A-Za-z0-9._:-]"));
  }
  unsigned char secret[24];
  if (RAND_bytes(secret, sizeof(secret)) != 1) {
    return absl::InternalError("the OS's random source failed");
  }
  const std::string token = absl::StrCat(
      "objmem_", absl::BytesToHexString(std::string(
                     reinterpret_cast<const char*>(secret), sizeof(secret))));
  std::lock_guard lock(mutex_);
  if (absl::Status inserted = Insert(
          {Sha256Hex(token),
           Credential{std::string(robot_id), std::string(role)}, UnixMicros()});
      !inserted.ok()) {
    return inserted;
  }
  loaded_ = false;  // a connection's own commits may leave Version() as is
  return token;
}

absl::StatusOr<int64_t> TokenStore::Revoke(std::string_view robot_id) {
  std::lock_guard lock(mutex_);
  absl::StatusOr<int64_t> revoked = Delete(robot_id);
  if (!revoked.ok()) return revoked.status();
  loaded_ = false;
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
    records.push_back({token.credential.robot_id, token.credential.role,
                       token.created_unix_micros, token.sha256.substr(0, 12)});
  }
  return records;
}

absl::StatusOr<std::vector<TokenStore::StoredToken>> TokenStore::Export() {
  std::lock_guard lock(mutex_);
  return LoadAll();
}

absl::Status TokenStore::Import(const StoredToken& token) {
  std::lock_guard lock(mutex_);
  loaded_ = false;
  return Insert(token);
}

absl::Status TokenStore::ReloadIfChangedLocked() {
  absl::StatusOr<int64_t> version = Version();
  if (!version.ok()) return version.status();
  if (loaded_ && *version == version_) return absl::OkStatus();
  absl::StatusOr<std::vector<StoredToken>> tokens = LoadAll();
  if (!tokens.ok()) return tokens.status();
  std::unordered_map<std::string, Credential> loaded;
  for (StoredToken& token : *tokens) {
    loaded[token.sha256] = std::move(token.credential);
  }
  by_sha256_ = std::move(loaded);
  version_ = *version;
  loaded_ = true;
  return absl::OkStatus();
}

absl::StatusOr<Credential> TokenStore::Authenticate(std::string_view token) {
  const std::string sha256 = Sha256Hex(token);
  std::lock_guard lock(mutex_);
  if (absl::Status reloaded = ReloadIfChangedLocked(); !reloaded.ok()) {
    // Out of touch with the database: go on with the tokens last read.
    if (!absl::IsUnavailable(reloaded) || by_sha256_.empty()) return reloaded;
  }
  auto it = by_sha256_.find(sha256);
  if (it == by_sha256_.end()) {
    return absl::UnauthenticatedError("the bearer token is unknown or revoked");
  }
  return it->second;
}

}  // namespace objmem::storage
