#include "storage/sqlite_review_queue.h"

#include "absl/strings/str_cat.h"
#include "storage/instance_codec.h"
#include "storage/sqlite_memory_store.h"

namespace objmem::storage {
namespace {

// A row of kReviewColumns (and the cloud's two after them, `with_cloud`).
absl::StatusOr<ReviewEntry> EntryOf(const SqliteStatement& row,
                                    bool with_cloud) {
  ReviewEntry entry;
  entry.id = row.ColumnInt(0);
  entry.unix_micros = row.ColumnInt(1);
  entry.robot_id = row.ColumnText(2);
  entry.replica_id = row.ColumnText(3);
  const int64_t reason = row.ColumnInt(4);
  const int64_t action = row.ColumnInt(10);
  if (absl::Status decoded = ReviewQueue::DecodeCodes(reason, action, entry);
      !decoded.ok()) {
    return decoded;
  }
  entry.usefulness = ReviewQueue::UsefulnessOf(row.ColumnInt(5));
  entry.label = row.ColumnText(6);
  absl::StatusOr<std::vector<ReviewNeighbour>> neighbours =
      ReviewQueue::DecodeNeighbours(row.ColumnBlob(7));
  if (!neighbours.ok()) return neighbours.status();
  entry.neighbours = *std::move(neighbours);
  entry.key = row.ColumnText(8);
  entry.point_count = row.ColumnInt(9);
  entry.answered_label = row.ColumnText(11);
  entry.answered_by = {row.ColumnText(12), row.ColumnText(13)};
  entry.answered_unix_micros = row.ColumnInt(14);
  entry.instance_id = row.ColumnInt(15);
  if (with_cloud) {
    absl::StatusOr<PointCloud> cloud =
        DecodeCloud(row.ColumnBlob(16), row.ColumnBlob(17));
    if (!cloud.ok()) return cloud.status();
    entry.cloud = *std::move(cloud);
  }
  return entry;
}

}  // namespace

absl::StatusOr<bool> MarkReviewAnswered(SqliteDatabase& db,
                                        const ReviewAnswer& answer,
                                        InstanceId instance) {
  absl::StatusOr<SqliteStatement> update = SqliteStatement::Prepare(
      db,
      "UPDATE review SET action = ?2, answered_label = ?3, "
      "answered_robot_id = ?4, answered_token_id = ?5, "
      "answered_unix_micros = ?6, instance_id = ?7 "
      "WHERE id = ?1 AND action = 0");
  if (!update.ok()) return update.status();
  update->BindInt(1, answer.entry_id);
  update->BindInt(2, static_cast<int64_t>(answer.action));
  update->BindText(3, answer.label);
  update->BindText(4, answer.requester.robot_id);
  update->BindText(5, answer.requester.token_id);
  update->BindInt(6, answer.unix_micros);
  update->BindInt(7, instance);
  if (absl::Status run = update->Run(); !run.ok()) return run;
  return db.Changes() == 1;
}

absl::StatusOr<std::unique_ptr<SqliteReviewQueue>> SqliteReviewQueue::Open(
    const std::string& data_dir) {
  absl::StatusOr<std::unique_ptr<SqliteDatabase>> db =
      SqliteMemoryStore::OpenTable(data_dir, "review");
  if (!db.ok()) return db.status();
  return std::unique_ptr<SqliteReviewQueue>(
      new SqliteReviewQueue(*std::move(db)));
}

absl::StatusOr<double> SqliteReviewQueue::Insert(
    std::span<const ReviewEntry> entries, int capacity) {
  absl::StatusOr<SqliteTransaction> transaction =
      SqliteTransaction::Begin(*db_);
  if (!transaction.ok()) return transaction.status();
  absl::StatusOr<SqliteStatement> insert =
      SqliteStatement::Prepare(*db_, kReviewUpsert);
  if (!insert.ok()) return insert.status();
  for (const ReviewEntry& entry : entries) {
    insert->BindInt(1, entry.unix_micros);
    insert->BindText(2, entry.robot_id);
    insert->BindText(3, entry.replica_id);
    insert->BindInt(4, static_cast<int64_t>(entry.reason));
    insert->BindInt(5, UsefulnessPpm(entry.usefulness));
    insert->BindText(6, entry.label);
    insert->BindBlob(7, EncodeNeighbours(entry.neighbours));
    insert->BindText(8, entry.key);
    insert->BindInt(9, static_cast<int64_t>(entry.cloud.size()));
    insert->BindBlob(10, AsBytes(std::span<const float>(entry.cloud.xyz)));
    insert->BindBlob(11, std::span<const uint8_t>(entry.cloud.rgb));
    if (absl::Status run = insert->Run(); !run.ok()) return run;
  }
  if (absl::Status trimmed = Trim(false, capacity); !trimmed.ok()) {
    return trimmed;
  }
  if (absl::Status trimmed = Trim(true, capacity); !trimmed.ok()) {
    return trimmed;
  }
  absl::StatusOr<SqliteStatement> floor =
      SqliteStatement::Prepare(*db_, kReviewFloor);
  if (!floor.ok()) return floor.status();
  absl::StatusOr<bool> row = floor->Step();
  if (!row.ok()) return row.status();
  const double needed =
      floor->ColumnInt(0) >= capacity ? UsefulnessOf(floor->ColumnInt(1)) : 0.0;
  floor->Reset();
  if (absl::Status committed = transaction->Commit(); !committed.ok()) {
    return committed;
  }
  return needed;
}

absl::Status SqliteReviewQueue::Trim(bool answered, int capacity) {
  const std::string sql = absl::StrCat(
      "DELETE FROM review WHERE id IN (SELECT id FROM review WHERE ",
      answered ? "action <> 0 ORDER BY answered_unix_micros DESC, id DESC"
               : "action = 0 ORDER BY usefulness_ppm DESC, id DESC",
      " LIMIT -1 OFFSET ?1)");
  absl::StatusOr<SqliteStatement> trim = SqliteStatement::Prepare(*db_, sql);
  if (!trim.ok()) return trim.status();
  trim->BindInt(1, capacity);
  return trim->Run();
}

absl::StatusOr<std::vector<ReviewEntry>> SqliteReviewQueue::Select(
    const ReviewQuery& query) {
  absl::StatusOr<SqliteStatement> select = SqliteStatement::Prepare(
      *db_, absl::StrCat("SELECT ", kReviewColumns, " FROM review WHERE ",
                         query.answered
                             ? "action <> 0 ORDER BY answered_unix_micros "
                               "DESC, id DESC"
                             : "action = 0 ORDER BY usefulness_ppm DESC, id",
                         " LIMIT ?1"));
  if (!select.ok()) return select.status();
  select->BindInt(1, query.limit);
  std::vector<ReviewEntry> entries;
  while (true) {
    absl::StatusOr<bool> row = select->Step();
    if (!row.ok()) return row.status();
    if (!*row) return entries;
    absl::StatusOr<ReviewEntry> entry = EntryOf(*select, false);
    if (!entry.ok()) return entry.status();
    entries.push_back(*std::move(entry));
  }
}

absl::StatusOr<std::optional<ReviewEntry>> SqliteReviewQueue::SelectOne(
    int64_t id) {
  absl::StatusOr<SqliteStatement> select = SqliteStatement::Prepare(
      *db_, absl::StrCat("SELECT ", kReviewColumns,
                         ", cloud_xyz, cloud_rgb FROM review WHERE id = ?1"));
  if (!select.ok()) return select.status();
  select->BindInt(1, id);
  absl::StatusOr<bool> row = select->Step();
  if (!row.ok()) return row.status();
  if (!*row) return std::nullopt;
  absl::StatusOr<ReviewEntry> entry = EntryOf(*select, true);
  if (!entry.ok()) return entry.status();
  return *std::move(entry);
}

absl::StatusOr<bool> SqliteReviewQueue::MarkAnswered(
    const ReviewAnswer& answer) {
  return MarkReviewAnswered(*db_, answer, 0);
}

}  // namespace objmem::storage
