#include "server/review_collector.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <limits>
#include <utility>

namespace objmem::server {

ReviewCollector::ReviewCollector(storage::ReviewQueue& queue,
                                 ReviewOptions options, std::string replica_id)
    : queue_(queue),
      options_(options),
      replica_id_(std::move(replica_id)),
      sample_interval_ns_(
          options.samples_per_second > 0
              ? static_cast<int64_t>(1e9 / options.samples_per_second)
              : std::numeric_limits<int64_t>::max() / 4),
      thread_([this] { Run(); }) {}

ReviewCollector::~ReviewCollector() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  stop_.notify_all();
  thread_.join();
  (void)Flush();  // a failure was logged; the fleet's next answers replace it
}

bool ReviewCollector::Sample() {
  if (!enabled() || options_.samples_per_second <= 0) return false;
  const int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::steady_clock::now().time_since_epoch())
                          .count();
  // A second's worth may come at once.
  const int64_t burst = 1'000'000'000;
  int64_t due = next_sample_ns_.load(std::memory_order_relaxed);
  while (true) {
    if (due > now + burst) return false;
    const int64_t next = std::max(due, now) + sample_interval_ns_;
    if (next_sample_ns_.compare_exchange_weak(due, next,
                                              std::memory_order_relaxed)) {
      return true;
    }
  }
}

bool ReviewCollector::Wanted(double usefulness) const {
  return enabled() && usefulness > needed_.load(std::memory_order_relaxed);
}

std::vector<storage::ReviewNeighbour> ReviewCollector::NeighboursOf(
    const std::vector<Neighbour>& neighbours) {
  std::vector<storage::ReviewNeighbour> kept;
  kept.reserve(neighbours.size());
  for (const Neighbour& neighbour : neighbours) {
    kept.push_back({neighbour.id, neighbour.label, neighbour.distance});
  }
  return kept;
}

storage::ReviewEntry ReviewCollector::EntryOf(const std::string& robot,
                                              const RecognitionResult& result,
                                              const AnswerDoubt& doubt,
                                              PointCloud cloud) {
  storage::ReviewEntry entry;
  entry.robot_id = robot;
  entry.reason = doubt.reason == AnswerDoubt::Reason::kUnknown
                     ? storage::ReviewReason::kUnknown
                     : storage::ReviewReason::kSmallMargin;
  entry.usefulness = doubt.usefulness;
  entry.label = result.label;
  entry.neighbours = NeighboursOf(result.neighbours);
  entry.key = DoubtKey(result, doubt);
  entry.cloud = std::move(cloud);
  return entry;
}

void ReviewCollector::Keep(storage::ReviewEntry entry) {
  entry.unix_micros = UnixMicros();
  entry.replica_id = replica_id_;
  entry.point_count = static_cast<int64_t>(entry.cloud.size());
  std::lock_guard lock(mutex_);
  auto same = std::find_if(
      pending_.begin(), pending_.end(),
      [&](const storage::ReviewEntry& e) { return e.key == entry.key; });
  if (same != pending_.end()) {
    if (same->usefulness < entry.usefulness) *same = std::move(entry);
    return;
  }
  if (pending_.size() < kMaxPendingReviews) {
    pending_.push_back(std::move(entry));
  } else {
    auto least = std::min_element(
        pending_.begin(), pending_.end(),
        [](const storage::ReviewEntry& a, const storage::ReviewEntry& b) {
          return a.usefulness < b.usefulness;
        });
    if (least->usefulness >= entry.usefulness) return;
    *least = std::move(entry);
  }
  double needed = queue_needs_;
  if (pending_.size() == kMaxPendingReviews) {
    needed =
        std::max(needed, std::min_element(pending_.begin(), pending_.end(),
                                          [](const storage::ReviewEntry& a,
                                             const storage::ReviewEntry& b) {
                                            return a.usefulness < b.usefulness;
                                          })
                             ->usefulness);
  }
  needed_.store(needed, std::memory_order_relaxed);
}

absl::Status ReviewCollector::Flush() {
  std::lock_guard writing(writing_);
  std::vector<storage::ReviewEntry> batch;
  {
    std::lock_guard lock(mutex_);
    batch.swap(pending_);
    needed_.store(queue_needs_, std::memory_order_relaxed);
  }
  if (batch.empty()) return absl::OkStatus();
  absl::StatusOr<double> needed = queue_.Offer(batch, options_.capacity);
  std::lock_guard lock(mutex_);
  if (!needed.ok()) {
    if (!failure_reported_) {
      spdlog::warn(
          "could not offer {} answers to the review queue "
          "(dropped; the next are offered): {}",
          batch.size(), std::string(needed.status().message()));
      failure_reported_ = true;
    }
    return needed.status();
  }
  if (failure_reported_) spdlog::info("the review queue is written again");
  failure_reported_ = false;
  queue_needs_ = *needed;
  needed_.store(queue_needs_, std::memory_order_relaxed);
  return absl::OkStatus();
}

void ReviewCollector::Run() {
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    if (stop_.wait_for(lock, options_.write_interval,
                       [this] { return stopping_; })) {
      return;
    }
    lock.unlock();
    (void)Flush();  // logged there; the next answers are offered next time
    lock.lock();
  }
}

}  // namespace objmem::server
