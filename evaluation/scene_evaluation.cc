#include "evaluation/scene_evaluation.h"

#include <algorithm>
#include <chrono>
#include <memory>
#include <optional>
#include <random>
#include <unordered_map>

#include "absl/strings/str_cat.h"
#include "evaluation/fold_memories.h"
#include "memory/perceptual_memory.h"
#include "scene/scene_detection.h"

namespace objmem {
namespace {

double Median(std::vector<double> values) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : (values[n / 2 - 1] + values[n / 2]) / 2;
}

// Each found object's points, as MatchObjects takes them.
std::vector<std::vector<int>> FoundIndices(const DetectedScene& detected) {
  std::vector<std::vector<int>> found;
  for (const DetectedObject& object : detected.objects) {
    found.push_back(object.indices);
  }
  return found;
}

}  // namespace

DetectionCounts MatchObjects(const std::vector<std::vector<int>>& truth,
                             const std::vector<std::vector<int>>& found,
                             std::vector<int>* match) {
  std::unordered_map<int, int> truth_of;
  for (size_t t = 0; t < truth.size(); ++t) {
    for (int p : truth[t]) truth_of[p] = static_cast<int>(t);
  }
  // shared[f][t]: pixels found object f and true object t have in common.
  std::vector<std::vector<int>> shared(found.size(),
                                       std::vector<int>(truth.size(), 0));
  for (size_t f = 0; f < found.size(); ++f) {
    for (int p : found[f]) {
      auto it = truth_of.find(p);
      if (it != truth_of.end()) ++shared[f][it->second];
    }
  }
  const auto holds = [&](size_t f, size_t t) {  // >= half of t
    return 2 * shared[f][t] >= static_cast<int>(truth[t].size()) &&
           !truth[t].empty();
  };
  const auto made_of = [&](size_t f, size_t t) {  // f is >= half t
    return 2 * shared[f][t] >= static_cast<int>(found[f].size()) &&
           !found[f].empty();
  };
  DetectionCounts counts;
  counts.truth = static_cast<int>(truth.size());
  if (match) match->assign(found.size(), -1);
  std::vector<bool> explained(found.size(), false);
  for (size_t t = 0; t < truth.size(); ++t) {
    bool is_found = false, is_merged = false;
    int fragments = 0;
    for (size_t f = 0; f < found.size(); ++f) {
      if (holds(f, t)) {
        explained[f] = true;
        if (made_of(f, t)) {
          is_found = true;
          if (match) (*match)[f] = static_cast<int>(t);
        } else {
          is_merged = true;
        }
      } else if (made_of(f, t)) {
        explained[f] = true;
        ++fragments;
      }
    }
    if (is_found) {
      ++counts.found;
    } else if (is_merged) {
      ++counts.merged;
    } else if (fragments >= 2) {
      ++counts.split;
    } else {
      ++counts.missed;
    }
  }
  for (size_t f = 0; f < found.size(); ++f) {
    if (!explained[f]) ++counts.spurious;
  }
  return counts;
}

absl::StatusOr<int> TeachAsSeenOnTheTable(
    FoldMemories& memories, const EvaluationDataset& dataset, uint64_t seed,
    const SensorModel& sensor, const SceneOptions& segmentation,
    const RecognitionOptions& recognition) {
  std::vector<std::optional<ObjectView>> seen(dataset.clouds.size());
  for (size_t v = 0; v < dataset.clouds.size(); ++v) {
    SyntheticSceneOptions alone;
    alone.seed = seed * 1'000'033 + v;
    alone.sensor = sensor;
    absl::StatusOr<SyntheticScene> scene =
        RenderSyntheticScene({&dataset.clouds[v]}, alone);
    if (!scene.ok()) return scene.status();
    absl::StatusOr<DetectedScene> detected =
        DetectSceneObjects(scene->cloud, segmentation, recognition);
    if (!detected.ok()) return detected.status();
    const std::vector<std::vector<int>> found = FoundIndices(*detected);
    std::vector<int> match;
    if (MatchObjects(scene->truth, found, &match).found != 1) continue;
    for (size_t f = 0; f < found.size(); ++f) {
      if (match[f] == 0) seen[v] = detected->objects[f].view;
    }
  }
  const int not_taught =
      static_cast<int>(std::count(seen.begin(), seen.end(), std::nullopt));
  memories.TeachFrom(std::move(seen));
  return not_taught;
}

