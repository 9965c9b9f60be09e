#include "storage/postgres_audit_trail.h"

#include "absl/strings/str_cat.h"
#include "storage/postgres_memory_store.h"

namespace objmem::storage {

PostgresStatement AuditStatement(std::span<const AuditRecord> records) {
  PostgresStatement statement;
  statement.sql =
      "INSERT INTO audit(unix_micros, robot_id, token_id, replica_id, "
      "action, target, role, instance_id, count, memory_version) "
      "SELECT r.unix_micros, r.robot_id, r.token_id, r.replica_id, r.action, "
      "r.target, r.role, r.instance_id, r.count, "
      "head.position - r.back FROM log_head head, (VALUES ";
  constexpr size_t kColumns = 10;
  const int64_t n = static_cast<int64_t>(records.size());
  for (int64_t i = 0; i < n; ++i) {
    const AuditRecord& record = records[i];
    const int64_t p = i * kColumns;
    absl::StrAppend(&statement.sql, i == 0 ? "(" : ", (", "$", p + 1,
                    "::bigint, $", p + 2, "::text, $", p + 3, "::text, $",
                    p + 4, "::text, $", p + 5, "::smallint, $", p + 6,
                    "::text, $", p + 7, "::text, $", p + 8, "::bigint, $",
                    p + 9, "::bigint, $", p + 10, "::bigint)");
    statement.params.Int(record.unix_micros)
        .Text(record.requester.robot_id)
        .Text(record.requester.token_id)
        .Text(record.replica_id)
        .Int(static_cast<int64_t>(record.action))
        .Text(record.target)
        .Text(record.role)
        .Int(record.instance_id)
        .Int(record.count)
        .Int(n - 1 - i);
  }
  absl::StrAppend(&statement.sql,
                  ") AS r(unix_micros, robot_id, token_id, replica_id, "
                  "action, target, role, instance_id, count, back)");
  return statement;
}

absl::StatusOr<std::unique_ptr<PostgresAuditTrail>> PostgresAuditTrail::Open(
    const PostgresAddress& address, std::chrono::milliseconds timeout) {
  absl::StatusOr<std::unique_ptr<PostgresConnection>> db =
      PostgresMemoryStore::ConnectTable(address, timeout, "audit");
  if (!db.ok()) return db.status();
  return std::unique_ptr<PostgresAuditTrail>(
      new PostgresAuditTrail(*std::move(db)));
}

absl::StatusOr<std::vector<AuditRecord>> PostgresAuditTrail::Select(
    const AuditQuery& query) {
  std::string sql =
      "SELECT id, unix_micros, robot_id, token_id, replica_id, action, "
      "target, role, instance_id, count, memory_version FROM audit "
      "WHERE unix_micros >= $1";
  PostgresParams params;
  params.Int(query.since_unix_micros);
  int next = 2;
  if (!query.robot_id.empty()) {
    absl::StrAppend(&sql, " AND robot_id = $", next++);
    params.Text(query.robot_id);
  }
  if (query.before_id != 0) {
    absl::StrAppend(&sql, " AND id < $", next++);
    params.Int(query.before_id);
  }
  absl::StrAppend(&sql, " ORDER BY id DESC LIMIT $", next);
  params.Int(query.limit);
  absl::StatusOr<PostgresResult> rows = db_->Query(sql, std::move(params));
  if (!rows.ok()) return rows.status();
  std::vector<AuditRecord> records;
  records.reserve(rows->rows());
  for (int r = 0; r < rows->rows(); ++r) {
    AuditRecord& record = records.emplace_back();
    record.requester.robot_id = std::string(rows->Bytes(r, 2));
    record.requester.token_id = std::string(rows->Bytes(r, 3));
    record.replica_id = std::string(rows->Bytes(r, 4));
    record.target = std::string(rows->Bytes(r, 6));
    record.role = std::string(rows->Bytes(r, 7));
    int64_t action = 0;
    for (auto [column, to] : {std::pair{0, &record.id},
                              {1, &record.unix_micros},
                              {5, &action},
                              {8, &record.instance_id},
                              {9, &record.count},
                              {10, &record.memory_version}}) {
      absl::StatusOr<int64_t> value = rows->Int(r, column);
      if (!value.ok()) return value.status();
      *to = *value;
    }
    const std::optional<AuditAction> named = AuditActionOf(action);
    if (!named) {
      return absl::FailedPreconditionError(
          absl::StrCat("audit record ", record.id, " has action ", action,
                       " (corrupt database)"));
    }
    record.action = *named;
  }
  return records;
}

absl::StatusOr<int64_t> PostgresAuditTrail::DeleteBefore(
    int64_t cutoff_unix_micros, int limit) {
  absl::StatusOr<PostgresResult> removed = db_->Query(
      "DELETE FROM audit WHERE id IN (SELECT id FROM audit "
      "WHERE unix_micros < $1 ORDER BY id LIMIT $2)",
      PostgresParams().Int(cutoff_unix_micros).Int(limit));
  if (!removed.ok()) return removed.status();
  return removed->affected();
}

}  // namespace objmem::storage
