#ifndef OBJMEM_STORAGE_REVIEW_QUEUE_H_
#define OBJMEM_STORAGE_REVIEW_QUEUE_H_

#include <cstdint>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "cloud/point_cloud.h"
#include "memory/instance.h"
#include "storage/audit_trail.h"

namespace objmem::storage {

// Why an answer is worth a person's look.
enum class ReviewReason {
  kSmallMargin = 0,     // the two nearest categories lie close
  kUnknown = 1,         // nothing was near enough: "unknown"
  kTrackDisagrees = 2,  // a track's views voted for different categories
};
// "small-margin", "unknown", "track-disagrees".
std::string_view ReviewReasonName(ReviewReason reason);

// How a reviewer answered an entry.
enum class ReviewAction {
  kPending = 0,  // not answered yet
  kConfirm = 1,  // the answer was right: its view is taught under it
  kCorrect = 2,  // it was wrong: its view is taught under the reviewer's
  kSkip = 3,     // no answer: nothing is taught
};
// "pending", "confirm", "correct", "skip".
std::string_view ReviewActionName(ReviewAction action);

struct ReviewNeighbour {
  InstanceId id = 0;
  std::string label = "";
  float distance = 0;
};

// One answer the fleet gave that a person should look at.
struct ReviewEntry {
  int64_t id = 0;  // the store's, rising
  int64_t unix_micros = 0;
  std::string robot_id = "";  // who was answered
  std::string replica_id = "";
  ReviewReason reason = ReviewReason::kSmallMargin;
  // How much a reviewer's answer is expected to teach, in [0, 1]: the
  // queue keeps and offers the most useful first (see the server's
  // ReviewCollector for how it is measured).
  double usefulness = 0;
  std::string label = "";  // the answer given ("" for unknown)
  std::vector<ReviewNeighbour> neighbours = {};  // nearest first
  // Entries of one key are one question (the same answer between the same
  // nearest instances): the queue keeps the most useful of them only.
  std::string key = "";
  PointCloud cloud = {};  // the view (List leaves it empty)
  int64_t point_count = 0;

  // Once answered.
  ReviewAction action = ReviewAction::kPending;
  std::string answered_label = "";  // the category taught ("" for skip)
  Requester answered_by = {};
  int64_t answered_unix_micros = 0;
  InstanceId instance_id = 0;  // the instance taught (0 for skip)
};

// How a reviewer answers an entry, committed with what it teaches.
struct ReviewAnswer {
  int64_t entry_id = 0;
  ReviewAction action = ReviewAction::kSkip;
  std::string label = "";
  Requester requester = {};
  int64_t unix_micros = 0;
};

// The review table's columns as both backends read an entry, in order
// (the cloud's two come after them where the entry has its view).
inline constexpr const char* kReviewColumns =
    "id, unix_micros, robot_id, replica_id, reason, usefulness_ppm, label, "
    "neighbours, key, point_count, action, answered_label, "
    "answered_robot_id, answered_token_id, answered_unix_micros, instance_id";

// Offer's SQL, the same in both backends (SQLite numbers $1 to $11 in the
// order they first appear, as PostgreSQL does): an entry inserted, or
// replacing the pending one of its key when more useful (kept otherwise);
// then the pending count and the least usefulness among them.
inline constexpr const char* kReviewUpsert =
    "INSERT INTO review(unix_micros, robot_id, replica_id, reason, "
    "usefulness_ppm, label, neighbours, key, point_count, cloud_xyz, "
    "cloud_rgb) VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11) "
    "ON CONFLICT (key) WHERE action = 0 DO UPDATE SET "
    "unix_micros = excluded.unix_micros, robot_id = excluded.robot_id, "
    "replica_id = excluded.replica_id, reason = excluded.reason, "
    "usefulness_ppm = excluded.usefulness_ppm, label = excluded.label, "
    "neighbours = excluded.neighbours, point_count = excluded.point_count, "
    "cloud_xyz = excluded.cloud_xyz, cloud_rgb = excluded.cloud_rgb "
    "WHERE review.usefulness_ppm < excluded.usefulness_ppm";
inline constexpr const char* kReviewFloor =
    "SELECT count(*), coalesce(min(usefulness_ppm), 0) FROM review "
    "WHERE action = 0";

struct ReviewQuery {
  // false: the pending entries, most useful first; true: the answered,
  // latest answer first.
  bool answered = false;
  int limit = 20;  // 1 to kMaxReviewLimit
};
inline constexpr int kMaxReviewLimit = 100;

// The review queue of one memory, in its database (table review): the
// fleet's, when the database is PostgreSQL, so any replica serves it. It
// holds at most `capacity` pending entries (the least useful leave first)
// and as many answered ones (the oldest answers leave first), so that a
// second reviewer learns who answered before.
//
// A Confirm or Correct is answered by the memory store, in the commit of
// the instance it teaches (Insertion::answers), so a view is taught once
// however many reviewers answer at once; a Skip is answered here.
//
// Thread-safe: calls are serialized on the store's own connection. Errors
// are the backend's (Unavailable, ResourceExhausted, FailedPrecondition for
// a corrupt row), and NotFound / FailedPrecondition as each call says.
class ReviewQueue {
 public:
  virtual ~ReviewQueue() = default;
  ReviewQueue(const ReviewQueue&) = delete;
  ReviewQueue& operator=(const ReviewQueue&) = delete;

