#include "server/sighting_recorder.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "memory/instance.h"

namespace objmem::server {

SightingRecorder::SightingRecorder(storage::SightingStore& store,
                                   SightingOptions options,
                                   std::function<Clock::time_point()> now)
    : store_(store),
      options_(options),
      now_(std::move(now)),
      thread_([this] { Run(); }) {}

SightingRecorder::~SightingRecorder() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  stop_.notify_all();
  thread_.join();
  (void)WritePending();  // a failure was logged; the sightings age anyway
}

void SightingRecorder::Note(std::vector<storage::Sighting> sightings) {
  const int64_t now = UnixMicros(now_());
  std::lock_guard<std::mutex> lock(mutex_);
  for (storage::Sighting& sighting : sightings) {
    const double span =
        std::max(0.0, sighting.last_stamp - sighting.first_stamp);
    sighting.last_seen_unix_micros = now;
    sighting.first_seen_unix_micros =
        now - static_cast<int64_t>(std::llround(std::min(span, 1e9) * 1e6));
    Key key{sighting.robot_id, sighting.session,
            sighting.session_opened_unix_micros, sighting.track_id};
    auto found = pending_.find(key);
    if (found != pending_.end()) {
      found->second = std::move(sighting);
    } else if (pending_.size() < kMaxPendingSightings) {
      pending_.emplace(std::move(key), std::move(sighting));
    } else if (!dropped_reported_) {
      spdlog::warn(
          "{} sightings wait to be written (the database is away?): new "
          "tracks' sightings are dropped until they are",
          kMaxPendingSightings);
      dropped_reported_ = true;
    }
  }
}

absl::Status SightingRecorder::WritePending() {
  std::map<Key, storage::Sighting> batch;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    batch.swap(pending_);
  }
  if (batch.empty()) return absl::OkStatus();
  std::vector<storage::Sighting> rows;
  rows.reserve(batch.size());
  for (const auto& [key, sighting] : batch) rows.push_back(sighting);
  absl::Status written = store_.Record(rows);
  std::lock_guard<std::mutex> lock(mutex_);
  if (written.ok()) {
    if (failure_reported_) spdlog::info("sightings are written again");
    failure_reported_ = false;
    dropped_reported_ = false;
    return written;
  }
  if (!failure_reported_) {
    spdlog::warn("could not write {} sightings (kept, retrying): {}",
                 rows.size(), std::string(written.message()));
    failure_reported_ = true;
  }
  // Back in line, unless a newer state came meanwhile.
  for (auto& [key, sighting] : batch) {
    if (pending_.size() >= kMaxPendingSightings) break;
    pending_.emplace(key, std::move(sighting));
  }
  return written;
}

absl::Status SightingRecorder::Flush() {
  std::lock_guard<std::mutex> writing(writing_);
  absl::Status written = WritePending();
  const int64_t cutoff = UnixMicros(now_() - options_.retention);
  while (true) {
    absl::StatusOr<int64_t> removed =
        store_.RemoveSeenBefore(cutoff, kSightingRemovalStep);
    if (!removed.ok()) return written.ok() ? removed.status() : written;
    if (*removed < kSightingRemovalStep) return written;
  }
}

absl::StatusOr<std::vector<storage::Sighting>> SightingRecorder::Find(
    const storage::SightingQuery& query) {
  {
    std::lock_guard<std::mutex> writing(writing_);
    // A failed write is the store's trouble, which the read reports too.
    (void)WritePending();
  }
  return store_.Find(query);
}

size_t SightingRecorder::pending() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return pending_.size();
}

void SightingRecorder::Run() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stopping_) {
    if (stop_.wait_for(lock, options_.write_interval,
                       [this] { return stopping_; })) {
      return;
    }
    lock.unlock();
    (void)Flush();  // logged in WritePending; retried next time
    lock.lock();
  }
}

}  // namespace objmem::server
