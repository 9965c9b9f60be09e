#include "server/recognition_cache.h"

#include <openssl/rand.h>

#include <cstdlib>

#include "absl/strings/escaping.h"

namespace objmem::server {

RecognitionCache::RecognitionCache(size_t capacity,
                                   std::chrono::seconds time_to_live,
                                   std::string replica_id,
                                   std::function<Clock::time_point()> now)
    : capacity_(capacity),
      time_to_live_(time_to_live),
      replica_id_(std::move(replica_id)),
      now_(std::move(now)) {}

std::string_view RecognitionCache::ReplicaOf(std::string_view id) {
  const size_t dot = id.find('.');
  return dot == std::string_view::npos ? std::string_view() : id.substr(0, dot);
}

std::string RecognitionCache::NewId() {
  // 128 bits from OpenSSL's CSPRNG: ids seen tell nothing of the next.
  unsigned char bytes[16];
  if (RAND_bytes(bytes, sizeof(bytes)) != 1) {
    // Only when the OS has no entropy to give: no id is better than a
    // guessable one.
    std::abort();
  }
  return absl::BytesToHexString(
      absl::string_view(reinterpret_cast<const char*>(bytes), sizeof(bytes)));
}

std::string RecognitionCache::Put(PointCloud cloud, ObjectView view) {
  std::string id = replica_id_.empty() ? NewId() : replica_id_ + "." + NewId();
  std::lock_guard lock(mutex_);
  if (capacity_ == 0) return id;
  while (slots_.size() >= capacity_) {
    by_id_.erase(slots_.front().id);
    slots_.pop_front();
  }
  slots_.push_back(Slot{id, now_(), Entry{std::move(cloud), std::move(view)}});
  by_id_[id] = std::prev(slots_.end());
  return id;
}

std::optional<RecognitionCache::Entry> RecognitionCache::Get(
    const std::string& id) {
  std::lock_guard lock(mutex_);
  const Clock::time_point expired_before = now_() - time_to_live_;
  while (!slots_.empty() && slots_.front().stored < expired_before) {
    by_id_.erase(slots_.front().id);
    slots_.pop_front();
  }
  auto it = by_id_.find(id);
  if (it == by_id_.end()) return std::nullopt;
  return it->second->entry;
}

}  // namespace objmem::server
