#include "storage/postgres_review_queue.h"

#include "absl/strings/str_cat.h"
#include "storage/instance_codec.h"
#include "storage/postgres_memory_store.h"

namespace objmem::storage {
namespace {

// Row r of kReviewColumns (and the cloud's two after them, `with_cloud`).
absl::StatusOr<ReviewEntry> EntryOf(const PostgresResult& rows, int r,
                                    bool with_cloud) {
  ReviewEntry entry;
  int64_t reason = 0, action = 0, usefulness = 0;
  for (auto [column, to] : {std::pair{0, &entry.id},
                            {1, &entry.unix_micros},
                            {4, &reason},
                            {5, &usefulness},
                            {9, &entry.point_count},
                            {10, &action},
                            {14, &entry.answered_unix_micros},
                            {15, &entry.instance_id}}) {
    absl::StatusOr<int64_t> value = rows.Int(r, column);
    if (!value.ok()) return value.status();
    *to = *value;
  }
  if (absl::Status decoded = ReviewQueue::DecodeCodes(reason, action, entry);
      !decoded.ok()) {
    return decoded;
  }
  entry.usefulness = ReviewQueue::UsefulnessOf(usefulness);
  entry.robot_id = std::string(rows.Bytes(r, 2));
  entry.replica_id = std::string(rows.Bytes(r, 3));
  entry.label = std::string(rows.Bytes(r, 6));
  absl::StatusOr<std::vector<ReviewNeighbour>> neighbours =
      ReviewQueue::DecodeNeighbours(AsBytes(rows.Bytes(r, 7)));
  if (!neighbours.ok()) return neighbours.status();
  entry.neighbours = *std::move(neighbours);
  entry.key = std::string(rows.Bytes(r, 8));
  entry.answered_label = std::string(rows.Bytes(r, 11));
  entry.answered_by = {std::string(rows.Bytes(r, 12)),
                       std::string(rows.Bytes(r, 13))};
  if (with_cloud) {
    absl::StatusOr<PointCloud> cloud =
        DecodeCloud(AsBytes(rows.Bytes(r, 16)), AsBytes(rows.Bytes(r, 17)));
    if (!cloud.ok()) return cloud.status();
    entry.cloud = *std::move(cloud);
  }
  return entry;
}

}  // namespace

PostgresStatement AnswerReviewStatement(const ReviewAnswer& answer,
                                        InstanceId instance) {
  PostgresStatement statement;
  statement.sql = "SELECT objmem_answer_review($1, $2, $3, $4, $5, $6, $7)";
  statement.params.Int(answer.entry_id)
      .Int(static_cast<int64_t>(answer.action))
      .Text(answer.label)
      .Text(answer.requester.robot_id)
      .Text(answer.requester.token_id)
      .Int(answer.unix_micros)
      .Int(instance);
  return statement;
}

absl::StatusOr<std::unique_ptr<PostgresReviewQueue>> PostgresReviewQueue::Open(
    const PostgresAddress& address, std::chrono::milliseconds timeout) {
  absl::StatusOr<std::unique_ptr<PostgresConnection>> db =
      PostgresMemoryStore::ConnectTable(address, timeout, "review");
  if (!db.ok()) return db.status();
  return std::unique_ptr<PostgresReviewQueue>(
      new PostgresReviewQueue(*std::move(db)));
}

absl::StatusOr<double> PostgresReviewQueue::Insert(
    std::span<const ReviewEntry> entries, int capacity) {
  std::vector<PostgresStatement> statements;
  for (const ReviewEntry& entry : entries) {
    statements.push_back(
        {kReviewUpsert,
         PostgresParams()
             .Int(entry.unix_micros)
             .Text(entry.robot_id)
             .Text(entry.replica_id)
             .Int(static_cast<int64_t>(entry.reason))
             .Int(UsefulnessPpm(entry.usefulness))
             .Text(entry.label)
             .Bytes(EncodeNeighbours(entry.neighbours))
             .Text(entry.key)
             .Int(static_cast<int64_t>(entry.cloud.size()))
             .Bytes(AsBytes(std::span<const float>(entry.cloud.xyz)))
             .Bytes(std::span<const uint8_t>(entry.cloud.rgb))});
  }
  statements.push_back(
      {"DELETE FROM review WHERE id IN (SELECT id FROM review WHERE "
       "action = 0 ORDER BY usefulness_ppm DESC, id DESC OFFSET $1)",
       PostgresParams().Int(capacity)});
  statements.push_back(
      {"DELETE FROM review WHERE id IN (SELECT id FROM review WHERE "
       "action <> 0 ORDER BY answered_unix_micros DESC, id DESC OFFSET $1)",
       PostgresParams().Int(capacity)});
  statements.push_back({kReviewFloor, PostgresParams()});
  absl::StatusOr<std::vector<PostgresResult>> results =
      db_->Transaction(statements);
  if (!results.ok()) return results.status();
  const PostgresResult& floor = results->back();
  absl::StatusOr<int64_t> pending = floor.Int(0, 0);
  if (!pending.ok()) return pending.status();
  absl::StatusOr<int64_t> least = floor.Int(0, 1);
  if (!least.ok()) return least.status();
  return *pending >= capacity ? UsefulnessOf(*least) : 0.0;
}

absl::StatusOr<std::vector<ReviewEntry>> PostgresReviewQueue::Select(
    const ReviewQuery& query) {
  absl::StatusOr<PostgresResult> rows = db_->Query(
      absl::StrCat("SELECT ", kReviewColumns, " FROM review WHERE ",
                   query.answered
                       ? "action <> 0 ORDER BY answered_unix_micros DESC, "
                         "id DESC"
                       : "action = 0 ORDER BY usefulness_ppm DESC, id",
                   " LIMIT $1"),
      PostgresParams().Int(query.limit));
  if (!rows.ok()) return rows.status();
  std::vector<ReviewEntry> entries;
  for (int r = 0; r < rows->rows(); ++r) {
    absl::StatusOr<ReviewEntry> entry = EntryOf(*rows, r, false);
    if (!entry.ok()) return entry.status();
    entries.push_back(*std::move(entry));
  }
  return entries;
}

absl::StatusOr<std::optional<ReviewEntry>> PostgresReviewQueue::SelectOne(
    int64_t id) {
  absl::StatusOr<PostgresResult> rows = db_->Query(
      absl::StrCat("SELECT ", kReviewColumns,
                   ", cloud_xyz, cloud_rgb FROM review WHERE id = $1"),
      PostgresParams().Int(id));
  if (!rows.ok()) return rows.status();
  if (rows->rows() == 0) return std::nullopt;
  absl::StatusOr<ReviewEntry> entry = EntryOf(*rows, 0, true);
  if (!entry.ok()) return entry.status();
  return *std::move(entry);
}

absl::StatusOr<bool> PostgresReviewQueue::MarkAnswered(
    const ReviewAnswer& answer) {
  // objmem_answer_review refuses an entry that is not pending (SQLSTATE
  // 23514), the only refusal it has: that is a false here.
  PostgresStatement statement = AnswerReviewStatement(answer, 0);
  absl::StatusOr<PostgresResult> answered =
      db_->Query(statement.sql, std::move(statement.params));
  if (absl::IsFailedPrecondition(answered.status())) return false;
  if (!answered.ok()) return answered.status();
  return true;
}

}  // namespace objmem::storage
