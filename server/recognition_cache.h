#ifndef OBJMEM_SERVER_RECOGNITION_CACHE_H_
#define OBJMEM_SERVER_RECOGNITION_CACHE_H_

#include <array>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

#include "absl/container/flat_hash_map.h"
#include "absl/numeric/int128.h"
#include "cloud/point_cloud.h"
#include "recognition/object_view.h"

namespace objmem::server {

// The views the server recently recognized, so that a robot can Correct a
// mistake by recognition_id without resending the cloud. Bounded in entries
// (least recently stored evicted first) and in age. Thread-safe.
class RecognitionCache {
 public:
  struct Entry {
    PointCloud cloud;
    ObjectView view;
  };

  using Clock = std::chrono::steady_clock;

  // capacity 0 disables the cache (every Get misses). Ids start with
  // `replica_id` and a dot, so any replica can tell which one holds a view.
  // `now` tells the entries' age (a test's clock; steady_clock's by
  // default); it is called under the cache's lock.
  RecognitionCache(size_t capacity, std::chrono::seconds time_to_live,
                   std::string replica_id = "",
                   std::function<Clock::time_point()> now = Clock::now);

  // Stores the view and returns its new id: REPLICA_ID.HEX, with HEX 32
  // lowercase hex digits of 128 random bits from OpenSSL's CSPRNG
  // (RAND_bytes, drawn kIdsPerDraw ids at a time), unguessable.
  std::string Put(PointCloud cloud, ObjectView view);

  // The replica id an id starts with ("" when it has none).
  static std::string_view ReplicaOf(std::string_view id);
  const std::string& replica_id() const { return replica_id_; }

  // The entry, or nullopt when the id is unknown, evicted, expired, or not
  // an id of this cache's form.
  std::optional<Entry> Get(const std::string& id);

  size_t capacity() const { return capacity_; }
  std::chrono::seconds time_to_live() const { return time_to_live_; }

  static constexpr size_t kIdsPerDraw = 256;

 private:
  // An id's random bits: the key its entry is found by.
  using Key = absl::uint128;
  struct Slot {
    Key key;
    Clock::time_point stored;
    Entry entry;
  };

  // The next id's bits, from the bytes drawn (a new draw when they are
  // used up).
  Key NextKeyLocked();
  // The key of an id of this cache's form, or nullopt.
  std::optional<Key> KeyOf(std::string_view id) const;
  // Drops the oldest entry, its buffers moved into `dropped` to be freed
  // after the lock.
  void DropOldestLocked(Entry& dropped);

  const size_t capacity_;
  const std::chrono::seconds time_to_live_;
  const std::string replica_id_;
  const std::function<Clock::time_point()> now_;
  std::mutex mutex_;
  // Oldest first, numbered in the order they were stored: slots_.front()
  // is number first_slot_.
  std::deque<Slot> slots_;
  uint64_t first_slot_ = 0;
  absl::flat_hash_map<Key, uint64_t> slot_of_;  // key → slot number
  std::array<unsigned char, 16 * kIdsPerDraw> random_{};
  size_t random_used_ = random_.size();
};

}  // namespace objmem::server

#endif  // OBJMEM_SERVER_RECOGNITION_CACHE_H_
