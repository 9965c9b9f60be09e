#ifndef OBJMEM_STORAGE_SIGHTING_STORE_H_
#define OBJMEM_STORAGE_SIGHTING_STORE_H_

#include <array>
#include <cstdint>
#include <mutex>
#include <span>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace objmem::storage {

// Where a tracked object was last seen: one per track, its last confirmed
// state (the server's SightingRecorder writes them, FindObjects reads them).
struct Sighting {
  // The track: robot, session name, when that session was opened (a session
  // reopened under its name starts its track ids afresh) and its id.
  std::string robot_id;
  std::string session;
  int64_t session_opened_unix_micros = 0;
  int64_t track_id = 0;

  std::string label;  // the track's fused label
  double confidence = 0;
  // The frame the geometry is in (the session's fixed frame, else its
  // camera's), and the geometry: the centroid, the axis-aligned box and the
  // oriented box (centre, unit quaternion x y z w, side lengths).
  std::string frame;
  std::array<double, 3> position{};
  std::array<double, 3> box_min{};
  std::array<double, 3> box_max{};
  std::array<double, 3> box_center{};
  std::array<double, 4> box_orientation{0, 0, 0, 1};
  std::array<double, 3> box_extents{};
  // The robot's frame stamps (seconds, its clock) and the server's clock
  // (which orders the fleet's sightings and ages them out).
  double first_stamp = 0;
  double last_stamp = 0;
  int64_t first_seen_unix_micros = 0;
  int64_t last_seen_unix_micros = 0;
};

// Which sightings FindObjects answers; an empty field matches all.
struct SightingQuery {
  std::string label;
  std::string robot_id;
  std::string frame;
  int64_t since_unix_micros = 0;  // last seen at or after
  int64_t until_unix_micros = 0;  // last seen before (0: no end)
  int limit = 20;
};

// The sightings of one memory, in its database (table sightings): the
// fleet's, when the database is PostgreSQL. They are not the memory's
// knowledge, and `objmem-server migrate` leaves them (they age out within
// the server's --sighting-retention-hours).
//
// Thread-safe: calls are serialized on the store's own connection. Errors
// are the backend's (Unavailable for a database that does not answer,
// ResourceExhausted for a full disk, FailedPrecondition for a corrupt row).
class SightingStore {
 public:
  virtual ~SightingStore() = default;
  SightingStore(const SightingStore&) = delete;
  SightingStore& operator=(const SightingStore&) = delete;

  // Stores each sighting as its track's last state, in one transaction: a
  // track's row is replaced, except its first_seen_unix_micros, which stays
  // the first stored.
  absl::Status Record(std::span<const Sighting> sightings);
  // The matching sightings, last seen newest first, at most query.limit.
  absl::StatusOr<std::vector<Sighting>> Find(const SightingQuery& query);
  // Removes at most `limit` sightings last seen before `cutoff` (oldest
  // first), in one short transaction, and says how many: a caller removes
  // many in steps, with other writes between them.
  absl::StatusOr<int64_t> RemoveSeenBefore(int64_t cutoff_unix_micros,
                                           int limit);

 protected:
  SightingStore() = default;

  // The backend's parts; called with the store's mutex held.
  virtual absl::Status Upsert(std::span<const Sighting> sightings) = 0;
  virtual absl::StatusOr<std::vector<Sighting>> Select(
      const SightingQuery& query) = 0;
  virtual absl::StatusOr<int64_t> DeleteBefore(int64_t cutoff_unix_micros,
                                               int limit) = 0;

  // How both backends keep a sighting's numbers: one column of float64
  // values in host (little-endian) order, confidence, the stamps and the
  // geometry (kStateValues of them).
  static constexpr size_t kStateValues = 22;
  static std::vector<uint8_t> EncodeState(const Sighting& sighting);
  // FailedPrecondition (corrupt database) for another size.
  static absl::Status DecodeState(std::span<const uint8_t> bytes,
                                  Sighting& sighting);

 private:
  std::mutex mutex_;
};

}  // namespace objmem::storage

#endif  // OBJMEM_STORAGE_SIGHTING_STORE_H_
