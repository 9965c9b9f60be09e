#include "evaluation/tracking_evaluation.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <tuple>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "evaluation/fold_memories.h"
#include "evaluation/scene_evaluation.h"
#include "memory/perceptual_memory.h"
#include "recognition/object_view.h"
#include "scene/scene_detection.h"
#include "tracking/tracker.h"

namespace objmem {
namespace {

// How many voxels of `size` the points cover (for "visible enough").
int VisibleVoxels(const SceneCloud& frame, const std::vector<int>& indices,
                  double size) {
  std::set<std::tuple<int64_t, int64_t, int64_t>> voxels;
  for (int i : indices) {
    const float* p = &frame.points.xyz[3 * static_cast<size_t>(i)];
    voxels.insert({static_cast<int64_t>(std::floor(p[0] / size)),
                   static_cast<int64_t>(std::floor(p[1] / size)),
                   static_cast<int64_t>(std::floor(p[2] / size))});
  }
  return static_cast<int>(voxels.size());
}

// The checks both evaluations' sequences share.
absl::Status ValidateSequences(const SequenceOptions& options) {
  if (options.sequences < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("sequences is ", options.sequences, "; it must be >= 1"));
  }
  if (options.frames < 2) {
    return absl::InvalidArgumentError(
        absl::StrCat("frames is ", options.frames, "; it must be >= 2"));
  }
  if (options.objects < 1 || options.objects > 6) {
    return absl::InvalidArgumentError(
        absl::StrCat("objects is ", options.objects, "; it must be in [1, 6]"));
  }
  if (!(options.rate_hz > 0) || !std::isfinite(options.rate_hz)) {
    return absl::InvalidArgumentError(
        absl::StrCat("rate is ", options.rate_hz, "; it must be > 0 (Hz)"));
  }
  return ValidateTrackerOptions(options.tracking);
}

// One frame of a scenario: which of the sequence's objects stand where, the
// camera's azimuth and the occluder.
struct FrameLayout {
  std::vector<int> objects;  // into the sequence's views
  std::vector<std::array<double, 2>> positions;
  double azimuth = 0;
  std::array<double, 3> occluder_min = {0, 0, 0};
  std::array<double, 3> occluder_max = {0, 0, 0};
};

FrameLayout Layout(TrackingScenario scenario, int objects, int frame,
                   int frames) {
  // objects + 1 spots across the table, the last one free at first.
  const int spots = objects + 1;
  const auto spot = [&](int k) -> std::array<double, 2> {
    return {-0.45 + 0.9 * k / (spots - 1), 0.05};
  };
  FrameLayout layout;
  for (int k = 0; k < objects; ++k) {
    layout.objects.push_back(k);
    layout.positions.push_back(spot(k));
  }
  const double progress = static_cast<double>(frame) / (frames - 1);
  switch (scenario) {
    case TrackingScenario::kStill:
      break;
    case TrackingScenario::kArc:
      layout.azimuth = -30 + 60 * progress;
      break;
    case TrackingScenario::kOcclusion:
      if (frame >= frames / 3 && frame < 2 * frames / 3) {
        // An 8 × 8 × 20 cm box 25 cm in front of the row, crossing it.
        const double x = -0.6 + 1.2 * (frame - frames / 3) / (frames / 3.0);
        layout.occluder_min = {x - 0.04, -0.24, 0.12};
        layout.occluder_max = {x + 0.04, -0.16, 0.32};
      }
      break;
    case TrackingScenario::kComeAndGo:
      // The second object (the first when alone) leaves halfway; a new one
      // (the sequence's extra view) stands on the free spot.
      if (frame >= frames / 2) {
        const int gone = objects > 1 ? 1 : 0;
        layout.objects.erase(layout.objects.begin() + gone);
        layout.positions.erase(layout.positions.begin() + gone);
        layout.objects.push_back(objects);
        layout.positions.push_back(spot(objects));
      }
      break;
    case TrackingScenario::kMoved: {
      const int up = frames / 3, down = up + std::max(1, frames / 6);
      if (frame >= up && frame < down) {
        layout.objects.erase(layout.objects.begin());
        layout.positions.erase(layout.positions.begin());
      } else if (frame >= down) {
        layout.positions[0] = spot(objects);
      }
      break;
    }
  }
  return layout;
}

// A layout's frame rendered by `sensor` with `seed`, then segmented and
// described as RecognizeScene does (`memory` judging split_touching's cuts).
struct RenderedFrame {
  SyntheticScene scene;
  DetectedScene detected;
};

absl::StatusOr<RenderedFrame> RenderAndDetect(
    const std::vector<const PointCloud*>& placed, const FrameLayout& layout,
    uint64_t seed, const SequenceOptions& options,
    const PerceptualMemory& memory) {
  SyntheticSceneOptions rendering;
  rendering.positions = layout.positions;
  rendering.camera_azimuth_degrees = layout.azimuth;
  rendering.occluder_min = layout.occluder_min;
  rendering.occluder_max = layout.occluder_max;
  rendering.sensor = options.sensor;
  rendering.seed = seed;
  absl::StatusOr<SyntheticScene> scene =
      RenderSyntheticScene(placed, rendering);
  if (!scene.ok()) return scene.status();
  absl::StatusOr<DetectedScene> detected = DetectSceneObjects(
      scene->cloud, options.segmentation, options.recognition,
      [&](const DetectedObject& object) {
        return memory.NearestDistance(object.view);
      });
  if (!detected.ok()) return detected.status();
  return RenderedFrame{*std::move(scene), *std::move(detected)};
}

// Each detected object (its view moved out) answered by `memory`, its
// fusion_neighbours nearest, as the tracker takes it (no ref).
absl::StatusOr<std::vector<TrackedView>> RecognizeForTracker(
    DetectedScene& detected, PerceptualMemory& memory,
    const SequenceOptions& options) {
  std::vector<TrackedView> views;
  for (DetectedObject& object : detected.objects) {
    absl::StatusOr<RecognitionResult> recognized =
        memory.Recognize(object.view, options.tracking.fusion_neighbours);
    if (!recognized.ok()) return recognized.status();
    views.push_back(
        {object.geometry, std::move(object.view), *std::move(recognized), ""});
  }
  return views;
}

}  // namespace