absl::StatusOr<SceneEvaluationResult> EvaluateScenes(
    const EvaluationDataset& dataset, const SceneEvaluationOptions& options) {
  if (options.scenes < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("scenes is ", options.scenes, "; it must be >= 1"));
  }
  if (options.objects < 1 || options.objects > 8) {
    return absl::InvalidArgumentError(
        absl::StrCat("objects is ", options.objects, "; it must be in [1, 8]"));
  }
  const std::vector<int>& labels = dataset.teaching.category_of_view;
  absl::StatusOr<FoldMemories> memories = FoldMemories::Create(
      dataset, options.recognition, options.folds, options.rendering.seed);
  if (!memories.ok()) return memories.status();
  const std::vector<ObjectView>& views = memories->views();

  SceneEvaluationResult result;
  if (options.teach_from_scenes) {
    absl::StatusOr<int> not_taught = TeachAsSeenOnTheTable(
        *memories, dataset, options.rendering.seed, options.rendering.sensor,
        options.segmentation, options.recognition);
    if (!not_taught.ok()) return not_taught.status();
    result.not_taught = *not_taught;
  }
  result.by_category.resize(dataset.teaching.categories.size());
  std::vector<double> voxels, plane, objects, describe, total;
  std::mt19937_64 random(options.rendering.seed);
  for (int s = 0; s < options.scenes; ++s) {
    const int fold = s % options.folds;
    std::vector<int> in_fold = memories->ViewsOf(fold);
    std::shuffle(in_fold.begin(), in_fold.end(), random);
    in_fold.resize(std::min<size_t>(in_fold.size(), options.objects));
    std::vector<const PointCloud*> placed;
    for (int v : in_fold) placed.push_back(&dataset.clouds[v]);
    SyntheticSceneOptions rendering = options.rendering;
    rendering.seed = options.rendering.seed * 1'000'003 + s;
    absl::StatusOr<SyntheticScene> scene =
        RenderSyntheticScene(placed, rendering);
    if (!scene.ok()) return scene.status();

    absl::StatusOr<PerceptualMemory*> memory = memories->MemoryWithout(fold);
    if (!memory.ok()) return memory.status();
    const auto start = std::chrono::steady_clock::now();
    absl::StatusOr<DetectedScene> detected = DetectSceneObjects(
        scene->cloud, options.segmentation, options.recognition,
        [&](const DetectedObject& object) {
          return (*memory)->NearestDistance(object.view);
        });
    if (!detected.ok()) return detected.status();
    total.push_back(std::chrono::duration<double, std::milli>(
                        std::chrono::steady_clock::now() - start)
                        .count());
    const SceneStageTimes& t = detected->segmentation.times;
    voxels.push_back(t.voxels);
    plane.push_back(t.plane);
    objects.push_back(t.objects);
    describe.push_back(detected->describe_ms);

    const std::vector<std::vector<int>> found = FoundIndices(*detected);
    std::vector<int> match;
    const DetectionCounts counts = MatchObjects(scene->truth, found, &match);
    DetectionCounts& sum = result.detection;
    sum.truth += counts.truth;
    sum.found += counts.found;
    sum.missed += counts.missed;
    sum.split += counts.split;
    sum.merged += counts.merged;
    sum.spurious += counts.spurious;

    for (int v : in_fold) ++result.by_category[labels[v]].truth;
    for (size_t f = 0; f < found.size(); ++f) {
      if (match[f] < 0) continue;
      const int truth_label = labels[in_fold[match[f]]];
      SceneCategoryCounts& category = result.by_category[truth_label];
      ++category.found;
      absl::StatusOr<RecognitionResult> recognized =
          (*memory)->Recognize(detected->objects[f].view, 1);
      if (!recognized.ok()) return recognized.status();
      ++result.recognized;
      if (recognized->label == dataset.teaching.categories[truth_label]) {
        ++result.recognized_correct;
        ++category.recognized;
      }
    }
    for (int v : in_fold) {
      absl::StatusOr<RecognitionResult> recognized =
          (*memory)->Recognize(views[v], 1);
      if (!recognized.ok()) return recognized.status();
      ++result.alone;
      if (recognized->label == dataset.teaching.categories[labels[v]]) {
        ++result.alone_correct;
      }
    }
  }
  result.times = {Median(voxels), Median(plane), Median(objects),
                  Median(describe), Median(total)};
  return result;
}

