#include "server/recognition_cache.h"

#include <openssl/rand.h>

#include <cstdlib>
#include <cstring>
#include <string_view>

namespace objmem::server {
namespace {

constexpr size_t kHexDigits = 32;
constexpr char kDigits[] = "0123456789abcdef";

// 32 lowercase hex digits of `key`, high bits first.
void AppendHex(absl::uint128 key, std::string& out) {
  for (int shift = 124; shift >= 0; shift -= 4) {
    out.push_back(kDigits[static_cast<uint64_t>(key >> shift) & 15]);
  }
}

}  // namespace

RecognitionCache::RecognitionCache(size_t capacity,
                                   std::chrono::seconds time_to_live,
                                   std::string replica_id,
                                   std::function<Clock::time_point()> now)
    : capacity_(capacity),
      time_to_live_(time_to_live),
      replica_id_(std::move(replica_id)),
      now_(std::move(now)) {
  slot_of_.reserve(capacity_);
}

std::string_view RecognitionCache::ReplicaOf(std::string_view id) {
  const size_t dot = id.find('.');
  return dot == std::string_view::npos ? std::string_view() : id.substr(0, dot);
}

RecognitionCache::Key RecognitionCache::NextKeyLocked() {
  if (random_used_ == random_.size()) {
    // Only when the OS has no entropy to give: no id is better than a
    // guessable one.
    if (RAND_bytes(random_.data(), static_cast<int>(random_.size())) != 1) {
      std::abort();
    }
    random_used_ = 0;
  }
  uint64_t high, low;
  std::memcpy(&high, random_.data() + random_used_, sizeof(high));
  std::memcpy(&low, random_.data() + random_used_ + sizeof(high), sizeof(low));
  random_used_ += sizeof(high) + sizeof(low);
  return absl::MakeUint128(high, low);
}

std::optional<RecognitionCache::Key> RecognitionCache::KeyOf(
    std::string_view id) const {
  if (!replica_id_.empty()) {
    if (id.size() <= replica_id_.size() || !id.starts_with(replica_id_) ||
        id[replica_id_.size()] != '.') {
      return std::nullopt;
    }
    id.remove_prefix(replica_id_.size() + 1);
  }
  if (id.size() != kHexDigits) return std::nullopt;
  Key key = 0;
  for (char c : id) {
    const std::string_view digits(kDigits, 16);
    const size_t digit = digits.find(c);
    if (digit == std::string_view::npos) return std::nullopt;
    key = (key << 4) | static_cast<uint64_t>(digit);
  }
  return key;
}

void RecognitionCache::DropOldestLocked(Entry& dropped) {
  slot_of_.erase(slots_.front().key);
  dropped = std::move(slots_.front().entry);
  slots_.pop_front();
  ++first_slot_;
}

std::string RecognitionCache::Put(PointCloud cloud, ObjectView view) {
  std::string id;
  id.reserve(replica_id_.size() + 1 + kHexDigits);
  if (!replica_id_.empty()) id.append(replica_id_).push_back('.');
  Entry dropped;  // freed after the lock
  std::lock_guard lock(mutex_);
  const Key key = NextKeyLocked();
  AppendHex(key, id);
  if (capacity_ == 0) return id;
  while (slots_.size() >= capacity_) DropOldestLocked(dropped);
  slot_of_[key] = first_slot_ + slots_.size();
  slots_.push_back(Slot{key, now_(), Entry{std::move(cloud), std::move(view)}});
  return id;
}

std::optional<RecognitionCache::Entry> RecognitionCache::Get(
    const std::string& id) {
  const std::optional<Key> key = KeyOf(id);
  Entry dropped;  // freed after the lock
  std::lock_guard lock(mutex_);
  const Clock::time_point expired_before = now_() - time_to_live_;
  while (!slots_.empty() && slots_.front().stored < expired_before) {
    DropOldestLocked(dropped);
  }
  if (!key.has_value()) return std::nullopt;
  auto it = slot_of_.find(*key);
  if (it == slot_of_.end()) return std::nullopt;
  return slots_[it->second - first_slot_].entry;
}

}  // namespace objmem::server
