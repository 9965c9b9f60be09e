#include "storage/sqlite_token_store.h"

#include "absl/strings/str_cat.h"
#include "storage/sqlite_audit_trail.h"
#include "storage/sqlite_memory_store.h"

namespace objmem::storage {

absl::StatusOr<std::unique_ptr<SqliteTokenStore>> SqliteTokenStore::Open(
    const std::string& data_dir, const std::string& replica_id) {
  absl::StatusOr<std::unique_ptr<SqliteDatabase>> db =
      SqliteMemoryStore::OpenTable(data_dir, "tokens");
  if (!db.ok()) return db.status();
  return std::unique_ptr<SqliteTokenStore>(
      new SqliteTokenStore(*std::move(db), replica_id));
}

absl::Status SqliteTokenStore::Insert(const StoredToken& token,
                                      const AuditRecord* audit) {
  absl::StatusOr<SqliteTransaction> transaction =
      SqliteTransaction::Begin(*db_);
  if (!transaction.ok()) return transaction.status();
  absl::StatusOr<SqliteStatement> insert = SqliteStatement::Prepare(
      *db_,
      "INSERT INTO tokens(sha256, robot_id, role, created_unix_micros, "
      "last_used_unix_micros, expires_unix_micros, max_calls_in_flight, "
      "max_millicalls_per_second) VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)");
  if (!insert.ok()) return insert.status();
  insert->BindText(1, token.sha256);
  insert->BindText(2, token.credential.robot_id);
  insert->BindText(3, token.credential.role);
  insert->BindInt(4, token.created_unix_micros);
  insert->BindInt(5, token.last_used_unix_micros);
  insert->BindInt(6, token.expires_unix_micros);
  const LimitColumns limits = ColumnsOf(token.credential.limits);
  insert->BindInt(7, limits.max_calls_in_flight);
  insert->BindInt(8, limits.max_millicalls_per_second);
  if (absl::Status run = insert->Run(); !run.ok()) return run;
  if (audit != nullptr) {
    absl::StatusOr<SqliteAuditWriter> audit_writer =
        SqliteAuditWriter::Prepare(*db_);
    if (!audit_writer.ok()) return audit_writer.status();
    if (absl::Status audited = audit_writer->Append(*audit); !audited.ok()) {
      return audited;
    }
  }
  return transaction->Commit();
}

absl::Status SqliteTokenStore::Touch(const std::string& sha256,
                                     int64_t unix_micros) {
  absl::StatusOr<SqliteStatement> touch = SqliteStatement::Prepare(
      *db_,
      "UPDATE tokens SET last_used_unix_micros = "
      "MAX(last_used_unix_micros, ?2) WHERE sha256 = ?1");
  if (!touch.ok()) return touch.status();
  touch->BindText(1, sha256);
  touch->BindInt(2, unix_micros);
  return touch->Run();
}

absl::StatusOr<int64_t> SqliteTokenStore::Delete(std::string_view robot_id,
                                                 AuditRecord audit) {
  absl::StatusOr<SqliteTransaction> transaction =
      SqliteTransaction::Begin(*db_);
  if (!transaction.ok()) return transaction.status();
  absl::StatusOr<SqliteStatement> remove =
      SqliteStatement::Prepare(*db_, "DELETE FROM tokens WHERE robot_id = ?1");
  if (!remove.ok()) return remove.status();
  remove->BindText(1, robot_id);
  if (absl::Status run = remove->Run(); !run.ok()) return run;
  audit.count = db_->Changes();
  if (audit.count > 0) {
    absl::StatusOr<SqliteAuditWriter> audit_writer =
        SqliteAuditWriter::Prepare(*db_);
    if (!audit_writer.ok()) return audit_writer.status();
    if (absl::Status audited = audit_writer->Append(audit); !audited.ok()) {
      return audited;
    }
  }
  if (absl::Status committed = transaction->Commit(); !committed.ok()) {
    return committed;
  }
  return audit.count;
}

absl::StatusOr<std::vector<TokenStore::StoredToken>>
SqliteTokenStore::LoadAll() {
  absl::StatusOr<SqliteStatement> query = SqliteStatement::Prepare(
      *db_,
      "SELECT sha256, robot_id, role, created_unix_micros, "
      "last_used_unix_micros, expires_unix_micros, max_calls_in_flight, "
      "max_millicalls_per_second FROM tokens ORDER BY "
      "robot_id, created_unix_micros");
  if (!query.ok()) return query.status();
  std::vector<StoredToken> tokens;
  while (true) {
    absl::StatusOr<bool> row = query->Step();
    if (!row.ok()) return row.status();
    if (!*row) return tokens;
    tokens.push_back(
        {query->ColumnText(0),
         Credential{query->ColumnText(1), query->ColumnText(2), "",
                    LimitsOf({query->ColumnInt(6), query->ColumnInt(7)})},
         query->ColumnInt(3), query->ColumnInt(4), query->ColumnInt(5)});
  }
}

absl::StatusOr<int64_t> SqliteTokenStore::Version() {
  absl::StatusOr<SqliteStatement> version =
      SqliteStatement::Prepare(*db_, "PRAGMA data_version");
  if (!version.ok()) return version.status();
  absl::StatusOr<bool> row = version->Step();
  if (!row.ok()) return row.status();
  return version->ColumnInt(0);
}

}  // namespace objmem::storage
