#ifndef OBJMEM_STORAGE_SQLITE_REVIEW_QUEUE_H_
#define OBJMEM_STORAGE_SQLITE_REVIEW_QUEUE_H_

#include <memory>
#include <string>

#include "storage/review_queue.h"
#include "storage/sqlite_database.h"

namespace objmem::storage {

// The review table, as SqliteMemoryStore's schema upgrade 8 -> 9 makes it.
// Pending entries (action 0) are read by usefulness and are one per key;
// answered ones by the time of their answer.
inline constexpr const char* kSqliteReviewTable =
    "CREATE TABLE review ("
    "  id INTEGER PRIMARY KEY,"
    "  unix_micros INTEGER NOT NULL,"
    "  robot_id TEXT NOT NULL,"
    "  replica_id TEXT NOT NULL,"
    "  reason INTEGER NOT NULL,"          // ReviewReason
    "  usefulness_ppm INTEGER NOT NULL,"  // millionths
    "  label TEXT NOT NULL,"
    "  neighbours BLOB NOT NULL,"  // ReviewQueue::EncodeNeighbours
    "  key TEXT NOT NULL,"
    "  point_count INTEGER NOT NULL,"
    "  cloud_xyz BLOB NOT NULL,"            // float32[3 * point_count]
    "  cloud_rgb BLOB NOT NULL,"            // uint8[3 * point_count] or empty
    "  action INTEGER NOT NULL DEFAULT 0,"  // ReviewAction
    "  answered_label TEXT NOT NULL DEFAULT '',"
    "  answered_robot_id TEXT NOT NULL DEFAULT '',"
    "  answered_token_id TEXT NOT NULL DEFAULT '',"
    "  answered_unix_micros INTEGER NOT NULL DEFAULT 0,"
    "  instance_id INTEGER NOT NULL DEFAULT 0);"
    "CREATE UNIQUE INDEX review_pending_key ON review(key) WHERE action = 0;"
    "CREATE INDEX review_pending ON review(usefulness_ppm, id) WHERE action = "
    "0;"
    "CREATE INDEX review_answered ON review(answered_unix_micros) "
    "  WHERE action <> 0;";

// Marks a pending entry answered, in `db`'s open transaction (a Skip's, or
// the memory store's commit of the instance a Confirm or Correct teaches:
// `instance`); false when the entry was not pending.
absl::StatusOr<bool> MarkReviewAnswered(SqliteDatabase& db,
                                        const ReviewAnswer& answer,
                                        InstanceId instance);

// The review queue in DIR/objmem.db, on a connection of its own.
class SqliteReviewQueue final : public ReviewQueue {
 public:
  // Opens DIR/objmem.db, whose schema SqliteMemoryStore::Open must have
  // upgraded first (OpenStorage does): FailedPrecondition saying so when it
  // has not. Errors otherwise as SqliteMemoryStore::Open.
  static absl::StatusOr<std::unique_ptr<SqliteReviewQueue>> Open(
      const std::string& data_dir);

 private:
  explicit SqliteReviewQueue(std::unique_ptr<SqliteDatabase> db)
      : db_(std::move(db)) {}
  absl::StatusOr<double> Insert(std::span<const ReviewEntry> entries,
                                int capacity) override;
  absl::StatusOr<std::vector<ReviewEntry>> Select(
      const ReviewQuery& query) override;
  absl::StatusOr<std::optional<ReviewEntry>> SelectOne(int64_t id) override;
  absl::StatusOr<bool> MarkAnswered(const ReviewAnswer& answer) override;
  // Removes the least useful pending (or oldest answered) rows beyond
  // `capacity`.
  absl::Status Trim(bool answered, int capacity);

  std::unique_ptr<SqliteDatabase> db_;
};

}  // namespace objmem::storage

#endif  // OBJMEM_STORAGE_SQLITE_REVIEW_QUEUE_H_
