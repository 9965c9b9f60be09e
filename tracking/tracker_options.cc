#include "tracking/tracker_options.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "memory/search_parameters.h"
#include "scene/scene_options.h"

namespace objmem {
namespace {

constexpr double kNoLimit = 1e9;

const TrackerOptionField kFields[] = {
    {"max_centroid_distance", &TrackerOptions::max_centroid_distance, nullptr,
     0, true, kNoLimit, "metres",
     "association's gate: centroids at most this far apart"},
    {"appearance_weight", &TrackerOptions::appearance_weight, nullptr, 0, false,
     kNoLimit, "", "the descriptor's weight in association (0: off)"},
    {"confirm_frames", nullptr, &TrackerOptions::confirm_frames, 1, false, 100,
     "frames", "frames seen before a track is confirmed"},
    {"max_lost_seconds", &TrackerOptions::max_lost_seconds, nullptr, 0, true,
     kNoLimit, "seconds", "a lost track ends after this long unseen"},
    {"max_lost_frames", nullptr, &TrackerOptions::max_lost_frames, 1, false,
     100'000, "frames", "a lost track ends after this many frames unseen"},
    {"reidentify_factor", &TrackerOptions::reidentify_factor, nullptr, 0, false,
     kNoLimit, "",
     "re-identification: the track's views nearer than this times the memory's "
     "nearest (0: off)"},
    {"views_per_track", nullptr, &TrackerOptions::views_per_track, 1, false,
     kMaxTrackViewsTaught, "views", "views a track keeps, unlike one another"},
    {"fusion_window", nullptr, &TrackerOptions::fusion_window, 1, false, 1000,
     "views", "the fused label is the evidence of this many last views"},
    {"fusion_temperature", &TrackerOptions::fusion_temperature, nullptr, 0,
     true, kNoLimit, "", "how a view's evidence spreads over its neighbours"},
    {"fusion_hysteresis", &TrackerOptions::fusion_hysteresis, nullptr, 0, false,
     1, "", "the lead another label needs to replace the fused one"},
    {"fusion_neighbours", nullptr, &TrackerOptions::fusion_neighbours, 1, false,
     kMaxNeighbours, "neighbours",
     "each view's evidence comes from its this many nearest"},
    // At least a frame's objects: a frame's every object has room.
    {"max_tracks", nullptr, &TrackerOptions::max_tracks, kMaxSceneObjects,
     false, 65'536, "tracks", "tracks a session keeps, live and lost"},
};

}  // namespace

std::span<const TrackerOptionField> TrackerOptionFields() { return kFields; }

absl::Status ValidateTrackerOptions(
    const TrackerOptions& options,
    const std::function<std::string(std::string_view)>& name) {
  for (const TrackerOptionField& field : kFields) {
    const double value = field.real != nullptr
                             ? options.*field.real
                             : static_cast<double>(options.*field.count);
    const bool low_ok = field.low_open ? value > field.low : value >= field.low;
    const bool unbounded = field.high >= kNoLimit;
    if (std::isfinite(value) && low_ok && (unbounded || value <= field.high)) {
      continue;
    }
    const std::string named = name ? name(field.name) : std::string(field.name);
    const std::string unit =
        field.unit.empty() ? ""
                           : absl::StrCat(" (", std::string(field.unit), ")");
    if (unbounded) {
      return absl::InvalidArgumentError(
          absl::StrCat(named, " is ", value, "; it must be a finite value ",
                       field.low_open ? "> " : ">= ", field.low, unit));
    }
    return absl::InvalidArgumentError(absl::StrCat(
        named, " is ", value, "; it must be in ", field.low_open ? "(" : "[",
        field.low, ", ", field.high, "]", unit));
  }
  return absl::OkStatus();
}

}  // namespace objmem
