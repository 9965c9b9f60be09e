#ifndef OBJMEM_STORAGE_POSTGRES_REVIEW_QUEUE_H_
#define OBJMEM_STORAGE_POSTGRES_REVIEW_QUEUE_H_

#include <chrono>
#include <memory>

#include "storage/postgres_connection.h"
#include "storage/review_queue.h"

namespace objmem::storage {

// The review table, as PostgresMemoryStore's schema upgrade 5 -> 6 makes
// it (the same columns and indexes as SQLite's kSqliteReviewTable), and
// objmem_answer_review, which marks a pending entry answered or fails with
// SQLSTATE 23514 (FailedPrecondition) when it is not pending.
inline constexpr const char* kPostgresReviewTable =
    "CREATE TABLE review ("
    "  id bigint GENERATED ALWAYS AS IDENTITY PRIMARY KEY,"
    "  unix_micros bigint NOT NULL,"
    "  robot_id text NOT NULL,"
    "  replica_id text NOT NULL,"
    "  reason smallint NOT NULL,"  // ReviewReason
    "  usefulness_ppm bigint NOT NULL,"
    "  label text NOT NULL,"
    "  neighbours bytea NOT NULL,"  // ReviewQueue::EncodeNeighbours
    "  key text NOT NULL,"
    "  point_count bigint NOT NULL,"
    "  cloud_xyz bytea NOT NULL,"
    "  cloud_rgb bytea NOT NULL,"
    "  action smallint NOT NULL DEFAULT 0,"  // ReviewAction
    "  answered_label text NOT NULL DEFAULT '',"
    "  answered_robot_id text NOT NULL DEFAULT '',"
    "  answered_token_id text NOT NULL DEFAULT '',"
    "  answered_unix_micros bigint NOT NULL DEFAULT 0,"
    "  instance_id bigint NOT NULL DEFAULT 0);"
    "CREATE UNIQUE INDEX review_pending_key ON review(key) WHERE action = 0;"
    "CREATE INDEX review_pending ON review(usefulness_ppm, id) "
    "  WHERE action = 0;"
    "CREATE INDEX review_answered ON review(answered_unix_micros) "
    "  WHERE action <> 0;"
    "CREATE FUNCTION objmem_answer_review(bigint, smallint, text, text, text,"
    "  bigint, bigint) RETURNS bigint LANGUAGE plpgsql AS $$ BEGIN"
    "  UPDATE review SET action = $2, answered_label = $3,"
    "    answered_robot_id = $4, answered_token_id = $5,"
    "    answered_unix_micros = $6, instance_id = $7"
    "    WHERE id = $1 AND action = 0;"
    "  IF NOT FOUND THEN"
    "    RAISE EXCEPTION 'review entry % is no longer pending', $1"
    "      USING ERRCODE = 'check_violation';"
    "  END IF;"
    "  RETURN $1;"
    "END $$;";

// The statement that answers `answer` in a pipelined transaction (the
// memory store's commit of the instance it teaches: `instance`).
PostgresStatement AnswerReviewStatement(const ReviewAnswer& answer,
                                        InstanceId instance);

// The fleet's review queue in the shared PostgreSQL database, on a
// connection of its own.
class PostgresReviewQueue final : public ReviewQueue {
 public:
  // The memory's schema holds the review table, so PostgresMemoryStore::Open
  // must have upgraded the database first (OpenStorage does):
  // FailedPrecondition saying so when it has not. Unavailable naming the
  // host when the database does not answer within `timeout`.
  static absl::StatusOr<std::unique_ptr<PostgresReviewQueue>> Open(
      const PostgresAddress& address, std::chrono::milliseconds timeout);

 private:
  explicit PostgresReviewQueue(std::unique_ptr<PostgresConnection> db)
      : db_(std::move(db)) {}
  absl::StatusOr<double> Insert(std::span<const ReviewEntry> entries,
                                int capacity) override;
  absl::StatusOr<std::vector<ReviewEntry>> Select(
      const ReviewQuery& query) override;
  absl::StatusOr<std::optional<ReviewEntry>> SelectOne(int64_t id) override;
  absl::StatusOr<bool> MarkAnswered(const ReviewAnswer& answer) override;

  std::unique_ptr<PostgresConnection> db_;
};

}  // namespace objmem::storage

#endif  // OBJMEM_STORAGE_POSTGRES_REVIEW_QUEUE_H_
