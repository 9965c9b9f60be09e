// The tracking measures on hand-made sequences where every count is known
// (../shared/docs/tracking-metrics.md asks for these): a perfect run, one
// identity switch, one fragmentation, a swap of two ids, a false positive
// and a miss, an object too little visible to count, the matching rule's
// 50 % both ways, and the calibration table.
#include "evaluation/tracking_metrics.h"

#include <gtest/gtest.h>

#include <numeric>

namespace objmem {
namespace {

using Object = TrackedFrameTruth::Object;
using Output = TrackedFrameTruth::Output;

std::vector<int> Points(int first, int count) {
  std::vector<int> points(count);
  std::iota(points.begin(), points.end(), first);
  return points;
}

// Object `id` of `category` on points [100·id, 100·id + 100).
Object Truth(int64_t id, const std::string& category = "cup") {
  return {id, category, Points(100 * static_cast<int>(id), 100), true};
}

// Track `track` on object `id`'s points, labelled `label`.
Output On(int64_t id, int64_t track, const std::string& label = "cup",
          double confidence = 0.95) {
  return {track, Points(100 * static_cast<int>(id), 100), label, label,
          confidence};
}

TEST(TrackingMetricsTest, APerfectRunScoresOne) {
  std::vector<TrackedFrameTruth> frames(5);
  for (TrackedFrameTruth& frame : frames) {
    frame.truth = {Truth(1), Truth(2, "bowl")};
    frame.outputs = {On(1, 10), On(2, 20, "bowl")};
  }
  const TrackingMetrics m = MeasureTracking(frames);
  EXPECT_EQ(m.gt, 10);
  EXPECT_EQ(m.fn + m.fp + m.idsw + m.frag, 0);
  EXPECT_DOUBLE_EQ(m.mota, 1);
  EXPECT_DOUBLE_EQ(m.idf1, 1);
  EXPECT_EQ(m.idtp, 10);
  EXPECT_DOUBLE_EQ(m.fused_accuracy, 1);
  EXPECT_EQ(m.tracks_matched, 2);
  EXPECT_DOUBLE_EQ(m.end_accuracy, 1);
}

TEST(TrackingMetricsTest, OneSwitchIsCountedOnce) {
  // Object 1 is track 10 for three frames, then track 11 for three.
  std::vector<TrackedFrameTruth> frames(6);
  for (int f = 0; f < 6; ++f) {
    frames[f].truth = {Truth(1)};
    frames[f].outputs = {On(1, f < 3 ? 10 : 11)};
  }
  const TrackingMetrics m = MeasureTracking(frames);
  EXPECT_EQ(m.idsw, 1);
  EXPECT_EQ(m.frag, 0);
  EXPECT_DOUBLE_EQ(m.mota, 1 - 1.0 / 6);
  // One trajectory gets one track: 3 of 6 shared.
  EXPECT_EQ(m.idtp, 3);
  EXPECT_EQ(m.idfn, 3);
  EXPECT_EQ(m.idfp, 3);
  EXPECT_DOUBLE_EQ(m.idf1, 0.5);
  EXPECT_NEAR(m.idsw_per_1000, 1000.0 / 6, 1e-9);
}

TEST(TrackingMetricsTest, AFragmentationIsAnInterruptedMatch) {
  // Matched, missed for two frames, matched again by the same track.
  std::vector<TrackedFrameTruth> frames(5);
  for (int f = 0; f < 5; ++f) {
    frames[f].truth = {Truth(1)};
    if (f != 1 && f != 2) frames[f].outputs = {On(1, 10)};
  }
  const TrackingMetrics m = MeasureTracking(frames);
  EXPECT_EQ(m.fn, 2);
  EXPECT_EQ(m.frag, 1);
  EXPECT_EQ(m.idsw, 0);
  EXPECT_DOUBLE_EQ(m.mota, 1 - 2.0 / 5);
  EXPECT_DOUBLE_EQ(m.idf1, 2.0 * 3 / (2.0 * 3 + 0 + 2));
}

TEST(TrackingMetricsTest, ASwapOfTwoIdsIsTwoSwitches) {
  std::vector<TrackedFrameTruth> frames(4);
  for (int f = 0; f < 4; ++f) {
    frames[f].truth = {Truth(1), Truth(2)};
    frames[f].outputs = f < 2 ? std::vector<Output>{On(1, 10), On(2, 20)}
                              : std::vector<Output>{On(1, 20), On(2, 10)};
  }
  const TrackingMetrics m = MeasureTracking(frames);
  EXPECT_EQ(m.idsw, 2);
  EXPECT_EQ(m.gt, 8);
  EXPECT_DOUBLE_EQ(m.mota, 1 - 2.0 / 8);
  EXPECT_EQ(m.idtp, 4);  // each trajectory keeps half its frames
  EXPECT_DOUBLE_EQ(m.idf1, 0.5);
}

TEST(TrackingMetricsTest, FalsePositivesMissesAndUncountedObjects) {
  std::vector<TrackedFrameTruth> frames(2);
  // Frame 0: object 1 found, object 2 missed, a spurious output on points
  // of no object.
  frames[0].truth = {Truth(1), Truth(2)};
  frames[0].outputs = {On(1, 10), {30, Points(5000, 50), "cup", "cup", 0.5}};
  // Frame 1: object 3 is barely visible (not counted): its output is
  // neither a false positive nor a match.
  Object faint = Truth(3);
  faint.counted = false;
  frames[1].truth = {Truth(1), faint};
  frames[1].outputs = {On(1, 10), On(3, 40)};
  const TrackingMetrics m = MeasureTracking(frames);
  EXPECT_EQ(m.gt, 3);
  EXPECT_EQ(m.fn, 1);
  EXPECT_EQ(m.fp, 1);
  EXPECT_EQ(m.outputs, 3);
  EXPECT_DOUBLE_EQ(m.mota, 1 - 2.0 / 3);
  EXPECT_EQ(m.idtp, 2);
  EXPECT_EQ(m.idfp, 1);
  EXPECT_EQ(m.idfn, 1);
}

TEST(TrackingMetricsTest, AMatchHoldsHalfTheObjectAndIsHalfOfIt) {
  TrackedFrameTruth frame;
  frame.truth = {Truth(1)};  // points 100..199
  // 60 of its points and 40 others: a match. 40 of its points: not.
  Output holds = {10, Points(140, 100), "cup", "cup", 1};
  Output too_little = {11, Points(160, 40), "cup", "cup", 1};
  frame.outputs = {holds};
  EXPECT_EQ(MeasureTracking({frame}).fn, 0);
  frame.outputs = {too_little};
  EXPECT_EQ(MeasureTracking({frame}).fn, 1);
  // All its points inside an output three times as large: not a match.
  frame.outputs = {{12, Points(100, 300), "cup", "cup", 1}};
  EXPECT_EQ(MeasureTracking({frame}).fn, 1);
}

TEST(TrackingMetricsTest, CalibrationBinsTheConfidences) {
  std::vector<TrackedFrameTruth> frames(10);
  for (int f = 0; f < 10; ++f) {
    frames[f].truth = {Truth(1, "cup")};
    // 0.95 confident throughout; right in 8 of the 10 frames.
    frames[f].outputs = {On(1, 10, f < 8 ? "cup" : "mug", 0.95)};
  }
  const TrackingMetrics m = MeasureTracking(frames);
  ASSERT_EQ(m.calibration.size(), 10u);
  EXPECT_EQ(m.calibration[9].count, 10);
  EXPECT_DOUBLE_EQ(m.calibration[9].accuracy, 0.8);
  EXPECT_NEAR(m.calibration[9].mean_confidence, 0.95, 1e-12);
  EXPECT_NEAR(m.expected_calibration_error, 0.15, 1e-12);
  EXPECT_DOUBLE_EQ(m.fused_accuracy, 0.8);
  EXPECT_DOUBLE_EQ(m.end_accuracy, 0);  // its last frame said mug
  // Two runs as one: counts summed, ratios over the sums.
  const TrackingMetrics both = CombineTracking({m, MeasureTracking(frames)});
  EXPECT_EQ(both.gt, 2 * m.gt);
  EXPECT_DOUBLE_EQ(both.mota, m.mota);
  EXPECT_EQ(both.calibration[9].count, 20);
  EXPECT_NEAR(both.expected_calibration_error, 0.15, 1e-12);
}

}  // namespace
}  // namespace objmem