const char* TrackingScenarioName(TrackingScenario scenario) {
  switch (scenario) {
    case TrackingScenario::kStill:
      return "still";
    case TrackingScenario::kArc:
      return "arc";
    case TrackingScenario::kOcclusion:
      return "occlusion";
    case TrackingScenario::kComeAndGo:
      return "come_and_go";
    case TrackingScenario::kMoved:
      return "moved";
  }
  return "unknown";
}

const std::vector<TrackingScenario>& TrackingScenarios() {
  static const std::vector<TrackingScenario> kAll = {
      TrackingScenario::kStill, TrackingScenario::kArc,
      TrackingScenario::kOcclusion, TrackingScenario::kComeAndGo,
      TrackingScenario::kMoved};
  return kAll;
}

absl::StatusOr<TrackingScenario> ParseTrackingScenario(std::string_view name) {
  std::vector<std::string> names;
  for (TrackingScenario scenario : TrackingScenarios()) {
    if (name == TrackingScenarioName(scenario)) return scenario;
    names.push_back(TrackingScenarioName(scenario));
  }
  return absl::InvalidArgumentError(absl::StrCat("scenario ", std::string(name),
                                                 " is unknown; one of ",
                                                 absl::StrJoin(names, ", ")));
}

absl::StatusOr<TrackingEvaluationResult> EvaluateTracking(
    const EvaluationDataset& dataset,
    const TrackingEvaluationOptions& options) {
  if (absl::Status valid = ValidateSequences(options); !valid.ok()) {
    return valid;
  }
  if (!(options.pose_noise >= 0) || !std::isfinite(options.pose_noise)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "pose_noise is ", options.pose_noise, "; it must be >= 0 (metres)"));
  }
  if (options.scenarios.empty()) {
    return absl::InvalidArgumentError("scenarios is empty; name at least one");
  }
  const std::vector<int>& labels = dataset.teaching.category_of_view;
  absl::StatusOr<FoldMemories> memories = FoldMemories::Create(
      dataset, options.recognition, options.folds, options.seed);
  if (!memories.ok()) return memories.status();

  TrackingEvaluationResult result;
  if (options.teach_from_scenes) {
    absl::StatusOr<int> not_taught =
        TeachAsSeenOnTheTable(*memories, dataset, options.seed, options.sensor,
                              options.segmentation, options.recognition);
    if (!not_taught.ok()) return not_taught.status();
    result.not_taught = *not_taught;
  }
  std::vector<std::vector<TrackingMetrics>> runs(options.scenarios.size());
  std::mt19937_64 random(options.seed);
  std::normal_distribution<double> pose_noise(0, 1);
  for (int s = 0; s < options.sequences; ++s) {
    const size_t scenario_index = s % options.scenarios.size();
    const TrackingScenario scenario = options.scenarios[scenario_index];
    const int fold = s % options.folds;
    // The sequence's views, and one more for the object that comes.
    std::vector<int> in_fold = memories->ViewsOf(fold);
    std::shuffle(in_fold.begin(), in_fold.end(), random);
    if (in_fold.size() < static_cast<size_t>(options.objects + 1)) {
      return absl::InvalidArgumentError(absl::StrCat(
          "fold ", fold, " has ", in_fold.size(), " views for ",
          options.objects + 1, " objects; use fewer objects or folds"));
    }
    in_fold.resize(options.objects + 1);
    absl::StatusOr<PerceptualMemory*> memory = memories->MemoryWithout(fold);
    if (!memory.ok()) return memory.status();
    Tracker tracker(options.tracking, options.recognition);
    std::vector<TrackedFrameTruth> truths;
    for (int f = 0; f < options.frames; ++f) {
      const FrameLayout layout =
          Layout(scenario, options.objects, f, options.frames);
      std::vector<const PointCloud*> placed;
      for (int k : layout.objects)
        placed.push_back(&dataset.clouds[in_fold[k]]);
      absl::StatusOr<RenderedFrame> rendered = RenderAndDetect(
          placed, layout, (options.seed * 1'000'003 + s) * 1'000'003 + f,
          options, **memory);
      if (!rendered.ok()) return rendered.status();
      const SyntheticScene& scene = rendered->scene;
      DetectedScene& detected = rendered->detected;

      TrackedFrameTruth truth;
      for (size_t k = 0; k < layout.objects.size(); ++k) {
        const int view = in_fold[layout.objects[k]];
        truth.truth.push_back({layout.objects[k],
                               dataset.teaching.categories[labels[view]],
                               scene.truth[k],
                               VisibleVoxels(scene.cloud, scene.truth[k],
                                             options.segmentation.voxel_size) >=
                                   options.segmentation.min_object_voxels});
      }
      absl::StatusOr<std::vector<TrackedView>> recognized =
          RecognizeForTracker(detected, **memory, options);
      if (!recognized.ok()) return recognized.status();
      std::vector<TrackedView> tracked_views = *std::move(recognized);
      std::optional<CameraPose> pose;
      if (scenario == TrackingScenario::kArc) {
        CameraPose given;
        for (int a = 0; a < 3; ++a) {
          given.position[a] = scene.camera_position[a] +
                              options.pose_noise * pose_noise(random);
        }
        given.orientation = scene.camera_orientation;
        pose = given;
      }
      std::vector<std::string> frame_labels;
      for (const TrackedView& view : tracked_views) {
        frame_labels.push_back(view.recognition.known ? view.recognition.label
                                                      : "");
      }
      absl::StatusOr<TrackedFrame> tracked =
          tracker.Update(f / options.rate_hz, pose, std::move(tracked_views));
      if (!tracked.ok()) return tracked.status();
      for (size_t o = 0; o < tracked->objects.size(); ++o) {
        const TrackSummary& track = tracked->objects[o];
        truth.outputs.push_back({track.track_id, detected.objects[o].indices,
                                 frame_labels[o], track.fused_label,
                                 track.confidence});
      }
      truths.push_back(std::move(truth));
    }
    runs[scenario_index].push_back(MeasureTracking(truths));
  }
  std::vector<TrackingMetrics> every;
  for (size_t i = 0; i < options.scenarios.size(); ++i) {
    if (runs[i].empty()) continue;
    result.by_scenario.push_back(
        {options.scenarios[i], CombineTracking(runs[i])});
    every.insert(every.end(), runs[i].begin(), runs[i].end());
  }
  result.all = CombineTracking(every);
  return result;
}

