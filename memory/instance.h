#ifndef OBJMEM_MEMORY_INSTANCE_H_
#define OBJMEM_MEMORY_INSTANCE_H_

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <ctime>
#include <optional>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "recognition/object_view.h"

namespace objmem {

// A stored instance of a category (the paper's instance-based learning) and
// what is recorded of where it came from; what storage persists.

using InstanceId = int64_t;

// How an instance entered the memory: the teacher's two storing actions.
enum class LearningEvent { kTeach, kCorrect };

// A time as Provenance and the stores keep it: microseconds since the Unix
// epoch (now by default).
inline int64_t UnixMicros(std::chrono::system_clock::time_point time =
                              std::chrono::system_clock::now()) {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             time.time_since_epoch())
      .count();
}
// Such a time as people read it: "2026-12-24 10:30:00", UTC, to the second.
// Inline, as UnixMicros, so that the clients reach it without the memory's
// library.
inline std::string UtcText(int64_t unix_micros) {
  const std::time_t whole = static_cast<std::time_t>(unix_micros / 1'000'000);
  std::tm utc{};
  gmtime_r(&whole, &utc);
  char text[32];
  std::strftime(text, sizeof(text), "%Y-%m-%d %H:%M:%S", &utc);
  return text;
}

// Where a view taught from a track was seen: the robot whose camera it was
// and its tracking session, the track, and the stamp of the frame the view
// came from (seconds, the robot's clock, as the frame carried it). The
// robot need not be the provenance's: a person watching a robot's camera
// teaches its track.
struct TrackOrigin {
  std::string robot_id;
  std::string session;
  int64_t track_id = 0;
  double stamp = 0;

  friend bool operator==(const TrackOrigin&, const TrackOrigin&) = default;
};

struct Provenance {
  std::string robot_id;                         // who taught or corrected
  int64_t unix_micros = 0;                      // when
  LearningEvent event = LearningEvent::kTeach;  // how
  // A view stored by a Correct of a track: where it was seen. The stores
  // keep it (their listings, records and exports); PerceptualMemory keeps
  // only the three above for each row, and the change log's instances come
  // without it.
  std::optional<TrackOrigin> track = std::nullopt;
};

struct Instance {
  InstanceId id = 0;
  std::string label;
  ObjectView view;
  Provenance provenance;
};

inline constexpr size_t kMaxLabelBytes = 128;

// The check every robot id passes (Provenance, metadata x-robot-id, token
// owners): 1 to kMaxRobotIdBytes characters of [A-Za-z0-9._:-].
inline constexpr size_t kMaxRobotIdBytes = 64;
bool IsValidRobotId(std::string_view robot_id);
// InvalidArgument unless IsValidRobotId: "FIELD is 'ID'; it must be ..."
// (the id's first 80 bytes, escaped).
absl::Status ValidateRobotId(std::string_view field, std::string_view robot_id);

// InvalidArgument unless the label is 1..kMaxLabelBytes bytes of valid UTF-8
// without control characters.
absl::Status ValidateLabel(std::string_view label);

}  // namespace objmem

#endif  // OBJMEM_MEMORY_INSTANCE_H_
