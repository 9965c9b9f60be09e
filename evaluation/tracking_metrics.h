#ifndef OBJMEM_EVALUATION_TRACKING_METRICS_H_
#define OBJMEM_EVALUATION_TRACKING_METRICS_H_

#include <cstdint>
#include <string>
#include <vector>

namespace objmem {

// One frame of a tracked sequence as the evaluation sees it: what is truly
// there (rendered, with its object ids) and what the tracker answered.
struct TrackedFrameTruth {
  struct Object {
    int64_t object_id = 0;
    std::string category;
    std::vector<int> points;  // indices into the frame, ascending
    // Visible enough to count (at least min_object_voxels): objects that
    // are not are left out of GT, and an output that matches one is no
    // false positive.
    bool counted = true;
  };
  struct Output {
    int64_t track_id = 0;
    std::vector<int> points;  // ascending
    std::string label;        // the frame's own
    std::string fused_label;
    double confidence = 0;
  };
  std::vector<Object> truth;
  std::vector<Output> outputs;
};

// The reliability of the reported confidences: per bin of width 1/bins,
// the fused labels reported there and the share of them that were right.
struct CalibrationBin {
  double low = 0, high = 0;
  int64_t count = 0;
  double mean_confidence = 0;
  double accuracy = 0;  // 0 when empty
};

// The standard multi-object tracking measures, as
// ../shared/docs/tracking-metrics.md pins them down: CLEAR MOT (Bernardin
// and Stiefelhagen 2008) over per-frame one-to-one matches (an output holds
// at least half of a true object's points and is at least half made of
// them; the previous frame's pairing kept while it matches, the rest by the
// largest overlap), and the identity measures (Ristani et al. 2016) over
// the one-to-one assignment of whole trajectories to whole tracks that
// shares the most object-frames.
struct TrackingMetrics {
  int64_t frames = 0;
  int64_t gt = 0;       // true object-frames counted
  int64_t outputs = 0;  // output object-frames (those matching an uncounted
                        // object excluded)
  int64_t fn = 0, fp = 0, idsw = 0, frag = 0;
  int64_t idtp = 0, idfp = 0, idfn = 0;
  double mota = 0;  // 1 − (FN + FP + IDSW) / GT; can be negative
  double idf1 = 0;  // 2·IDTP / (2·IDTP + IDFP + IDFN)
  double idsw_per_1000 = 0;
  // Recognition of the matched outputs against the true category: the
  // frame's own label, the fused label, and each track's fused label in
  // the last frame it was matched.
  int64_t matched = 0;
  double frame_accuracy = 0;
  double fused_accuracy = 0;
  int64_t tracks_matched = 0;
  double end_accuracy = 0;
  // The fused labels' confidences, in ten bins, and the expected
  // calibration error (the bins' |accuracy − mean confidence| weighted by
  // their counts).
  std::vector<CalibrationBin> calibration;
  double expected_calibration_error = 0;
};

// The measures of one sequence, frame after frame. Each frame's point
// lists must be ascending; an output or object id may appear once per
// frame.
TrackingMetrics MeasureTracking(const std::vector<TrackedFrameTruth>& frames);

// Several sequences' measures as one: the counts summed and the ratios
// taken over the sums.
TrackingMetrics CombineTracking(const std::vector<TrackingMetrics>& runs);

}  // namespace objmem

#endif  // OBJMEM_EVALUATION_TRACKING_METRICS_H_
