#include "storage/postgres_token_store.h"

#include "absl/strings/str_cat.h"
#include "storage/postgres_audit_trail.h"
#include "storage/postgres_memory_store.h"
namespace objmem::storage {
namespace {

constexpr std::string_view kBumpVersion =
    "UPDATE meta SET value = (value::bigint + 1)::text "
    "WHERE key = 'tokens_version'";

}  // namespace

absl::StatusOr<std::unique_ptr<PostgresTokenStore>> PostgresTokenStore::Open(
    const PostgresAddress& address, std::chrono::milliseconds timeout,
    const std::string& replica_id) {
  absl::StatusOr<std::unique_ptr<PostgresConnection>> db =
      PostgresMemoryStore::ConnectTable(address, timeout, "tokens");
  if (!db.ok()) return db.status();
  return std::unique_ptr<PostgresTokenStore>(
      new PostgresTokenStore(*std::move(db), replica_id));
}

absl::Status PostgresTokenStore::Insert(const StoredToken& token,
                                        const AuditRecord* audit) {
  return InPostgresTransaction(*db_, [&]() -> absl::Status {
    absl::StatusOr<PostgresResult> inserted = db_->Query(
        "INSERT INTO tokens(sha256, robot_id, role, created_unix_micros, "
        "last_used_unix_micros, expires_unix_micros, max_calls_in_flight, "
        "max_millicalls_per_second) VALUES ($1, $2, $3, $4, $5, $6, $7, $8)",
        PostgresParams()
            .Text(token.sha256)
            .Text(token.credential.robot_id)
            .Text(token.credential.role)
            .Int(token.created_unix_micros)
            .Int(token.last_used_unix_micros)
            .Int(token.expires_unix_micros)
            .Int(ColumnsOf(token.credential.limits).max_calls_in_flight)
            .Int(ColumnsOf(token.credential.limits).max_millicalls_per_second));
    if (!inserted.ok()) return inserted.status();
    if (audit != nullptr) {
      PostgresStatement audited = AuditStatement({audit, 1});
      absl::StatusOr<PostgresResult> recorded =
          db_->Query(audited.sql, std::move(audited.params));
      if (!recorded.ok()) return recorded.status();
    }
    return db_->Execute(kBumpVersion);
  });
}

absl::StatusOr<int64_t> PostgresTokenStore::Delete(std::string_view robot_id,
                                                   AuditRecord audit) {
  int64_t deleted = 0;
  absl::Status done = InPostgresTransaction(*db_, [&]() -> absl::Status {
    absl::StatusOr<PostgresResult> removed =
        db_->Query("DELETE FROM tokens WHERE robot_id = $1",
                   PostgresParams().Text(robot_id));
    if (!removed.ok()) return removed.status();
    deleted = removed->affected();
    if (deleted > 0) {
      audit.count = deleted;
      PostgresStatement audited = AuditStatement({&audit, 1});
      absl::StatusOr<PostgresResult> recorded =
          db_->Query(audited.sql, std::move(audited.params));
      if (!recorded.ok()) return recorded.status();
    }
    return db_->Execute(kBumpVersion);
  });
  if (!done.ok()) return done;
  return deleted;
}

absl::Status PostgresTokenStore::Touch(const std::string& sha256,
                                       int64_t unix_micros) {
  return db_
      ->Query(
          "UPDATE tokens SET last_used_unix_micros = "
          "GREATEST(last_used_unix_micros, $2) WHERE sha256 = $1",
          PostgresParams().Text(sha256).Int(unix_micros))
      .status();
}

absl::StatusOr<std::vector<TokenStore::StoredToken>>
PostgresTokenStore::LoadAll() {
  absl::StatusOr<PostgresResult> rows = db_->Query(
      "SELECT sha256, robot_id, role, created_unix_micros, "
      "last_used_unix_micros, expires_unix_micros, max_calls_in_flight, "
      "max_millicalls_per_second FROM tokens ORDER BY "
      "robot_id, created_unix_micros");
  if (!rows.ok()) return rows.status();
  std::vector<StoredToken> tokens;
  for (int r = 0; r < rows->rows(); ++r) {
    absl::StatusOr<int64_t> created = rows->Int(r, 3);
    if (!created.ok()) return created.status();
    absl::StatusOr<int64_t> last_used = rows->Int(r, 4);
    if (!last_used.ok()) return last_used.status();
    absl::StatusOr<int64_t> expires = rows->Int(r, 5);
    if (!expires.ok()) return expires.status();
    absl::StatusOr<int64_t> in_flight = rows->Int(r, 6);
    if (!in_flight.ok()) return in_flight.status();
    absl::StatusOr<int64_t> millicalls = rows->Int(r, 7);
    if (!millicalls.ok()) return millicalls.status();
    tokens.push_back({std::string(rows->Bytes(r, 0)),
                      Credential{std::string(rows->Bytes(r, 1)),
                                 std::string(rows->Bytes(r, 2)), "",
                                 LimitsOf({*in_flight, *millicalls})},
                      *created, *last_used, *expires});
  }
  return tokens;
}

absl::StatusOr<int64_t> PostgresTokenStore::Version() {
  absl::StatusOr<PostgresResult> rows =
      db_->Query("SELECT value::bigint FROM meta WHERE key = 'tokens_version'");
  if (!rows.ok()) return rows.status();
  if (rows->rows() == 0) return 0;
  return rows->Int(0, 0);
}

}  // namespace objmem::storage
