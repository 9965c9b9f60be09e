#include "storage/review_queue.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "absl/strings/str_cat.h"

namespace objmem::storage {
namespace {

template <typename T>
void Append(std::vector<uint8_t>& bytes, T value) {
  uint8_t raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  bytes.insert(bytes.end(), raw, raw + sizeof(T));
}

template <typename T>
bool Take(std::span<const uint8_t>& bytes, T& value) {
  if (bytes.size() < sizeof(T)) return false;
  std::memcpy(&value, bytes.data(), sizeof(T));
  bytes = bytes.subspan(sizeof(T));
  return true;
}

}  // namespace

std::string_view ReviewReasonName(ReviewReason reason) {
  switch (reason) {
    case ReviewReason::kSmallMargin:
      return "small-margin";
    case ReviewReason::kUnknown:
      return "unknown";
    case ReviewReason::kTrackDisagrees:
      return "track-disagrees";
  }
  return "invalid";
}

std::string_view ReviewActionName(ReviewAction action) {
  switch (action) {
    case ReviewAction::kPending:
      return "pending";
    case ReviewAction::kConfirm:
      return "confirm";
    case ReviewAction::kCorrect:
      return "correct";
    case ReviewAction::kSkip:
      return "skip";
  }
  return "invalid";
}

absl::StatusOr<double> ReviewQueue::Offer(std::span<const ReviewEntry> entries,
                                          int capacity) {
  std::lock_guard lock(mutex_);
  return Insert(entries, capacity);
}

absl::StatusOr<std::vector<ReviewEntry>> ReviewQueue::List(
    const ReviewQuery& query) {
  if (query.limit < 1 || query.limit > kMaxReviewLimit) {
    return absl::InvalidArgumentError(absl::StrCat(
        "limit is ", query.limit, "; it must be 1 to ", kMaxReviewLimit));
  }
  std::lock_guard lock(mutex_);
  return Select(query);
}

absl::StatusOr<ReviewEntry> ReviewQueue::Get(int64_t id) {
  absl::StatusOr<std::optional<ReviewEntry>> entry;
  {
    std::lock_guard lock(mutex_);
    entry = SelectOne(id);
  }
  if (!entry.ok()) return entry.status();
  if (!*entry) {
    return absl::NotFoundError(
        absl::StrCat("review entry ", id,
                     " is not in the queue (answered long ago, or "
                     "made way for more useful ones)"));
  }
  return **std::move(entry);
}

absl::Status ReviewQueue::Skip(const ReviewAnswer& answer) {
  absl::StatusOr<bool> marked;
  {
    std::lock_guard lock(mutex_);
    marked = MarkAnswered(answer);
  }
  if (!marked.ok()) return marked.status();
  if (*marked) return absl::OkStatus();
  absl::StatusOr<ReviewEntry> entry = Get(answer.entry_id);
  if (!entry.ok()) return entry.status();
  return AnsweredAlready(*entry);
}

absl::Status ReviewQueue::AnsweredAlready(const ReviewEntry& entry) {
  std::string how(ReviewActionName(entry.action));
  if (!entry.answered_label.empty()) {
    absl::StrAppend(&how, " as ", entry.answered_label);
  }
  std::string who = entry.answered_by.robot_id;
  if (!entry.answered_by.token_id.empty()) {
    absl::StrAppend(&who, " with token ", entry.answered_by.token_id);
  }
  return absl::FailedPreconditionError(
      absl::StrCat("review entry ", entry.id, " was answered already (", how,
                   ") by robot ", who, "; nothing was taught again"));
}

std::vector<uint8_t> ReviewQueue::EncodeNeighbours(
    std::span<const ReviewNeighbour> neighbours) {
  std::vector<uint8_t> bytes;
  for (const ReviewNeighbour& neighbour : neighbours) {
    Append<int64_t>(bytes, neighbour.id);
    Append<float>(bytes, neighbour.distance);
    const size_t length = std::min<size_t>(
        neighbour.label.size(), std::numeric_limits<uint16_t>::max());
    Append<uint16_t>(bytes, static_cast<uint16_t>(length));
    bytes.insert(bytes.end(), neighbour.label.begin(),
                 neighbour.label.begin() + static_cast<ptrdiff_t>(length));
  }
  return bytes;
}

absl::StatusOr<std::vector<ReviewNeighbour>> ReviewQueue::DecodeNeighbours(
    std::span<const uint8_t> bytes) {
  std::vector<ReviewNeighbour> neighbours;
  while (!bytes.empty()) {
    ReviewNeighbour& neighbour = neighbours.emplace_back();
    uint16_t length = 0;
    if (!Take(bytes, neighbour.id) || !Take(bytes, neighbour.distance) ||
        !Take(bytes, length) || bytes.size() < length) {
      return absl::FailedPreconditionError(
          "column neighbours ends inside a neighbour (corrupt database)");
    }
    neighbour.label.assign(bytes.begin(), bytes.begin() + length);
    bytes = bytes.subspan(length);
  }
  return neighbours;
}

absl::Status ReviewQueue::DecodeCodes(int64_t reason, int64_t action,
                                      ReviewEntry& entry) {
  if (reason < 0 ||
      reason > static_cast<int64_t>(ReviewReason::kTrackDisagrees) ||
      action < 0 || action > static_cast<int64_t>(ReviewAction::kSkip)) {
    return absl::FailedPreconditionError(
        absl::StrCat("review entry ", entry.id, " has reason ", reason,
                     " and action ", action, " (corrupt database)"));
  }
  entry.reason = static_cast<ReviewReason>(reason);
  entry.action = static_cast<ReviewAction>(action);
  return absl::OkStatus();
}

int64_t ReviewQueue::UsefulnessPpm(double usefulness) {
  return std::llround(std::clamp(usefulness, 0.0, 1.0) * 1e6);
}

}  // namespace objmem::storage
