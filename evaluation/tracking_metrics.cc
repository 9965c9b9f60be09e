#include "evaluation/tracking_metrics.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <utility>

#include "tracking/linear_assignment.h"

namespace objmem {
namespace {

constexpr int kCalibrationBins = 10;

size_t Shared(const std::vector<int>& a, const std::vector<int>& b) {
  size_t shared = 0;
  for (size_t i = 0, j = 0; i < a.size() && j < b.size();) {
    if (a[i] < b[j]) {
      ++i;
    } else if (b[j] < a[i]) {
      ++j;
    } else {
      ++shared;
      ++i;
      ++j;
    }
  }
  return shared;
}

// The 50 % rule both ways.
bool Matches(size_t shared, size_t object, size_t output) {
  return shared > 0 && 2 * shared >= object && 2 * shared >= output;
}

double Ratio(double a, double b) { return b == 0 ? 0 : a / b; }

// The measures that are ratios of the counts.
void Finish(TrackingMetrics& m) {
  m.mota = m.gt == 0 ? 0 : 1.0 - Ratio(m.fn + m.fp + m.idsw, m.gt);
  m.idf1 = Ratio(2.0 * m.idtp, 2.0 * m.idtp + m.idfp + m.idfn);
  m.idsw_per_1000 = 1000 * Ratio(m.idsw, m.gt);
  double weighted = 0;
  int64_t counted = 0;
  for (const CalibrationBin& bin : m.calibration) {
    weighted += bin.count * std::abs(bin.accuracy - bin.mean_confidence);
    counted += bin.count;
  }
  m.expected_calibration_error = Ratio(weighted, counted);
}

}  // namespace

TrackingMetrics MeasureTracking(const std::vector<TrackedFrameTruth>& frames) {
  TrackingMetrics m;
  m.frames = static_cast<int64_t>(frames.size());
  std::vector<int64_t> bin_count(kCalibrationBins, 0),
      bin_right(kCalibrationBins, 0);
  std::vector<double> bin_confidence(kCalibrationBins, 0);
  int64_t frame_right = 0, fused_right = 0;
  // CLEAR MOT's memory: each true object's last matched track, and whether
  // it was matched in the frame before (for fragmentations).
  std::map<int64_t, int64_t> last_track;
  std::map<int64_t, bool> matched_before;
  // The identity measures' table: object-frames each (object, track) pair
  // would share, by the same rule, counted objects only.
  std::map<std::pair<int64_t, int64_t>, int64_t> shared_frames;
  // Each track's last matched frame: its fused label against the object.
  std::map<int64_t, std::pair<std::string, std::string>> track_end;
  for (const TrackedFrameTruth& frame : frames) {
    const size_t n = frame.truth.size(), k = frame.outputs.size();
    std::vector<std::vector<bool>> may(n, std::vector<bool>(k));
    std::vector<std::vector<size_t>> overlap(n, std::vector<size_t>(k));
    for (size_t t = 0; t < n; ++t) {
      for (size_t o = 0; o < k; ++o) {
        overlap[t][o] = Shared(frame.truth[t].points, frame.outputs[o].points);
        may[t][o] = Matches(overlap[t][o], frame.truth[t].points.size(),
                            frame.outputs[o].points.size());
        if (may[t][o] && frame.truth[t].counted) {
          ++shared_frames[{frame.truth[t].object_id,
                           frame.outputs[o].track_id}];
        }
      }
    }
    // One-to-one: last frame's pairings that still match first, then by
    // the largest overlap.
    std::vector<int> output_of(n, -1), truth_of(k, -1);
    for (size_t t = 0; t < n; ++t) {
      auto last = last_track.find(frame.truth[t].object_id);
      if (last == last_track.end()) continue;
      for (size_t o = 0; o < k; ++o) {
        if (truth_of[o] < 0 && may[t][o] &&
            frame.outputs[o].track_id == last->second) {
          output_of[t] = static_cast<int>(o);
          truth_of[o] = static_cast<int>(t);
        }
      }
    }
    std::vector<std::pair<size_t, std::pair<size_t, size_t>>> candidates;
    for (size_t t = 0; t < n; ++t) {
      for (size_t o = 0; o < k; ++o) {
        if (may[t][o]) candidates.push_back({overlap[t][o], {t, o}});
      }
    }
    std::sort(candidates.begin(), candidates.end(),
              [](const auto& a, const auto& b) { return a.first > b.first; });
    for (const auto& [size, pair] : candidates) {
      const auto [t, o] = pair;
      if (output_of[t] >= 0 || truth_of[o] >= 0) continue;
      output_of[t] = static_cast<int>(o);
      truth_of[o] = static_cast<int>(t);
    }
    for (size_t t = 0; t < n; ++t) {
      const TrackedFrameTruth::Object& object = frame.truth[t];
      if (!object.counted) continue;
      ++m.gt;
      if (output_of[t] < 0) {
        ++m.fn;
        if (matched_before.count(object.object_id)) {
          matched_before[object.object_id] = false;
        }
        continue;
      }
      const TrackedFrameTruth::Output& output = frame.outputs[output_of[t]];
      auto last = last_track.find(object.object_id);
      if (last != last_track.end()) {
        if (last->second != output.track_id) ++m.idsw;
        if (!matched_before[object.object_id]) ++m.frag;
      }
      last_track[object.object_id] = output.track_id;
      matched_before[object.object_id] = true;
      ++m.matched;
      frame_right += output.label == object.category;
      const bool right = output.fused_label == object.category;
      fused_right += right;
      track_end[output.track_id] = {output.fused_label, object.category};
      const int bin =
          std::clamp(static_cast<int>(output.confidence * kCalibrationBins), 0,
                     kCalibrationBins - 1);
      ++bin_count[bin];
      bin_right[bin] += right;
      bin_confidence[bin] += output.confidence;
    }
    for (size_t o = 0; o < k; ++o) {
      const bool uncounted =
          truth_of[o] >= 0 && !frame.truth[truth_of[o]].counted;
      if (uncounted) continue;
      ++m.outputs;
      if (truth_of[o] < 0) ++m.fp;
    }
  }
  // IDF1: whole trajectories to whole tracks, the most shared frames.
  std::vector<int64_t> objects, tracks;
  for (const auto& [pair, count] : shared_frames) {
    objects.push_back(pair.first);
    tracks.push_back(pair.second);
  }
  std::sort(objects.begin(), objects.end());
  objects.erase(std::unique(objects.begin(), objects.end()), objects.end());
  std::sort(tracks.begin(), tracks.end());
  tracks.erase(std::unique(tracks.begin(), tracks.end()), tracks.end());
  int64_t most = 0;
  for (const auto& [pair, count] : shared_frames) most = std::max(most, count);
  // Every pair allowed, each costing what it does not share: the least
  // total is the most shared.
  std::vector<std::vector<double>> cost(objects.size(),
                                        std::vector<double>(tracks.size(), 0));
  for (size_t i = 0; i < objects.size(); ++i) {
    for (size_t j = 0; j < tracks.size(); ++j) {
      auto it = shared_frames.find({objects[i], tracks[j]});
      cost[i][j] = static_cast<double>(
          most - (it == shared_frames.end() ? 0 : it->second));
    }
  }
  const std::vector<int> assigned = AssignLeastCost(cost);
  for (size_t i = 0; i < objects.size(); ++i) {
    if (assigned[i] < 0) continue;
    auto it = shared_frames.find({objects[i], tracks[assigned[i]]});
    if (it != shared_frames.end()) m.idtp += it->second;
  }
  m.idfn = m.gt - m.idtp;
  m.idfp = m.outputs - m.idtp;
  m.frame_accuracy = Ratio(frame_right, m.matched);
  m.fused_accuracy = Ratio(fused_right, m.matched);
  int64_t end_right = 0;
  for (const auto& [track, labels] : track_end) {
    end_right += labels.first == labels.second;
  }
  m.tracks_matched = static_cast<int64_t>(track_end.size());
  m.end_accuracy = Ratio(end_right, m.tracks_matched);
  for (int b = 0; b < kCalibrationBins; ++b) {
    CalibrationBin bin;
    bin.low = static_cast<double>(b) / kCalibrationBins;
    bin.high = static_cast<double>(b + 1) / kCalibrationBins;
    bin.count = bin_count[b];
    bin.mean_confidence = Ratio(bin_confidence[b], bin_count[b]);
    bin.accuracy = Ratio(bin_right[b], bin_count[b]);
    m.calibration.push_back(bin);
  }
  Finish(m);
  return m;
}

TrackingMetrics CombineTracking(const std::vector<TrackingMetrics>& runs) {
  TrackingMetrics all;
  double frame_right = 0, fused_right = 0, end_right = 0;
  all.calibration.resize(kCalibrationBins);
  std::vector<double> right(kCalibrationBins, 0),
      confidence(kCalibrationBins, 0);
  for (const TrackingMetrics& run : runs) {
    all.frames += run.frames;
    all.gt += run.gt;
    all.outputs += run.outputs;
    all.fn += run.fn;
    all.fp += run.fp;
    all.idsw += run.idsw;
    all.frag += run.frag;
    all.idtp += run.idtp;
    all.idfp += run.idfp;
    all.idfn += run.idfn;
    all.matched += run.matched;
    frame_right += run.frame_accuracy * run.matched;
    fused_right += run.fused_accuracy * run.matched;
    all.tracks_matched += run.tracks_matched;
    end_right += run.end_accuracy * run.tracks_matched;
    for (size_t b = 0; b < run.calibration.size() && b < kCalibrationBins;
         ++b) {
      const CalibrationBin& bin = run.calibration[b];
      all.calibration[b].low = bin.low;
      all.calibration[b].high = bin.high;
      all.calibration[b].count += bin.count;
      right[b] += bin.accuracy * bin.count;
      confidence[b] += bin.mean_confidence * bin.count;
    }
  }
  for (int b = 0; b < kCalibrationBins; ++b) {
    CalibrationBin& bin = all.calibration[b];
    bin.accuracy = Ratio(right[b], bin.count);
    bin.mean_confidence = Ratio(confidence[b], bin.count);
  }
  all.frame_accuracy = Ratio(frame_right, all.matched);
  all.fused_accuracy = Ratio(fused_right, all.matched);
  all.end_accuracy = Ratio(end_right, all.tracks_matched);
  Finish(all);
  return all;
}

}  // namespace objmem