absl::StatusOr<SceneFigure> RenderSceneFigure(
    const EvaluationDataset& dataset, const SceneEvaluationOptions& options) {
  std::vector<const PointCloud*> views;
  std::vector<size_t> chosen;
  for (size_t v = 0; v < dataset.clouds.size() && views.size() < 5;
       v += std::max<size_t>(1, dataset.clouds.size() / 5)) {
    views.push_back(&dataset.clouds[v]);
    chosen.push_back(v);
  }
  absl::StatusOr<SyntheticScene> scene =
      RenderSyntheticScene(views, options.rendering);
  if (!scene.ok()) return scene.status();
  absl::StatusOr<DetectedScene> detected = DetectSceneObjects(
      scene->cloud, options.segmentation, options.recognition);
  if (!detected.ok()) return detected.status();
  // A memory of every other view labels the objects.
  absl::StatusOr<std::unique_ptr<PerceptualMemory>> memory =
      PerceptualMemory::Create(options.recognition);
  if (!memory.ok()) return memory.status();
  for (size_t v = 0; v < dataset.clouds.size(); ++v) {
    if (std::find(chosen.begin(), chosen.end(), v) != chosen.end()) continue;
    absl::StatusOr<ObjectView> view =
        DescribePreparedCloud(dataset.clouds[v], options.recognition);
    if (!view.ok()) {
      return absl::Status(
          view.status().code(),
          absl::StrCat("view ", v, ": ", view.status().message()));
    }
    absl::StatusOr<InstanceId> taught = (*memory)->Teach(
        dataset.teaching.categories[dataset.teaching.category_of_view[v]],
        *std::move(view), Provenance{});
    if (!taught.ok()) return taught.status();
  }
  SceneFigure figure;
  for (const DetectedObject& object : detected->objects) {
    absl::StatusOr<RecognitionResult> label =
        (*memory)->Recognize(object.view, 1);
    if (!label.ok()) return label.status();
    const SceneObjectGeometry& g = object.geometry;
    // The box's corners: centre ± half extents along its axes.
    const auto& q = g.box_orientation;  // x y z w
    const float x = q[0], y = q[1], z = q[2], w = q[3];
    const float r[3][3] = {
        {1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)},
        {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)},
        {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)}};
    SceneFigure::Object& drawn = figure.objects.emplace_back();
    drawn.label = label->label;
    for (int k = 0; k < 8; ++k) {
      const float s[3] = {k & 1 ? 0.5f : -0.5f, k & 2 ? 0.5f : -0.5f,
                          k & 4 ? 0.5f : -0.5f};
      for (int row = 0; row < 3; ++row) {
        float value = g.box_center[row];
        for (int col = 0; col < 3; ++col) {
          value += r[row][col] * s[col] * g.box_extents[col];
        }
        drawn.corners[k][row] = value;
      }
    }
  }
  figure.scene = *std::move(scene);
  return figure;
}

}  // namespace objmem
