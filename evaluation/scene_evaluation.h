#ifndef OBJMEM_EVALUATION_SCENE_EVALUATION_H_
#define OBJMEM_EVALUATION_SCENE_EVALUATION_H_

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "evaluation/evaluation_dataset.h"
#include "evaluation/fold_memories.h"
#include "evaluation/synthetic_scene.h"
#include "recognition/recognition_options.h"
#include "scene/scene_options.h"

namespace objmem {

struct SceneEvaluationOptions {
  int scenes = 50;  // >= 1
  int objects = 3;  // views per scene, 1 to 8
  int folds = 10;   // a scene's views come from one fold; its memory the rest
  SyntheticSceneOptions rendering;  // gap, edge, seed, sensor
  SceneOptions segmentation;
  RecognitionOptions recognition;
  // The memories are taught each view as a robot teaches
  // (TeachAsSeenOnTheTable with the rendering's seed and sensor). A view not
  // found whole is taught nothing (SceneEvaluationResult::not_taught). Off:
  // the dataset's views as they are.
  bool teach_from_scenes = false;
};

// How the found objects match the true ones. A true object is found when
// one found object holds at least half of its pixels and is at least half
// made of them; split when no found object does but two or more found
// objects are each at least half made of it; merged when a found object
// holds at least half of it and of another true object; missed otherwise.
// A found object that is at least half made of no true object and holds
// half of none is spurious.
struct DetectionCounts {
  int truth = 0;
  int found = 0;
  int missed = 0;
  int split = 0;
  int merged = 0;
  int spurious = 0;
};

// Milliseconds per stage (medians over the scenes).
struct SceneStageMedians {
  double voxels = 0, plane = 0, objects = 0, describe = 0, total = 0;
};

// One category's share of a scene evaluation.
struct SceneCategoryCounts {
  int truth = 0;       // its views placed in the scenes
  int found = 0;       // found whole (DetectionCounts::found)
  int recognized = 0;  // of those, recognized as this category
};

struct SceneEvaluationResult {
  DetectionCounts detection;
  // Per category of the dataset (its index in teaching.categories).
  std::vector<SceneCategoryCounts> by_category;
  // Of the found objects: how many recognized as their true category, with
  // the memory taught from the other folds.
  int recognized = 0;
  int recognized_correct = 0;
  // The same views recognized alone (as the dataset has them) by the same
  // memories.
  int alone = 0;
  int alone_correct = 0;
  // With teach_from_scenes: the views not found whole alone on the table.
  int not_taught = 0;
  SceneStageMedians times;
};

// Teaches `memories` (before their first MemoryWithout) each of the
// dataset's views as a robot's camera sees it alone in the middle of the
// table (RenderSyntheticScene with `sensor` and a seed of its own, seed ·
// 1,000,033 + its index), found by DetectSceneObjects and described as a
// frame's objects are; a view no found object holds whole is taught
// nothing. Returns how many were not; the error of a rendering or a
// detection.
absl::StatusOr<int> TeachAsSeenOnTheTable(
    FoldMemories& memories, const EvaluationDataset& dataset, uint64_t seed,
    const SensorModel& sensor, const SceneOptions& segmentation,
    const RecognitionOptions& recognition);

// The scene evaluation: `scenes` synthetic frames (RenderSyntheticScene) of
// `objects` views each, drawn with the rendering seed from one fold of a
// stratified k-fold split (scene s uses fold s mod k); each is segmented
// and described (DetectSceneObjects) and its objects matched to the truth
// and recognized by a 1-NN memory of every view of the other folds.
// InvalidArgument for options out of range.
absl::StatusOr<SceneEvaluationResult> EvaluateScenes(
    const EvaluationDataset& dataset, const SceneEvaluationOptions& options);

// One rendered scene for a figure: five of the dataset's views (spread over
// its categories) on a table, the objects found in it, each labelled by a
// memory of every other view, with the eight corners of its box.
struct SceneFigure {
  SyntheticScene scene;
  struct Object {
    std::string label;  // "" when unknown
    std::array<std::array<float, 3>, 8> corners;
  };
  std::vector<Object> objects;
};
// The error of the step that failed (rendering, detection, the memory, a
// view's description or teaching, a recognition), naming it.
absl::StatusOr<SceneFigure> RenderSceneFigure(
    const EvaluationDataset& dataset, const SceneEvaluationOptions& options);

// The matching of DetectionCounts for one scene (scene_evaluation_test).
// `truth` and `found` are index lists into the same cloud. With
// `match`, match[f] is the true object found object f found (or -1).
DetectionCounts MatchObjects(const std::vector<std::vector<int>>& truth,
                             const std::vector<std::vector<int>>& found,
                             std::vector<int>* match = nullptr);

}  // namespace objmem

#endif  // OBJMEM_EVALUATION_SCENE_EVALUATION_H_
