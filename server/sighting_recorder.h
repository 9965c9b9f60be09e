#ifndef OBJMEM_SERVER_SIGHTING_RECORDER_H_
#define OBJMEM_SERVER_SIGHTING_RECORDER_H_

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "absl/status/statusor.h"
#include "storage/sighting_store.h"

namespace objmem::server {

// How long sightings are kept and how often they are written (server
// flags).
struct SightingOptions {
  // A sighting not renewed for this long is removed: a day, so that "where
  // was the cup" is answered across a night's pause, and a fleet's table
  // stays a day of tracks.
  std::chrono::hours retention{24};
  // The longest a track's last state waits in RAM before it is written:
  // a second, so a track seen at 30 frames/s costs one row write a second,
  // not thirty.
  std::chrono::milliseconds write_interval{1000};
};

// The most sightings waiting to be written (while the database is away):
// beyond it a new track's sighting is dropped, and logged once.
inline constexpr size_t kMaxPendingSightings = 65'536;
// Expired sightings are removed this many to a transaction, so a day's
// worth never holds the table for long.
inline constexpr int kSightingRemovalStep = 500;

// Where this replica's tracks were last seen, on their way to the store
// (storage::SightingStore): each frame's confirmed, labelled tracks are
// noted in RAM, the newest state of each track replacing the one before,
// and a thread of the recorder's own writes them every write_interval in
// one transaction and removes those older than the retention in steps of
// kSightingRemovalStep. A write that fails is kept and tried again, newer
// states winning; the failure is logged once until a write succeeds.
//
// Thread-safe. Note never waits on the database. Find writes what is
// pending first, so a replica's own sightings are found at once; other
// replicas' within their write_interval.
class SightingRecorder {
 public:
  using Clock = std::chrono::system_clock;

  // Starts the writing thread; `store` must outlive the recorder.
  SightingRecorder(storage::SightingStore& store, SightingOptions options,
                   std::function<Clock::time_point()> now = Clock::now);
  // Writes what is pending (once), then stops.
  ~SightingRecorder();
  SightingRecorder(const SightingRecorder&) = delete;
  SightingRecorder& operator=(const SightingRecorder&) = delete;

  // The tracks of a frame to remember, their server times still unset:
  // last seen now, first seen as long before as the track's stamps span.
  void Note(std::vector<storage::Sighting> sightings);

  // FindObjects' answer: the store's, after what is pending was written.
  absl::StatusOr<std::vector<storage::Sighting>> Find(
      const storage::SightingQuery& query);

  // What the thread does every write_interval: writes what is pending, then
  // removes the expired. The first error, with what failed kept pending.
  absl::Status Flush();

  size_t pending() const;

 private:
  using Key = std::tuple<std::string, std::string, int64_t, int64_t>;
  void Run();
  absl::Status WritePending();

  storage::SightingStore& store_;
  const SightingOptions options_;
  const std::function<Clock::time_point()> now_;

  mutable std::mutex mutex_;  // everything below but writing_
  std::map<Key, storage::Sighting> pending_;
  bool dropped_reported_ = false;
  bool failure_reported_ = false;
  bool stopping_ = false;
  std::condition_variable stop_;

  std::mutex writing_;  // one Flush at a time
  std::thread thread_;  // last: starts once the rest is built
};

}  // namespace objmem::server

#endif  // OBJMEM_SERVER_SIGHTING_RECORDER_H_
