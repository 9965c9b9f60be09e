// The tracking evaluation on the committed sample views (the small
// sequence CI runs): every scenario renders, segments, tracks and is
// measured; a still table keeps every id; the arc's camera poses are
// exported by the renderer as the robot's tf would give them; and options
// out of range are refused by name.
#include "evaluation/tracking_evaluation.h"

#include <gtest/gtest.h>

#include "tests/test_data.h"
#include "tracking/camera_pose.h"

namespace objmem {
namespace {

EvaluationDataset Samples() {
  absl::StatusOr<EvaluationDataset> dataset =
      LoadEvaluationDataset(testing::SampleDataDir());
  EXPECT_TRUE(dataset.ok()) << dataset.status();
  return *std::move(dataset);
}

TrackingEvaluationOptions Small() {
  TrackingEvaluationOptions options;
  options.sequences = 5;  // one of each scenario
  options.frames = 12;
  options.objects = 3;
  options.folds = 2;
  options.recognition = ServiceDefaultRecognitionOptions();
  return options;
}

// Issue 43 §2, small: a held-out object taught after A is found on B, K
// views stored at most, and more for a larger K.
TEST(TrackingEvaluationTest, ATaughtTrackIsKnownOnTheNextSequence) {
  const EvaluationDataset dataset = Samples();
  TrackTeachingOptions options;
  options.sequences = 2;
  options.frames = 8;
  options.teach_at = 4;
  options.objects = 3;
  options.folds = 2;
  options.views_taught = {1, 3};
  options.recognition = ServiceDefaultRecognitionOptions();
  absl::StatusOr<std::vector<TrackTeachingRow>> rows =
      EvaluateTrackTeaching(dataset, options);
  ASSERT_TRUE(rows.ok()) << rows.status();
  ASSERT_EQ(rows->size(), 2u);
  for (const TrackTeachingRow& row : *rows) {
    SCOPED_TRACE(row.views_taught);
    EXPECT_EQ(row.sequences, 2);
    EXPECT_GE(row.views_stored, 1);
    EXPECT_LE(row.views_stored, row.views_taught);
    // Unknown before the teach (its category held out), known after.
    EXPECT_GT(row.fused_right, 0.5);
    EXPECT_GT(row.became_right, 0);
  }
  EXPECT_GT((*rows)[1].views_stored, (*rows)[0].views_stored);

  TrackTeachingOptions bad = options;
  bad.teach_at = 1;  // before the track is confirmed (3 frames)
  EXPECT_NE(EvaluateTrackTeaching(dataset, bad)
                .status()
                .message()
                .find("teach_at is 1; it must be in [2, 7]"),
            std::string::npos);
  bad = options;
  bad.views_taught = {0};
  EXPECT_NE(EvaluateTrackTeaching(dataset, bad)
                .status()
                .message()
                .find("views_taught holds 0"),
            std::string::npos);
}

TEST(TrackingEvaluationTest, EveryScenarioIsTrackedAndMeasured) {
  const EvaluationDataset dataset = Samples();
  absl::StatusOr<TrackingEvaluationResult> result =
      EvaluateTracking(dataset, Small());
  ASSERT_TRUE(result.ok()) << result.status();
  ASSERT_EQ(result->by_scenario.size(), 5u);
  for (const auto& [scenario, m] : result->by_scenario) {
    SCOPED_TRACE(TrackingScenarioName(scenario));
    EXPECT_EQ(m.frames, 12);
    EXPECT_GT(m.gt, 0);
    EXPECT_LE(m.fn + m.idsw, m.gt);
    EXPECT_GT(m.matched, 0);
    EXPECT_GE(m.idf1, 0);
    EXPECT_LE(m.idf1, 1);
  }
  // A still table: each object found keeps one track throughout, never
  // interrupted (the samples' fork and plate lie flat, and the segmentation
  // misses part of them: issue 44's, not the tracker's).
  const TrackingMetrics& still = result->by_scenario[0].second;
  ASSERT_EQ(result->by_scenario[0].first, TrackingScenario::kStill);
  EXPECT_EQ(still.gt, 3 * 12);
  EXPECT_EQ(still.idsw, 0);
  EXPECT_EQ(still.frag, 0);
  EXPECT_EQ(still.idtp, still.matched);
  EXPECT_GE(still.matched, 2 * 12);
  // The whole is the scenarios' sum.
  int64_t gt = 0;
  for (const auto& [scenario, m] : result->by_scenario) gt += m.gt;
  EXPECT_EQ(result->all.gt, gt);
  // Deterministic in the seed.
  absl::StatusOr<TrackingEvaluationResult> again =
      EvaluateTracking(dataset, Small());
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->all.idtp, result->all.idtp);
  EXPECT_EQ(again->all.fp, result->all.fp);
}

// With teach_from_scenes, the samples seen alone on the table teach the
// memories: every sample is found whole and taught, the segmentation and so
// the truth counted are what they were, and the same frames are answered.
TEST(TrackingEvaluationTest, AMemoryTaughtFromScenesTracksTheSameFrames) {
  const EvaluationDataset dataset = Samples();
  TrackingEvaluationOptions options = Small();
  options.scenarios = {TrackingScenario::kStill, TrackingScenario::kArc};
  options.sequences = 2;
  absl::StatusOr<TrackingEvaluationResult> from_views =
      EvaluateTracking(dataset, options);
  options.teach_from_scenes = true;
  absl::StatusOr<TrackingEvaluationResult> from_scenes =
      EvaluateTracking(dataset, options);
  ASSERT_TRUE(from_views.ok()) << from_views.status();
  ASSERT_TRUE(from_scenes.ok()) << from_scenes.status();
  EXPECT_EQ(from_views->not_taught, 0);
  EXPECT_EQ(from_scenes->not_taught, 0);
  EXPECT_EQ(from_scenes->all.gt, from_views->all.gt);
  EXPECT_EQ(from_scenes->all.frames, from_views->all.frames);
  EXPECT_GT(from_scenes->all.matched, 0);
  EXPECT_GE(from_scenes->all.frame_accuracy, 0);
  EXPECT_LE(from_scenes->all.frame_accuracy, 1);
}

TEST(TrackingEvaluationTest, TheRenderersCameraPoseIsTheOneTfWouldGive) {
  const EvaluationDataset dataset = Samples();
  for (double azimuth : {0.0, -30.0, 25.0}) {
    SyntheticSceneOptions options;
    options.camera_azimuth_degrees = azimuth;
    absl::StatusOr<SyntheticScene> scene =
        RenderSyntheticScene({&dataset.clouds[0]}, options);
    ASSERT_TRUE(scene.ok());
    const CameraPose pose{scene->camera_position, scene->camera_orientation};
    ASSERT_TRUE(ValidateCameraPose(pose, "pose").ok());
    // Every table point, taken into the world by the pose, lies on the
    // table top (z = 0, within the depth noise); the object stands on it.
    int table = 0;
    for (size_t i = 0; i < scene->cloud.points.size(); i += 97) {
      const float* p = &scene->cloud.points.xyz[3 * i];
      if (!std::isfinite(p[0])) continue;
      const std::array<float, 3> world =
          ToFixedFrame(pose, std::array<float, 3>{p[0], p[1], p[2]});
      if (std::abs(world[2]) < 0.02 && std::abs(world[0]) < 0.55 &&
          world[1] > -0.3 && world[1] < 0.4) {
        ++table;
      }
    }
    EXPECT_GT(table, 500) << azimuth;
  }
}

TEST(TrackingEvaluationTest, ScenariosAreNamedFromOneList) {
  ASSERT_EQ(TrackingScenarios().size(), 5u);
  for (TrackingScenario scenario : TrackingScenarios()) {
    absl::StatusOr<TrackingScenario> parsed =
        ParseTrackingScenario(TrackingScenarioName(scenario));
    ASSERT_TRUE(parsed.ok()) << TrackingScenarioName(scenario);
    EXPECT_EQ(*parsed, scenario);
  }
  EXPECT_EQ(TrackingEvaluationOptions{}.scenarios, TrackingScenarios());
  const absl::StatusOr<TrackingScenario> unknown =
      ParseTrackingScenario("dance");
  EXPECT_EQ(unknown.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(unknown.status().message(),
            "scenario dance is unknown; one of still, arc, occlusion, "
            "come_and_go, moved");
}

TEST(TrackingEvaluationTest, OptionsOutOfRangeAreRefusedByName) {
  const EvaluationDataset dataset = Samples();
  const auto refused = [&](auto change, const std::string& text) {
    TrackingEvaluationOptions options = Small();
    change(options);
    absl::StatusOr<TrackingEvaluationResult> result =
        EvaluateTracking(dataset, options);
    ASSERT_FALSE(result.ok()) << text;
    EXPECT_NE(result.status().message().find(text), std::string::npos)
        << result.status();
  };
  refused([](auto& o) { o.sequences = 0; }, "sequences is 0");
  refused([](auto& o) { o.frames = 1; }, "frames is 1");
  refused([](auto& o) { o.objects = 7; }, "objects is 7");
  refused([](auto& o) { o.pose_noise = -1; }, "pose_noise is -1");
  refused([](auto& o) { o.scenarios.clear(); }, "scenarios is empty");
  refused([](auto& o) { o.tracking.confirm_frames = 0; }, "confirm_frames");
  refused([](auto& o) { o.objects = 5; }, "views for 6 objects");
}

}  // namespace
}  // namespace objmem