namespace {

// One rendered, segmented and recognized frame of the teaching sequences:
// the views for the tracker (each with a ref into `kept` when given), and
// which of them is the held-out object (the detection holding most of its
// points, at least half of the detection's; -1 when none).
struct TeachingFrame {
  std::vector<TrackedView> views;
  int held_out = -1;
};

absl::StatusOr<TeachingFrame> RenderTeachingFrame(
    const std::vector<const PointCloud*>& placed, const FrameLayout& layout,
    uint64_t seed, const TrackTeachingOptions& options,
    PerceptualMemory& memory, int frame,
    std::map<std::string, ObjectView>* kept) {
  absl::StatusOr<RenderedFrame> rendered =
      RenderAndDetect(placed, layout, seed, options, memory);
  if (!rendered.ok()) return rendered.status();
  const std::vector<int>& truth_points = rendered->scene.truth[0];
  const std::set<int> truth(truth_points.begin(), truth_points.end());
  TeachingFrame out;
  size_t best = 0;
  for (size_t o = 0; o < rendered->detected.objects.size(); ++o) {
    const std::vector<int>& indices = rendered->detected.objects[o].indices;
    size_t overlap = 0;
    for (int i : indices) overlap += truth.count(i);
    if (overlap > best && 2 * overlap >= indices.size()) {
      best = overlap;
      out.held_out = static_cast<int>(o);
    }
  }
  absl::StatusOr<std::vector<TrackedView>> views =
      RecognizeForTracker(rendered->detected, memory, options);
  if (!views.ok()) return views.status();
  out.views = *std::move(views);
  if (kept != nullptr) {
    for (size_t o = 0; o < out.views.size(); ++o) {
      out.views[o].view_ref = absl::StrCat(frame, ":", o);
      kept->emplace(out.views[o].view_ref, out.views[o].view);
    }
  }
  return out;
}

}  // namespace

