#include "storage/sqlite_audit_trail.h"

#include "absl/strings/str_cat.h"
#include "storage/sqlite_memory_store.h"

namespace objmem::storage {

absl::StatusOr<SqliteAuditWriter> SqliteAuditWriter::Prepare(
    SqliteDatabase& db) {
  absl::StatusOr<SqliteStatement> insert = SqliteStatement::Prepare(
      db,
      "INSERT INTO main.audit(unix_micros, robot_id, token_id, replica_id, "
      "action, target, role, instance_id, count, memory_version) "
      "VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, "
      "(SELECT COALESCE(MAX(position), 0) FROM main.changes))");
  if (!insert.ok()) return insert.status();
  return SqliteAuditWriter(*std::move(insert));
}

absl::Status SqliteAuditWriter::Append(const AuditRecord& record) {
  insert_.BindInt(1, record.unix_micros);
  insert_.BindText(2, record.requester.robot_id);
  insert_.BindText(3, record.requester.token_id);
  insert_.BindText(4, record.replica_id);
  insert_.BindInt(5, static_cast<int64_t>(record.action));
  insert_.BindText(6, record.target);
  insert_.BindText(7, record.role);
  insert_.BindInt(8, record.instance_id);
  insert_.BindInt(9, record.count);
  return insert_.Run();
}

absl::StatusOr<std::unique_ptr<SqliteAuditTrail>> SqliteAuditTrail::Open(
    const std::string& data_dir) {
  absl::StatusOr<std::unique_ptr<SqliteDatabase>> db =
      SqliteMemoryStore::OpenTable(data_dir, "audit");
  if (!db.ok()) return db.status();
  return std::unique_ptr<SqliteAuditTrail>(
      new SqliteAuditTrail(*std::move(db)));
}

absl::StatusOr<std::vector<AuditRecord>> SqliteAuditTrail::Select(
    const AuditQuery& query) {
  std::string sql =
      "SELECT id, unix_micros, robot_id, token_id, replica_id, action, "
      "target, role, instance_id, count, memory_version FROM audit "
      "WHERE unix_micros >= ?1";
  if (!query.robot_id.empty()) absl::StrAppend(&sql, " AND robot_id = ?2");
  if (query.before_id != 0) absl::StrAppend(&sql, " AND id < ?3");
  absl::StrAppend(&sql, " ORDER BY id DESC LIMIT ?4");
  absl::StatusOr<SqliteStatement> select = SqliteStatement::Prepare(*db_, sql);
  if (!select.ok()) return select.status();
  select->BindInt(1, query.since_unix_micros);
  if (!query.robot_id.empty()) select->BindText(2, query.robot_id);
  if (query.before_id != 0) select->BindInt(3, query.before_id);
  select->BindInt(4, query.limit);
  std::vector<AuditRecord> records;
  while (true) {
    absl::StatusOr<bool> row = select->Step();
    if (!row.ok()) return row.status();
    if (!*row) return records;
    const std::optional<AuditAction> action =
        AuditActionOf(select->ColumnInt(5));
    if (!action) {
      return absl::FailedPreconditionError(
          absl::StrCat("audit record ", select->ColumnInt(0), " has action ",
                       select->ColumnInt(5), " (corrupt database)"));
    }
    records.push_back({select->ColumnInt(0),
                       select->ColumnInt(1),
                       {select->ColumnText(2), select->ColumnText(3)},
                       select->ColumnText(4),
                       *action,
                       select->ColumnInt(9),
                       select->ColumnText(6),
                       select->ColumnInt(8),
                       select->ColumnText(7),
                       select->ColumnInt(10)});
  }
}

absl::StatusOr<int64_t> SqliteAuditTrail::DeleteBefore(
    int64_t cutoff_unix_micros, int limit) {
  absl::StatusOr<SqliteStatement> remove = SqliteStatement::Prepare(
      *db_,
      "DELETE FROM audit WHERE id IN (SELECT id FROM audit "
      "WHERE unix_micros < ?1 ORDER BY id LIMIT ?2)");
  if (!remove.ok()) return remove.status();
  remove->BindInt(1, cutoff_unix_micros);
  remove->BindInt(2, limit);
  if (absl::Status run = remove->Run(); !run.ok()) return run;
  return db_->Changes();
}

}  // namespace objmem::storage
