#ifndef OBJMEM_TRACKING_TRACKER_OPTIONS_H_
#define OBJMEM_TRACKING_TRACKER_OPTIONS_H_

#include <functional>
#include <span>
#include <string>
#include <string_view>

#include "absl/status/status.h"

namespace objmem {

// How a session's objects become tracks: association, lost-track memory,
// the views kept and fusion. Every default is set here once, with where it
// comes from; every field's name, unit and limits once in
// TrackerOptionFields. A session may set any of them when it opens; a
// server sets its own defaults with flags of the same names.
struct TrackerOptions {
  // Association's gate: an object and a track may be one when their
  // centroids (in the fixed frame) are at most this far apart, or each
  // centroid lies in the other's axis-aligned box (a large object's visible
  // surface moves with the view), or one box lies in the other grown by
  // this much (the part of an object a hand leaves in view, and the whole
  // object after it). A track's box is its object's as last seen whole: a
  // part seen since leaves it, so the part uncovered next is gated by the
  // whole. Metres, > 0: 0.05, below the 6 cm between
  // the centroids of two 5 cm-wide objects standing 1 cm apart, so that a
  // gate rarely holds two neighbours (the descriptor tells them apart where
  // it does). A principled start; `evaluate tracking` is to measure it.
  double max_centroid_distance = 0.05;
  // Inside the gate, how much the descriptor distance to the track's last
  // view counts beside the centroid distance (>= 0; 0: position only). The
  // descriptor term is d / (d + d_1), d_1 the view's distance to its nearest
  // instance in the memory, in [0, 1), as the centroid term is
  // d / max_centroid_distance.
  double appearance_weight = 1;
  // A track is tentative until seen in this many frames, then confirmed
  // (1..100): 3, as SORT's min_hits.
  int confirm_frames = 3;
  // A confirmed track not seen is lost; it ends after this many seconds or
  // frames unseen, whichever comes first. 5 s and 150 frames (5 s at
  // 30 Hz): long enough for a hand to pass in front, short enough that a
  // robot's memory of a table is of this visit.
  double max_lost_seconds = 5;
  int max_lost_frames = 150;
  // Re-identification outside the gate: an object no live track takes
  // resumes a track that was not seen in this frame (lost, or moved: picked
  // up and put down elsewhere) when its frame label is the track's fused
  // label and one of the track's views is nearer to it than this factor
  // times its nearest instance in the memory (>= 0; 0: never): the track's
  // views count as instances of their own object. 2: an object put down
  // elsewhere is seen from another side, and its nearest kept view lay at
  // up to 2.1 times the memory's nearest (beyond 1 in 11 of 20 such
  // sequences, new tracks at 1); 3 took back no more than 2
  // (docs/RESULTS.md, "Identity switches over 100 sequences a seed").
  double reidentify_factor = 2;
  // The views a track keeps, unlike one another (1..64): what teaching a
  // track can store and re-identification compares with.
  int views_per_track = 8;
  // Fusion: the fused label is the category with the largest mean evidence
  // over the track's last fusion_window views (1..1000). Each view's
  // evidence spreads over the categories of its neighbours by
  // exp(−(d_c − d_1) / (fusion_temperature · d_1)), d_c the nearest
  // distance of category c (the farthest neighbour's for one not among
  // them), d_1 the nearest (fusion_temperature > 0). The fused label moves
  // to another category only when its mean evidence exceeds the current
  // one's by fusion_hysteresis (0..1), so one bad frame does not flip it.
  int fusion_window = 30;
  double fusion_temperature = 0.1;
  double fusion_hysteresis = 0.1;
  // The neighbours each view's evidence is drawn from (1..kMaxNeighbours,
  // the search's most): the server searches each object's this many
  // nearest, whatever top_k the answer shows.
  int fusion_neighbours = 10;
  // The most tracks a session keeps, live and lost (kMaxSceneObjects, a
  // frame's most objects, to 65536): the longest-lost ends first to make
  // room.
  int max_tracks = 1024;

  bool operator==(const TrackerOptions&) const = default;
};

// How many of a track's views a Correct by track stores, unless it says:
// the default (a start, not yet measured against one view), and the most
// (as many as a track can keep, views_per_track's limit).
inline constexpr int kDefaultTrackViewsTaught = 5;
inline constexpr int kMaxTrackViewsTaught = 64;

// One field of TrackerOptions, as every door names and checks it: the flags
// (--track-name-with-dashes), the wire (objmem.v1.TrackingOptions' field of
// the same name), the JSON names (the wire's) and the errors.
struct TrackerOptionField {
  std::string_view name;
  double TrackerOptions::*real = nullptr;  // one of these two
  int TrackerOptions::*count = nullptr;
  // At least `low` (above it, with low_open) and at most `high`; a real is
  // also finite.
  double low = 0;
  bool low_open = false;
  double high = 0;
  std::string_view unit;
  std::string_view help;
};
// Every field, in objmem.v1.TrackingOptions' order.
std::span<const TrackerOptionField> TrackerOptionFields();

// InvalidArgument naming the option (as `name` spells it; the field's own
// name by default) and its limit, e.g. "confirm_frames is 0; it must be in
// [1, 100] (frames)".
absl::Status ValidateTrackerOptions(
    const TrackerOptions& options,
    const std::function<std::string(std::string_view)>& name = nullptr);

}  // namespace objmem

#endif  // OBJMEM_TRACKING_TRACKER_OPTIONS_H_