absl::StatusOr<std::vector<TrackTeachingRow>> EvaluateTrackTeaching(
    const EvaluationDataset& dataset, const TrackTeachingOptions& options) {
  if (absl::Status valid = ValidateSequences(options); !valid.ok()) {
    return valid;
  }
  if (options.teach_at < options.tracking.confirm_frames - 1 ||
      options.teach_at >= options.frames) {
    return absl::InvalidArgumentError(
        absl::StrCat("teach_at is ", options.teach_at, "; it must be in [",
                     options.tracking.confirm_frames - 1, ", ",
                     options.frames - 1, "] (the track confirmed first)"));
  }
  for (int k : options.views_taught) {
    if (k < 1 || k > kMaxTrackViewsTaught) {
      return absl::InvalidArgumentError(
          absl::StrCat("views_taught holds ", k, "; each must be in [1, ",
                       kMaxTrackViewsTaught, "]"));
    }
  }
  if (options.views_taught.empty()) {
    return absl::InvalidArgumentError("views_taught is empty; name a K");
  }
  const std::vector<int>& labels = dataset.teaching.category_of_view;
  const std::vector<std::string>& names = dataset.teaching.categories;
  absl::StatusOr<FoldMemories> memories = FoldMemories::Create(
      dataset, options.recognition, options.folds, options.seed);
  if (!memories.ok()) return memories.status();
  std::vector<TrackTeachingRow> rows(options.views_taught.size());
  std::vector<double> first_sums(rows.size(), 0), stored_sums(rows.size(), 0);
  std::vector<int64_t> found(rows.size(), 0), fused(rows.size(), 0),
      own(rows.size(), 0);
  std::mt19937_64 random(options.seed);
  for (int s = 0; s < options.sequences; ++s) {
    const int fold = s % options.folds;
    std::vector<int> in_fold = memories->ViewsOf(fold);
    std::shuffle(in_fold.begin(), in_fold.end(), random);
    // The held-out object's views (A's half, then B's), and the others:
    // one view each of other categories.
    const int held = labels[in_fold[0]];
    std::vector<int> sides, others;
    for (int v : in_fold) {
      if (labels[v] == held) {
        sides.push_back(v);
      } else if (static_cast<int>(others.size()) < options.objects - 1 &&
                 std::none_of(others.begin(), others.end(),
                              [&](int o) { return labels[o] == labels[v]; })) {
        others.push_back(v);
      }
    }
    if (static_cast<int>(others.size()) < options.objects - 1) {
      return absl::InvalidArgumentError(absl::StrCat(
          "fold ", fold, " has views of too few categories for ",
          options.objects, " objects; use fewer objects or folds"));
    }
    // With one view of it in the fold, B shows the side A showed.
    const size_t half = std::max<size_t>(1, sides.size() / 2);
    const std::vector<int> seen_a(sides.begin(), sides.begin() + half);
    const std::vector<int> seen_b =
        sides.size() > 1 ? std::vector<int>(sides.begin() + half, sides.end())
                         : seen_a;
    for (size_t r = 0; r < rows.size(); ++r) {
      // The memory of the other folds without the held-out category.
      absl::StatusOr<std::unique_ptr<PerceptualMemory>> memory =
          PerceptualMemory::Create(options.recognition);
      if (!memory.ok()) return memory.status();
      for (size_t v = 0; v < memories->views().size(); ++v) {
        if (memories->fold_of_view()[v] == fold || labels[v] == held) continue;
        if (absl::StatusOr<InstanceId> taught = (*memory)->Teach(
                names[labels[v]], memories->views()[v], Provenance{});
            !taught.ok()) {
          return taught.status();
        }
      }
      // A, taught at the end of frame teach_at.
      Tracker a(options.tracking, options.recognition);
      std::map<std::string, ObjectView> kept;
      bool taught = false;
      for (int f = 0; f <= options.teach_at; ++f) {
        FrameLayout layout =
            Layout(TrackingScenario::kArc, options.objects, f, options.frames);
        std::vector<const PointCloud*> placed = {
            &dataset.clouds[seen_a[f % seen_a.size()]]};
        for (int o : others) placed.push_back(&dataset.clouds[o]);
        absl::StatusOr<TeachingFrame> frame = RenderTeachingFrame(
            placed, layout, (options.seed * 1'000'003 + s) * 1'000'003 + f,
            options, **memory, f, &kept);
        if (!frame.ok()) return frame.status();
        const int held_out = frame->held_out;
        absl::StatusOr<TrackedFrame> tracked = a.Update(
            f / options.rate_hz, std::nullopt, std::move(frame->views));
        if (!tracked.ok()) return tracked.status();
        if (f < options.teach_at || held_out < 0) continue;
        const TrackId track = tracked->objects[held_out].track_id;
        absl::StatusOr<std::vector<ViewToTeach>> refs =
            a.ViewsToTeach(track, options.views_taught[r]);
        if (!refs.ok()) return refs.status();
        for (const ViewToTeach& ref : *refs) {
          if (absl::StatusOr<InstanceId> stored = (*memory)->Teach(
                  names[held], kept.at(ref.view_ref), Provenance{});
              !stored.ok()) {
            return stored.status();
          }
        }
        stored_sums[r] += static_cast<double>(refs->size());
        taught = true;
      }
      if (!taught) continue;
      ++rows[r].sequences;
      // B, later: the object's other sides, a fresh tracker.
      Tracker b(options.tracking, options.recognition);
      int first_right = -1;
      for (int f = 0; f < options.frames; ++f) {
        FrameLayout layout =
            Layout(TrackingScenario::kArc, options.objects, f, options.frames);
        std::vector<const PointCloud*> placed = {
            &dataset.clouds[seen_b[f % seen_b.size()]]};
        for (int o : others) placed.push_back(&dataset.clouds[o]);
        absl::StatusOr<TeachingFrame> frame = RenderTeachingFrame(
            placed, layout,
            ((options.seed + 7) * 1'000'003 + s) * 1'000'003 + f, options,
            **memory, f, nullptr);
        if (!frame.ok()) return frame.status();
        const int held_out = frame->held_out;
        const bool own_right =
            held_out >= 0 &&
            frame->views[held_out].recognition.label == names[held];
        absl::StatusOr<TrackedFrame> tracked = b.Update(
            f / options.rate_hz, std::nullopt, std::move(frame->views));
        if (!tracked.ok()) return tracked.status();
        if (held_out < 0) continue;
        ++found[r];
        own[r] += own_right;
        if (tracked->objects[held_out].fused_label == names[held]) {
          ++fused[r];
          if (first_right < 0) first_right = f;
        }
      }
      if (first_right >= 0) {
        ++rows[r].became_right;
        first_sums[r] += first_right;
      }
    }
  }
  for (size_t r = 0; r < rows.size(); ++r) {
    TrackTeachingRow& row = rows[r];
    row.views_taught = options.views_taught[r];
    const double n = std::max(1, row.sequences);
    row.views_stored = stored_sums[r] / n;
    row.first_right_frame =
        row.became_right > 0 ? first_sums[r] / row.became_right : 0;
    const double frames = std::max<int64_t>(1, found[r]);
    row.fused_right = static_cast<double>(fused[r]) / frames;
    row.frame_right = static_cast<double>(own[r]) / frames;
  }
  return rows;
}

}  // namespace objmem
