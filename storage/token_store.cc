#include "storage/token_store.h"

#include <openssl/evp.h>
#include <openssl/rand.h>

#include <algorithm>
#include <chrono>
#include <filesystem>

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

int64_t NowMicros() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

absl::StatusOr<std::unique_ptr<TokenStore>> TokenStore::Open(
    const std::string& data_dir) {
  absl::StatusOr<std::unique_ptr<SqliteDatabase>> db = SqliteDatabase::Open(
      (std::filesystem::path(data_dir) / "objmem.db").string(),
      /*create=*/false);
  if (!db.ok()) return db.status();
  return std::unique_ptr<TokenStore>(new TokenStore(*std::move(db)));
}

TokenStore::TokenStore(std::unique_ptr<SqliteDatabase> db)
    : db_(std::move(db)) {}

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
  absl::StatusOr<SqliteStatement> insert = SqliteStatement::Prepare(
      *db_,
      "INSERT INTO tokens(sha256, robot_id, role, created_unix_micros) "
      "VALUES(?1, ?2, ?3, ?4)");
  if (!insert.ok()) return insert.status();
  insert->BindText(1, Sha256Hex(token));
  insert->BindText(2, robot_id);
  insert->BindText(3, role);
  insert->BindInt(4, NowMicros());
  if (absl::Status run = insert->Run(); !run.ok()) return run;
  data_version_ = -1;  // this connection's own commits leave it unchanged
  return token;
}

absl::StatusOr<int64_t> TokenStore::Revoke(std::string_view robot_id) {
  std::lock_guard lock(mutex_);
  absl::StatusOr<SqliteStatement> remove =
      SqliteStatement::Prepare(*db_, "DELETE FROM tokens WHERE robot_id = ?1");
  if (!remove.ok()) return remove.status();
  remove->BindText(1, robot_id);
  if (absl::Status run = remove->Run(); !run.ok()) return run;
  const int64_t revoked = db_->Changes();
  data_version_ = -1;
  if (revoked == 0) {
    return absl::NotFoundError(
        absl::StrCat("robot '", std::string(robot_id), "' has no token"));
  }
  return revoked;
}

absl::StatusOr<std::vector<TokenRecord>> TokenStore::List() {
  std::lock_guard lock(mutex_);
  absl::StatusOr<SqliteStatement> query = SqliteStatement::Prepare(
      *db_,
      "SELECT robot_id, role, created_unix_micros, sha256 FROM tokens "
      "ORDER BY robot_id, created_unix_micros");
  if (!query.ok()) return query.status();
  std::vector<TokenRecord> records;
  while (true) {
    absl::StatusOr<bool> row = query->Step();
    if (!row.ok()) return row.status();
    if (!*row) break;
    records.push_back({query->ColumnText(0), query->ColumnText(1),
                       query->ColumnInt(2),
                       query->ColumnText(3).substr(0, 12)});
  }
  return records;
}

absl::Status TokenStore::ReloadIfChangedLocked() {
  absl::StatusOr<SqliteStatement> version =
      SqliteStatement::Prepare(*db_, "PRAGMA data_version");
  if (!version.ok()) return version.status();
  absl::StatusOr<bool> row = version->Step();
  if (!row.ok()) return row.status();
  const int64_t current = version->ColumnInt(0);
  // data_version moves with other connections' commits; this connection's
  // own Add and Revoke set data_version_ to -1 instead.
  if (current == data_version_) return absl::OkStatus();
  absl::StatusOr<SqliteStatement> query = SqliteStatement::Prepare(
      *db_, "SELECT sha256, robot_id, role FROM tokens");
  if (!query.ok()) return query.status();
  std::unordered_map<std::string, Credential> loaded;
  while (true) {
    absl::StatusOr<bool> next = query->Step();
    if (!next.ok()) return next.status();
    if (!*next) break;
    loaded[query->ColumnText(0)] =
        Credential{query->ColumnText(1), query->ColumnText(2)};
  }
  by_sha256_ = std::move(loaded);
  data_version_ = current;
  return absl::OkStatus();
}

absl::StatusOr<Credential> TokenStore::Authenticate(std::string_view token) {
  const std::string sha256 = Sha256Hex(token);
  std::lock_guard lock(mutex_);
  if (absl::Status reloaded = ReloadIfChangedLocked(); !reloaded.ok()) {
    return reloaded;
  }
  auto it = by_sha256_.find(sha256);
  if (it == by_sha256_.end()) {
    return absl::UnauthenticatedError("the bearer token is unknown or revoked");
  }
  return it->second;
}

}  // namespace objmem::storage
