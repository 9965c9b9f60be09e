#ifndef OBJMEM_SERVER_RECOGNITION_CACHE_H_
#define OBJMEM_SERVER_RECOGNITION_CACHE_H_

#include <chrono>
#include <functional>
#include <list>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>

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

  // Stores the view and returns its new id: REPLICA_ID.HEX, with 32 hex
  // digits, unguessable.
  std::string Put(PointCloud cloud, ObjectView view);

  // The replica id an id starts with ("" when it has none).
  static std::string_view ReplicaOf(std::string_view id);
  const std::string& replica_id() const { return replica_id_; }

  // 32 hex digits of 128 random bits (OpenSSL's RAND_bytes).
  static std::string NewId();

  // The entry, or nullopt when the id is unknown, evicted or expired.
  std::optional<Entry> Get(const std::string& id);

  size_t capacity() const { return capacity_; }
  std::chrono::seconds time_to_live() const { return time_to_live_; }

 private:
  struct Slot {
    std::string id;
    Clock::time_point stored;
    Entry entry;
  };

  const size_t capacity_;
  const std::chrono::seconds time_to_live_;
  const std::string replica_id_;
  const std::function<Clock::time_point()> now_;
  std::mutex mutex_;
  std::list<Slot> slots_;  // oldest first
  std::unordered_map<std::string, std::list<Slot>::iterator> by_id_;
};

}  // namespace objmem::server

#endif  // OBJMEM_SERVER_RECOGNITION_CACHE_H_
