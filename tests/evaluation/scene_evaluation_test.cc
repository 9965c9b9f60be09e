// MatchObjects, on which every figure of `objmem-lab evaluate scenes` rests:
// small hand-made scenes, one per outcome, each count checked exactly.
#include "evaluation/scene_evaluation.h"

#include <gtest/gtest.h>

#include <limits>
#include <memory>
#include <numeric>
#include <optional>
#include <vector>

#include "cloud_io/cloud_io.h"
#include "evaluation/evaluation_dataset.h"
#include "evaluation/fold_memories.h"
#include "memory/perceptual_memory.h"
#include "recognition/object_view.h"
#include "recognition/recognition_options.h"
#include "scene/scene_detection.h"
#include "scene/table_top_segmentation.h"
#include "tests/test_data.h"

namespace objmem {
namespace {

// Pixels [first, first + count).
std::vector<int> Pixels(int first, int count) {
  std::vector<int> pixels(count);
  std::iota(pixels.begin(), pixels.end(), first);
  return pixels;
}

std::vector<int> Join(std::vector<int> a, const std::vector<int>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

void ExpectCounts(const DetectionCounts& got, int truth, int found, int missed,
                  int split, int merged, int spurious) {
  EXPECT_EQ(got.truth, truth);
  EXPECT_EQ(got.found, found);
  EXPECT_EQ(got.missed, missed);
  EXPECT_EQ(got.split, split);
  EXPECT_EQ(got.merged, merged);
  EXPECT_EQ(got.spurious, spurious);
}

TEST(SceneEvaluationTest, AnObjectFoundWholeIsFoundAndMatched) {
  const std::vector<std::vector<int>> truth = {Pixels(0, 100), Pixels(100, 50)};
  // The first found exactly; the second with 20 of its 50 pixels lost and
  // 10 of the table added: still half of it, and half made of it.
  const std::vector<std::vector<int>> found = {
      Pixels(0, 100), Join(Pixels(100, 30), Pixels(900, 10))};
  std::vector<int> match;
  ExpectCounts(MatchObjects(truth, found, &match), 2, 2, 0, 0, 0, 0);
  EXPECT_EQ(match, (std::vector<int>{0, 1}));
}

TEST(SceneEvaluationTest, TwoObjectsInOneClusterAreMerged) {
  const std::vector<std::vector<int>> truth = {Pixels(0, 100),
                                               Pixels(100, 100)};
  // The two and a little of the table: half made of neither.
  const std::vector<std::vector<int>> found = {
      Join(Pixels(0, 200), Pixels(900, 10))};
  std::vector<int> match;
  ExpectCounts(MatchObjects(truth, found, &match), 2, 0, 0, 0, 2, 0);
  EXPECT_EQ(match, (std::vector<int>{-1}));
  // A merge that keeps most of one object: that one is found, the smaller
  // one it swallowed merged.
  const std::vector<std::vector<int>> mostly = {Pixels(0, 100),
                                                Pixels(100, 20)};
  ExpectCounts(MatchObjects(mostly, {Pixels(0, 120)}, &match), 2, 1, 0, 0, 1,
               0);
  EXPECT_EQ(match, (std::vector<int>{0}));
}

TEST(SceneEvaluationTest, AnObjectCutInPiecesIsSplit) {
  const std::vector<std::vector<int>> truth = {Pixels(0, 90)};
  const std::vector<std::vector<int>> found = {Pixels(0, 30), Pixels(30, 30),
                                               Pixels(60, 30)};
  std::vector<int> match;
  ExpectCounts(MatchObjects(truth, found, &match), 1, 0, 0, 1, 0, 0);
  EXPECT_EQ(match, (std::vector<int>{-1, -1, -1}));
  // One piece alone is neither split nor found: missed.
  ExpectCounts(MatchObjects(truth, {Pixels(0, 30)}), 1, 0, 1, 0, 0, 0);
}

TEST(SceneEvaluationTest, UnfoundObjectsAreMissedAndStrayClustersSpurious) {
  const std::vector<std::vector<int>> truth = {Pixels(0, 100),
                                               Pixels(100, 100)};
  // Nothing of the second found; a cluster of the table and a cluster
  // mostly of the table with a few of the first's pixels.
  const std::vector<std::vector<int>> found = {
      Pixels(0, 100), Pixels(500, 40), Join(Pixels(0, 5), Pixels(600, 40))};
  ExpectCounts(MatchObjects(truth, found), 2, 1, 1, 0, 0, 2);
  // No found object at all, and no truth at all.
  ExpectCounts(MatchObjects(truth, {}), 2, 0, 2, 0, 0, 0);
  ExpectCounts(MatchObjects({}, {Pixels(0, 10)}), 0, 0, 0, 0, 0, 1);
}

TEST(SceneEvaluationTest, HalfIsEnoughOnBothSides) {
  // Exactly half of the object, and exactly half made of it: found.
  const std::vector<std::vector<int>> truth = {Pixels(0, 100)};
  ExpectCounts(MatchObjects(truth, {Join(Pixels(0, 50), Pixels(800, 50))}), 1,
               1, 0, 0, 0, 0);
  // One pixel less of the object: it holds less than half, and is less
  // than half made of it: missed, and the cluster spurious.
  ExpectCounts(MatchObjects(truth, {Join(Pixels(0, 49), Pixels(800, 51))}), 1,
               0, 1, 0, 0, 1);
}

// Issue 44 §3: the memories can be taught other descriptions of the views
// (a robot's, from scenes): each given one replaces the view's own, and a
// view given none is left out of every memory.
TEST(FoldMemoriesTest, TeachFromReplacesTheViewsAndLeavesOutTheMissing) {
  absl::StatusOr<EvaluationDataset> dataset =
      LoadEvaluationDataset(testing::SampleDataDir());
  ASSERT_TRUE(dataset.ok()) << dataset.status();
  const RecognitionOptions options = ServiceDefaultRecognitionOptions();
  absl::StatusOr<FoldMemories> memories =
      FoldMemories::Create(*dataset, options, 2, 1);
  ASSERT_TRUE(memories.ok()) << memories.status();
  const std::vector<ObjectView>& views = memories->views();
  std::vector<std::optional<ObjectView>> taught(views.begin(), views.end());
  // Outside fold 0: the first view left out, the second taught the third's
  // description.
  std::vector<int> others = memories->ViewsOf(1);
  ASSERT_GE(others.size(), 3u);
  taught[others[0]] = std::nullopt;
  taught[others[1]] = views[others[2]];
  memories->TeachFrom(taught);
  absl::StatusOr<PerceptualMemory*> memory = memories->MemoryWithout(0);
  ASSERT_TRUE(memory.ok()) << memory.status();
  EXPECT_EQ((*memory)->size(), others.size() - 1);
  // The second's own description is no longer in the memory; the third's
  // is, twice.
  absl::StatusOr<RecognitionResult> second =
      (*memory)->Recognize(views[others[1]], 1);
  ASSERT_TRUE(second.ok());
  EXPECT_GT(second->distance, 0);
  absl::StatusOr<RecognitionResult> third =
      (*memory)->Recognize(views[others[2]], 2);
  ASSERT_TRUE(third.ok());
  ASSERT_EQ(third->neighbours.size(), 2u);
  EXPECT_EQ(third->neighbours[0].distance, 0);
  EXPECT_EQ(third->neighbours[1].distance, 0);
}

// With teach_from_scenes, the committed samples, each seen alone on the
// table, teach the memories: the detection of the scenes is what it was
// (teaching changes no segmentation), and no view is lost alone on the
// table.
TEST(SceneEvaluationTest, AMemoryTaughtFromScenesSeesTheSameScenes) {
  absl::StatusOr<EvaluationDataset> dataset =
      LoadEvaluationDataset(testing::SampleDataDir());
  ASSERT_TRUE(dataset.ok()) << dataset.status();
  SceneEvaluationOptions options;
  options.scenes = 4;
  options.objects = 2;
  options.folds = 2;
  options.recognition = ServiceDefaultRecognitionOptions();
  absl::StatusOr<SceneEvaluationResult> from_views =
      EvaluateScenes(*dataset, options);
  options.teach_from_scenes = true;
  absl::StatusOr<SceneEvaluationResult> from_scenes =
      EvaluateScenes(*dataset, options);
  ASSERT_TRUE(from_views.ok()) << from_views.status();
  ASSERT_TRUE(from_scenes.ok()) << from_scenes.status();
  EXPECT_EQ(from_views->not_taught, 0);
  EXPECT_EQ(from_scenes->not_taught, 0);
  EXPECT_EQ(from_scenes->detection.found, from_views->detection.found);
  EXPECT_EQ(from_scenes->detection.merged, from_views->detection.merged);
  EXPECT_EQ(from_scenes->recognized, from_views->recognized);
  EXPECT_GT(from_scenes->recognized, 0);
}

// split_touching on touching objects (no gap), 4 scenes of the restaurant
// set (a memory of nine folds judging; the samples' memories of nine views
// are too few to judge by): the memory's judgement of LCCP's parts finds
// more of them whole and merges fewer than the Euclidean path; five
// centimetres apart, it cuts nothing (every object found, as without).
TEST(SceneEvaluationTest, SplitTouchingFindsTouchingObjectsApart) {
  OBJMEM_REQUIRE_DATASET(root);
  absl::StatusOr<EvaluationDataset> dataset = LoadEvaluationDataset(*root);
  ASSERT_TRUE(dataset.ok()) << dataset.status();
  SceneEvaluationOptions options;
  options.scenes = 4;
  options.objects = 3;
  options.recognition = ServiceDefaultRecognitionOptions();
  const auto evaluate = [&](double gap, bool split) {
    options.rendering.gap = gap;
    options.segmentation.split_touching = split;
    absl::StatusOr<SceneEvaluationResult> result =
        EvaluateScenes(*dataset, options);
    EXPECT_TRUE(result.ok()) << result.status();
    return result.ok() ? result->detection : DetectionCounts{};
  };
  const DetectionCounts touching = evaluate(0, false);
  const DetectionCounts cut = evaluate(0, true);
  EXPECT_GT(touching.merged, 0);
  EXPECT_LT(cut.merged, touching.merged);
  EXPECT_GT(cut.found, touching.found);
  const DetectionCounts apart = evaluate(0.05, true);
  EXPECT_EQ(apart.found, apart.truth);
  EXPECT_EQ(apart.split, 0);
  EXPECT_EQ(apart.spurious, 0);
}

// The real frame's mug beside a memory of the whole restaurant set: LCCP
// cuts it (handle and body), and the memory knows the mug better than its
// parts, so one object stands.
TEST(SceneEvaluationTest, TheRealMugStaysWholeBesideARealMemory) {
  OBJMEM_REQUIRE_DATASET(root);
  OBJMEM_REQUIRE_REAL_SCENE(path);
  absl::StatusOr<EvaluationDataset> dataset = LoadEvaluationDataset(*root);
  ASSERT_TRUE(dataset.ok()) << dataset.status();
  const RecognitionOptions recognition = ServiceDefaultRecognitionOptions();
  absl::StatusOr<std::unique_ptr<PerceptualMemory>> memory =
      PerceptualMemory::Create(recognition);
  ASSERT_TRUE(memory.ok());
  (*memory)->BeginBulkInsert();
  for (size_t v = 0; v < dataset->clouds.size(); ++v) {
    absl::StatusOr<ObjectView> view =
        DescribePreparedCloud(dataset->clouds[v], recognition);
    ASSERT_TRUE(view.ok()) << view.status();
    ASSERT_TRUE(
        (*memory)
            ->Teach(dataset->teaching
                        .categories[dataset->teaching.category_of_view[v]],
                    *std::move(view), Provenance{})
            .ok());
  }
  (*memory)->EndBulkInsert();
  absl::StatusOr<SceneCloud> scene = LoadSceneFile(*path);
  ASSERT_TRUE(scene.ok()) << scene.status();
  SceneOptions split;
  split.split_touching = true;
  absl::StatusOr<TableTopSegmentation> proposed =
      SegmentTableTop(*scene, split);
  ASSERT_TRUE(proposed.ok());
  ASSERT_EQ(proposed->parts.size(), 1u);
  ASSERT_GE(proposed->parts[0].points.size(), 2u);
  absl::StatusOr<DetectedScene> detected = DetectSceneObjects(
      *scene, split, recognition, [&](const DetectedObject& object) {
        return (*memory)->NearestDistance(object.view);
      });
  ASSERT_TRUE(detected.ok()) << detected.status();
  EXPECT_EQ(detected->objects_split, 0);
  ASSERT_EQ(detected->objects.size(), 1u);
  EXPECT_EQ(detected->objects[0].indices, proposed->objects[0]);
}

// RenderSyntheticScene's refusals, each naming the field and its limit.
TEST(SyntheticSceneTest, BadOptionsAreRefusedByName) {
  PointCloud view;
  view.xyz = {0, 0, 0, 0.01f, 0, 0, 0, 0.01f, 0.02f};
  view.rgb = {10, 20, 30, 10, 20, 30, 10, 20, 30};
  const struct {
    void (*set)(SyntheticSceneOptions&);
    std::string message;
  } cases[] = {
      {[](SyntheticSceneOptions& o) { o.gap = -0.01; },
       "gap is -0.01; it must be a finite value >= 0"},
      {[](SyntheticSceneOptions& o) { o.sensor.noise = -1; },
       "sensor.noise is -1; it must be a finite value >= 0"},
      {[](SyntheticSceneOptions& o) {
         o.sensor.noise = std::numeric_limits<double>::infinity();
       },
       "sensor.noise is inf"},
      {[](SyntheticSceneOptions& o) {
         o.positions = {{0, 0}, {0.1, 0}};
       },
       "positions has 2 for 1 views"},
  };
  for (const auto& c : cases) {
    SyntheticSceneOptions options;
    c.set(options);
    absl::StatusOr<SyntheticScene> scene =
        RenderSyntheticScene({&view}, options);
    EXPECT_EQ(scene.status().code(), absl::StatusCode::kInvalidArgument)
        << c.message;
    EXPECT_NE(scene.status().message().find(c.message), std::string::npos)
        << scene.status();
  }
  const PointCloud empty;
  EXPECT_NE(RenderSyntheticScene({&empty}, {})
                .status()
                .message()
                .find("view 0 has no points"),
            std::string::npos);
  EXPECT_TRUE(RenderSyntheticScene({&view}, {}).ok());
}

}  // namespace
}  // namespace objmem