  // Adds the entries (ids and times as given are ignored: the store gives
  // the ids) in one transaction: an entry whose key a pending one has
  // replaces it when more useful and is dropped otherwise; then the queue
  // is trimmed to `capacity`. Returns the usefulness an entry needs to
  // stay in the queue: the least useful pending one's when full, else 0.
  absl::StatusOr<double> Offer(std::span<const ReviewEntry> entries,
                               int capacity);
  absl::StatusOr<std::vector<ReviewEntry>> List(const ReviewQuery& query);
  // The entry with its cloud; NotFound when the queue has no such entry.
  absl::StatusOr<ReviewEntry> Get(int64_t id);
  // Answers a pending entry with kSkip: NotFound, or FailedPrecondition
  // naming who answered it when it is answered already.
  absl::Status Skip(const ReviewAnswer& answer);

  // FailedPrecondition saying who answered `entry` and how (an entry Get
  // returned answered, or whose answer lost a race).
  static absl::Status AnsweredAlready(const ReviewEntry& entry);

  // How both backends keep the neighbours: one column of (int64 id, float32
  // distance, uint16 label length, label bytes) in host order.
  static std::vector<uint8_t> EncodeNeighbours(
      std::span<const ReviewNeighbour> neighbours);
  // FailedPrecondition (corrupt database) for bytes that do not parse.
  static absl::StatusOr<std::vector<ReviewNeighbour>> DecodeNeighbours(
      std::span<const uint8_t> bytes);
  // Sets entry.reason and entry.action from their stored codes;
  // FailedPrecondition (corrupt database) for codes out of range.
  static absl::Status DecodeCodes(int64_t reason, int64_t action,
                                  ReviewEntry& entry);
  // How both keep a usefulness: in millionths, an integer (so that both
  // order and compare it alike).
  static int64_t UsefulnessPpm(double usefulness);
  static double UsefulnessOf(int64_t ppm) { return ppm / 1e6; }

 protected:
  ReviewQueue() = default;

  // The backend's parts; called with the queue's mutex held.
  virtual absl::StatusOr<double> Insert(std::span<const ReviewEntry> entries,
                                        int capacity) = 0;
  virtual absl::StatusOr<std::vector<ReviewEntry>> Select(
      const ReviewQuery& query) = 0;
  virtual absl::StatusOr<std::optional<ReviewEntry>> SelectOne(int64_t id) = 0;
  // Marks the entry answered if pending; false when it was not.
  virtual absl::StatusOr<bool> MarkAnswered(const ReviewAnswer& answer) = 0;

 private:
  std::mutex mutex_;
};

}  // namespace objmem::storage

#endif  // OBJMEM_STORAGE_REVIEW_QUEUE_H_
