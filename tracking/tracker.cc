#include "tracking/tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "absl/strings/str_cat.h"
#include "recognition/weighted_distance.h"
#include "tracking/linear_assignment.h"

namespace objmem {
namespace {

float CentroidDistance(const SceneObjectGeometry& a,
                       const SceneObjectGeometry& b) {
  const float dx = a.centroid[0] - b.centroid[0];
  const float dy = a.centroid[1] - b.centroid[1];
  const float dz = a.centroid[2] - b.centroid[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

bool Inside(const std::array<float, 3>& point, const SceneObjectGeometry& box) {
  for (int axis = 0; axis < 3; ++axis) {
    if (point[axis] < box.min[axis] || point[axis] > box.max[axis]) {
      return false;
    }
  }
  return true;
}

// Whether `inner`'s box lies in `outer`'s grown by `margin` on every side:
// what a part of an object (partly hidden) is to the whole, and the whole
// to the part.
bool Contains(const SceneObjectGeometry& outer,
              const SceneObjectGeometry& inner, double margin) {
  for (int axis = 0; axis < 3; ++axis) {
    if (inner.min[axis] < outer.min[axis] - margin ||
        inner.max[axis] > outer.max[axis] + margin) {
      return false;
    }
  }
  return true;
}

// A view whose box lies in a track's whole box grown by this share of the
// gate is a part of the object, not the object moved: a centimetre at the
// default gate, for the sensor's noise on the box of an object seen whole.
constexpr double kPartMargin = 0.2;

// The frame label of a view: its nearest neighbour's, empty when unknown.
const std::string& FrameLabel(const TrackedView& view) {
  static const std::string kUnknown;
  return view.recognition.known ? view.recognition.label : kUnknown;
}

}  // namespace

const char* TrackStateName(TrackState state) {
  switch (state) {
    case TrackState::kTentative:
      return "tentative";
    case TrackState::kConfirmed:
      return "confirmed";
    case TrackState::kLost:
      return "lost";
  }
  return "unknown";
}

float Tracker::Distance(const ObjectView& a, const ObjectView& b) const {
  return WeightedDistance(a.shape, a.color, b.shape, b.color, recognition_);
}

double Tracker::AssociationCost(const Track& track,
                                const SceneObjectGeometry& geometry,
                                const TrackedView& view) const {
  const SceneObjectGeometry& last = track.summary.geometry;
  const SceneObjectGeometry& whole = track.whole;
  const double apart = CentroidDistance(last, geometry);
  const double gate = options_.max_centroid_distance;
  const bool gated =
      apart <= gate ||
      (Inside(geometry.centroid, whole) && Inside(last.centroid, geometry)) ||
      Contains(whole, geometry, gate) || Contains(geometry, whole, gate);
  if (!gated) return kForbidden;
  double cost = apart / gate;
  if (options_.appearance_weight > 0) {
    // The distance to the track's last view on the scale of the view's
    // distance to its nearest instance: the same scale for every track the
    // view could join.
    const double unlike = Distance(track.latest.view, view.view);
    const double scale = view.recognition.distance;
    cost += options_.appearance_weight *
            (unlike == 0 ? 0 : unlike / (unlike + scale));
  }
  return cost;
}

double Tracker::ReidentificationCost(const Track& track,
                                     const TrackedView& view) const {
  if (options_.reidentify_factor == 0 ||
      track.summary.state == TrackState::kTentative ||
      track.summary.fused_label.empty() ||
      FrameLabel(view) != track.summary.fused_label) {
    return kForbidden;
  }
  // The track's views as if they were instances of the memory: it is the
  // object again when they are nearer the view than its nearest instance
  // (times the factor).
  const double reach = options_.reidentify_factor * view.recognition.distance;
  double nearest = Distance(track.latest.view, view.view);
  for (const KeptView& kept : track.views) {
    nearest =
        std::min(nearest, static_cast<double>(Distance(kept.view, view.view)));
  }
  if (nearest > reach) return kForbidden;
  return reach == 0 ? 0 : nearest / reach;
}

absl::StatusOr<TrackedFrame> Tracker::Update(
    double stamp, const std::optional<CameraPose>& pose,
    std::vector<TrackedView> views) {
  if (!std::isfinite(stamp)) {
    return absl::InvalidArgumentError(
        absl::StrCat("stamp is ", stamp, "; it must be finite (seconds)"));
  }
  if (last_stamp_.has_value() && stamp < *last_stamp_) {
    return absl::InvalidArgumentError(
        absl::StrCat("stamp is ", stamp,
                     "; it must not go back (the last "
                     "frame's is ",
                     *last_stamp_, ")"));
  }
  if (pose.has_value()) {
    if (absl::Status valid = ValidateCameraPose(*pose, "camera_pose");
        !valid.ok()) {
      return valid;
    }
  }
  if (views.size() > static_cast<size_t>(options_.max_tracks)) {
    return absl::InvalidArgumentError(absl::StrCat("a frame has ", views.size(),
                                                   " objects; max_tracks is ",
                                                   options_.max_tracks));
  }
  last_stamp_ = stamp;
  std::vector<SceneObjectGeometry> fixed;
  fixed.reserve(views.size());
  for (const TrackedView& view : views) {
    fixed.push_back(pose.has_value() ? ToFixedFrame(*pose, view.geometry)
                                     : view.geometry);
  }

  // Association: one-to-one over the gated pairs.
  std::vector<int> track_of(views.size(), -1);
  std::vector<bool> reidentified(views.size(), false);
  std::vector<bool> seen(tracks_.size(), false);
  if (!tracks_.empty() && !views.empty()) {
    std::vector<std::vector<double>> cost(views.size());
    for (size_t v = 0; v < views.size(); ++v) {
      cost[v].reserve(tracks_.size());
      for (const Track& track : tracks_) {
        cost[v].push_back(AssociationCost(track, fixed[v], views[v]));
      }
    }
    track_of = AssignLeastCost(cost);
    for (int t : track_of) {
      if (t >= 0) seen[t] = true;
    }
    // Re-identification: the views left, against the tracks not seen.
    std::vector<size_t> left_views, left_tracks;
    for (size_t v = 0; v < views.size(); ++v) {
      if (track_of[v] < 0) left_views.push_back(v);
    }
    for (size_t t = 0; t < tracks_.size(); ++t) {
      if (!seen[t]) left_tracks.push_back(t);
    }
    if (!left_views.empty() && !left_tracks.empty()) {
      std::vector<std::vector<double>> again(left_views.size());
      for (size_t i = 0; i < left_views.size(); ++i) {
        for (size_t t : left_tracks) {
          again[i].push_back(
              ReidentificationCost(tracks_[t], views[left_views[i]]));
        }
      }
      const std::vector<int> resumed = AssignLeastCost(again);
      for (size_t i = 0; i < left_views.size(); ++i) {
        if (resumed[i] < 0) continue;
        const size_t t = left_tracks[resumed[i]];
        track_of[left_views[i]] = static_cast<int>(t);
        reidentified[left_views[i]] = true;
        seen[t] = true;
      }
    }
  }

  // The tracks not seen: a tentative one ends, a confirmed one is lost, a
  // lost one ends once unseen too long.
  TrackedFrame frame;
  std::vector<bool> ends(tracks_.size(), false);
  for (size_t t = 0; t < tracks_.size(); ++t) {
    if (seen[t]) continue;
    Track& track = tracks_[t];
    ++track.missed_frames;
    if (track.summary.state == TrackState::kTentative) {
      ends[t] = true;
      continue;
    }
    track.summary.state = TrackState::kLost;
    if (track.missed_frames >= options_.max_lost_frames ||
        stamp - track.summary.last_stamp > options_.max_lost_seconds) {
      ends[t] = true;
    }
  }
  for (size_t v = 0; v < views.size(); ++v) {
    if (track_of[v] >= 0) {
      Observe(tracks_[track_of[v]], stamp, fixed[v], std::move(views[v]));
      tracks_[track_of[v]].summary.reidentified = reidentified[v];
    }
  }
  std::vector<TrackId> observed(views.size(), 0);
  for (size_t v = 0; v < views.size(); ++v) {
    if (track_of[v] >= 0) observed[v] = tracks_[track_of[v]].summary.track_id;
  }
  // New tracks need room: the longest-lost tracks end first.
  size_t kept = tracks_.size() - std::count(ends.begin(), ends.end(), true);
  const size_t fresh = std::count(track_of.begin(), track_of.end(), -1);
  while (kept + fresh > static_cast<size_t>(options_.max_tracks)) {
    size_t oldest = tracks_.size();
    for (size_t t = 0; t < tracks_.size(); ++t) {
      if (ends[t] || tracks_[t].summary.state != TrackState::kLost) continue;
      if (oldest == tracks_.size() ||
          tracks_[t].summary.last_stamp < tracks_[oldest].summary.last_stamp) {
        oldest = t;
      }
    }
    // Every track not lost was seen in this frame, and a frame has at most
    // max_tracks views: a lost track is always there to end.
    ends[oldest] = true;
    --kept;
  }
  std::vector<Track> remaining;
  remaining.reserve(kept + fresh);
  for (size_t t = 0; t < tracks_.size(); ++t) {
    if (ends[t]) {
      frame.ended.push_back(tracks_[t].summary.track_id);
    } else {
      remaining.push_back(std::move(tracks_[t]));
    }
  }
  tracks_ = std::move(remaining);
  for (size_t v = 0; v < views.size(); ++v) {
    if (track_of[v] >= 0) continue;
    Track track(next_id_++, options_);
    track.summary.first_stamp = stamp;
    Observe(track, stamp, fixed[v], std::move(views[v]));
    observed[v] = track.summary.track_id;
    tracks_.push_back(std::move(track));
  }
  frame.objects.reserve(observed.size());
  for (TrackId id : observed) frame.objects.push_back(Find(id)->summary);
  return frame;
}

void Tracker::Observe(Track& track, double stamp,
                      const SceneObjectGeometry& geometry, TrackedView view) {
  TrackSummary& summary = track.summary;
  if (summary.frames_seen == 0 ||
      !Contains(track.whole, geometry,
                kPartMargin * options_.max_centroid_distance)) {
    track.whole = geometry;
  }
  ++summary.frames_seen;
  summary.last_stamp = stamp;
  summary.geometry = geometry;
  summary.reidentified = false;
  summary.state = summary.frames_seen >= options_.confirm_frames
                      ? TrackState::kConfirmed
                      : TrackState::kTentative;
  track.missed_frames = 0;
  track.fusion.Add(ViewEvidence(view.recognition, options_.fusion_temperature));
  summary.fused_label = track.fusion.label();
  summary.confidence = track.fusion.confidence();
  summary.votes = track.fusion.votes();
  Keep(track, KeptView{std::move(view.view),
                       ViewToTeach{std::move(view.view_ref), stamp}});
}

void Tracker::Keep(Track& track, KeptView view) {
  const size_t n = track.views.size();
  std::vector<float> to(n);
  for (size_t i = 0; i < n; ++i)
    to[i] = Distance(view.view, track.views[i].view);
  track.latest = view;
  size_t slot = n;
  if (n == static_cast<size_t>(options_.views_per_track)) {
    // The kept view nearest to the others, and how near.
    slot = 0;
    float least = std::numeric_limits<float>::infinity();
    for (size_t i = 0; i < n; ++i) {
      float nearest = std::numeric_limits<float>::infinity();
      for (size_t j = 0; j < n; ++j) {
        if (j != i) nearest = std::min(nearest, track.distances[i][j]);
      }
      if (nearest < least) {
        least = nearest;
        slot = i;
      }
    }
    float apart = std::numeric_limits<float>::infinity();
    for (size_t j = 0; j < n; ++j) {
      if (j != slot) apart = std::min(apart, to[j]);
    }
    // With one view kept, the latest replaces it.
    if (n > 1 && apart <= least) slot = n;  // not kept: too like the others
  }
  if (slot == n && n < static_cast<size_t>(options_.views_per_track)) {
    track.views.push_back(view);
    for (size_t i = 0; i < n; ++i) track.distances[i].push_back(to[i]);
    to.push_back(0);
    track.distances.push_back(to);
  } else if (slot < n) {
    track.views[slot] = view;
    to[slot] = 0;
    for (size_t i = 0; i < n; ++i) track.distances[i][slot] = to[i];
    track.distances[slot] = to;
  }
  // `to` now holds the latest's distance to each kept view (0 to itself).
  track.latest_distances = std::move(to);
}

absl::StatusOr<std::vector<ViewToTeach>> Tracker::ViewsToTeach(
    TrackId track_id, int count) const {
  if (count < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("views is ", count, "; it must be at least 1"));
  }
  const Track* track = Find(track_id);
  if (track == nullptr) {
    return absl::NotFoundError(absl::StrCat(
        "track ", track_id, " is not kept (never made, or ended)"));
  }
  std::vector<ViewToTeach> chosen = {track->latest.taught_by};
  // Farthest-point: each next view the one farthest from those chosen.
  std::vector<float> from_chosen = track->latest_distances;
  std::vector<bool> taken(track->views.size(), false);
  for (size_t i = 0; i < track->views.size(); ++i) {
    if (track->views[i].taught_by.view_ref ==
        track->latest.taught_by.view_ref) {
      taken[i] = true;
    }
  }
  while (chosen.size() < static_cast<size_t>(count)) {
    size_t next = track->views.size();
    for (size_t i = 0; i < track->views.size(); ++i) {
      if (taken[i]) continue;
      if (next == track->views.size() || from_chosen[i] > from_chosen[next]) {
        next = i;
      }
    }
    if (next == track->views.size()) break;
    taken[next] = true;
    chosen.push_back(track->views[next].taught_by);
    for (size_t i = 0; i < track->views.size(); ++i) {
      from_chosen[i] = std::min(from_chosen[i], track->distances[next][i]);
    }
  }
  return chosen;
}

absl::Status Tracker::Taught(TrackId track_id, const std::string& label) {
  Track* track = Find(track_id);
  if (track == nullptr) {
    return absl::NotFoundError(absl::StrCat(
        "track ", track_id, " is not kept (never made, or ended)"));
  }
  track->fusion.Teach(label);
  track->summary.fused_label = track->fusion.label();
  track->summary.confidence = track->fusion.confidence();
  track->summary.votes = track->fusion.votes();
  return absl::OkStatus();
}

size_t Tracker::view_count() const {
  size_t views = 0;
  for (const Track& track : tracks_) views += track.views.size() + 1;
  return views;
}

Tracker::Track* Tracker::Find(TrackId track_id) {
  auto at = std::lower_bound(tracks_.begin(), tracks_.end(), track_id,
                             [](const Track& track, TrackId id) {
                               return track.summary.track_id < id;
                             });
  return at != tracks_.end() && at->summary.track_id == track_id ? &*at
                                                                 : nullptr;
}

const Tracker::Track* Tracker::Find(TrackId track_id) const {
  return const_cast<Tracker*>(this)->Find(track_id);
}

}  // namespace objmem
