#include "cli/tracking_evaluation_command.h"

#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "cli/evaluation_fields.h"
#include "cli/recognition_flags.h"
#include "cli/scene_flags.h"
#include "cli/tracking_flags.h"
#include "evaluation/evaluation_dataset.h"
#include "evaluation/tracking_evaluation.h"

namespace objmem::cli {
namespace {

using nlohmann::json;

struct TrackingArguments {
  std::string dataset;
  int sequences = 20;
  int frames = 30;
  int objects = 4;
  int folds = 10;
  double pose_noise = 0;
  std::string teach_from = "views";
  std::vector<std::string> scenarios;
  uint64_t seed = 1;
  std::unique_ptr<RecognitionFlags> recognition;
  std::unique_ptr<SceneFlags> segmentation;
  std::unique_ptr<TrackingFlags> tracking;
  // With K values: the teaching measurement (EvaluateTrackTeaching).
  std::vector<int> views_taught;
  int teach_at = 10;
  bool json = false;
};

json MetricsJson(const std::string& scenario, const TrackingMetrics& m) {
  json bins = json::array();
  for (const CalibrationBin& bin : m.calibration) {
    bins.push_back({{"low", bin.low},
                    {"high", bin.high},
                    {"count", bin.count},
                    {"mean_confidence", bin.mean_confidence},
                    {"accuracy", bin.accuracy}});
  }
  return {{"scenario", scenario},
          {"frames", m.frames},
          {"gt", m.gt},
          {"fn", m.fn},
          {"fp", m.fp},
          {"idsw", m.idsw},
          {"frag", m.frag},
          {"mota", m.mota},
          {"idf1", m.idf1},
          {"idsw_per_1000", m.idsw_per_1000},
          {"matched", m.matched},
          {"frame_accuracy", m.frame_accuracy},
          {"fused_accuracy", m.fused_accuracy},
          {"tracks", m.tracks_matched},
          {"end_accuracy", m.end_accuracy},
          {"expected_calibration_error", m.expected_calibration_error},
          {"calibration", std::move(bins)}};
}

// Of the fused labels reported at >= 0.9, the share right.
std::pair<int64_t, double> AtNinety(const TrackingMetrics& m) {
  int64_t count = 0;
  double right = 0;
  for (const CalibrationBin& bin : m.calibration) {
    if (bin.low < 0.9 - 1e-9) continue;
    count += bin.count;
    right += bin.accuracy * bin.count;
  }
  return {count, count > 0 ? right / count : 0};
}

// An evaluation's error: 2 for what the arguments asked, 1 otherwise.
int Failed(const absl::Status& status) {
  std::cerr << "objmem-lab evaluate tracking: " << status.message() << "\n";
  return status.code() == absl::StatusCode::kInvalidArgument ? 2 : 1;
}

// What teaching a track K views buys over one: its table (or JSON).
int RunTeaching(const TrackingArguments& args, const SequenceOptions& sequences,
                const EvaluationDataset& dataset) {
  TrackTeachingOptions options;
  static_cast<SequenceOptions&>(options) = sequences;
  options.teach_at = args.teach_at;
  options.views_taught = args.views_taught;
  absl::StatusOr<std::vector<TrackTeachingRow>> rows =
      EvaluateTrackTeaching(dataset, options);
  if (!rows.ok()) return Failed(rows.status());
  if (args.json) {
    json all = json::array();
    for (const TrackTeachingRow& row : *rows) {
      all.push_back({{"views_taught", row.views_taught},
                     {"views_stored", row.views_stored},
                     {"sequences", row.sequences},
                     {"became_right", row.became_right},
                     {"first_right_frame", row.first_right_frame},
                     {"fused_right", row.fused_right},
                     {"frame_right", row.frame_right}});
    }
    std::cout << json{{"sequences", args.sequences},
                      {"frames", args.frames},
                      {"teach_at", args.teach_at},
                      {"seed", args.seed},
                      {"teaching", std::move(all)}}
                     .dump()
              << "\n";
    return 0;
  }
  std::printf(
      "| views taught (K) | stored, mean | sequences | fused label right at "
      "some frame | first right frame, mean | fused right | each frame's "
      "own answer right |\n| --- | --- | --- | --- | --- | --- | --- |\n");
  for (const TrackTeachingRow& row : *rows) {
    std::printf("| %d | %.2f | %d | %d | %.2f | %.3f | %.3f |\n",
                row.views_taught, row.views_stored, row.sequences,
                row.became_right, row.first_right_frame, row.fused_right,
                row.frame_right);
  }
  return 0;
}

int RunTracking(const TrackingArguments& args) {
  const auto usage = [](const std::string& message) {
    std::cerr << "objmem-lab evaluate tracking: " << message << "\n";
    return 2;
  };
  absl::StatusOr<std::vector<RecognitionOptions>> recognition =
      args.recognition->Sweep();
  if (!recognition.ok() || recognition->size() != 1) {
    return usage(recognition.ok()
                     ? "give one configuration"
                     : std::string(recognition.status().message()));
  }
  absl::StatusOr<SceneOptions> segmentation = args.segmentation->Options();
  if (!segmentation.ok()) {
    return usage(std::string(segmentation.status().message()));
  }
  absl::StatusOr<TrackerOptions> tracking = args.tracking->Options();
  if (!tracking.ok()) return usage(std::string(tracking.status().message()));
  TrackingEvaluationOptions options;
  options.sequences = args.sequences;
  options.frames = args.frames;
  options.objects = args.objects;
  options.folds = args.folds;
  options.pose_noise = args.pose_noise;
  options.teach_from_scenes = args.teach_from == "scenes";
  options.seed = args.seed;
  options.segmentation = *segmentation;
  options.recognition = recognition->front();
  options.tracking = *tracking;
  if (!args.scenarios.empty()) {
    options.scenarios.clear();
    for (const std::string& name : args.scenarios) {
      absl::StatusOr<TrackingScenario> scenario = ParseTrackingScenario(name);
      if (!scenario.ok())
        return usage(std::string(scenario.status().message()));
      options.scenarios.push_back(*scenario);
    }
  }
  absl::StatusOr<EvaluationDataset> dataset =
      LoadEvaluationDataset(args.dataset);
  if (!dataset.ok()) {
    std::cerr << "objmem-lab evaluate tracking: " << dataset.status().message()
              << "\n";
    return 1;
  }
  if (!args.views_taught.empty()) {
    if (options.teach_from_scenes) {
      return usage(
          "--teach-from scenes is for the scenarios; --views-taught "
          "teaches the dataset's views");
    }
    return RunTeaching(args, options, *dataset);
  }
  absl::StatusOr<TrackingEvaluationResult> result =
      EvaluateTracking(*dataset, options);
  if (!result.ok()) return Failed(result.status());
  std::vector<std::pair<std::string, const TrackingMetrics*>> rows;
  for (const auto& [scenario, metrics] : result->by_scenario) {
    rows.emplace_back(TrackingScenarioName(scenario), &metrics);
  }
  rows.emplace_back("all", &result->all);
  if (args.json) {
    json all = json::array();
    for (const auto& [name, metrics] : rows) {
      all.push_back(MetricsJson(name, *metrics));
    }
    std::cout << json{{"sequences", args.sequences},
                      {"frames", args.frames},
                      {"objects", args.objects},
                      {"seed", args.seed},
                      {"pose_noise", args.pose_noise},
                      {"teach_from", args.teach_from},
                      {"not_taught", result->not_taught},
                      {"results", std::move(all)}}
                     .dump()
              << "\n";
    return 0;
  }
  std::printf(
      "| scenario | object-frames | MOTA | IDF1 | IDSW | IDSW / 1000 | Frag | "
      "FN | FP | right per frame | fused | at the end | fused >= 0.9: right "
      "(n) | ECE |\n"
      "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | "
      "--- | --- | --- |\n");
  for (const auto& [name, m] : rows) {
    const auto [confident, right] = AtNinety(*m);
    std::printf(
        "| %s | %lld | %.3f | %.3f | %lld | %.1f | %lld | %lld | %lld | %.3f "
        "| %.3f | %.3f | %.3f (%lld) | %.3f |\n",
        name.c_str(), static_cast<long long>(m->gt), m->mota, m->idf1,
        static_cast<long long>(m->idsw), m->idsw_per_1000,
        static_cast<long long>(m->frag), static_cast<long long>(m->fn),
        static_cast<long long>(m->fp), m->frame_accuracy, m->fused_accuracy,
        m->end_accuracy, right, static_cast<long long>(confident),
        m->expected_calibration_error);
  }
  return 0;
}

}  // namespace

void AddTrackingEvaluationCommand(CLI::App& evaluate,
                                  std::function<int()>& run) {
  auto args = std::make_shared<TrackingArguments>();
  CLI::App* cmd = evaluate.add_subcommand(
      "tracking",
      "Synthetic sequences of the dataset's views: CLEAR MOT, IDF1, fused "
      "recognition and its calibration, k-fold");
  cmd->add_option("--dataset", args->dataset, "one subfolder per category")
      ->required();
  cmd->add_option("--sequences", args->sequences,
                  "sequences, the scenarios in turn")
      ->capture_default_str()
      ->check(CLI::Range(1, 100'000));
  cmd->add_option("--frames", args->frames, "frames per sequence (15 Hz)")
      ->capture_default_str()
      ->check(CLI::Range(2, 100'000));
  cmd->add_option("--objects", args->objects, "objects per sequence (1 to 6)")
      ->capture_default_str()
      ->check(CLI::Range(1, 6));
  cmd->add_option("--folds", args->folds, "k")
      ->capture_default_str()
      ->check(CLI::Range(2, 100));
  cmd->add_option("--pose-noise", args->pose_noise,
                  "metres: σ of the camera positions given on the arc")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  std::vector<std::string> names;
  for (TrackingScenario scenario : TrackingScenarios()) {
    names.push_back(TrackingScenarioName(scenario));
  }
  cmd->add_option(
         "--scenario", args->scenarios,
         absl::StrCat(absl::StrJoin(names, ", "), " (a list; default: all)"))
      ->delimiter(',');
  cmd->add_option("--seed", args->seed, "seed of the folds and the frames")
      ->capture_default_str();
  AddTeachFromOption(*cmd, args->teach_from);
  cmd->add_option("--views-taught", args->views_taught,
                  "K values (a list, e.g. 1,5): instead of the scenarios, "
                  "what teaching a track K views buys on a later sequence")
      ->delimiter(',');
  cmd->add_option("--teach-at", args->teach_at,
                  "with --views-taught: the frame after which the track is "
                  "taught")
      ->capture_default_str();
  args->recognition = std::make_unique<RecognitionFlags>(
      *cmd, ServiceDefaultRecognitionOptions(), RecognitionFlags::kAll);
  args->segmentation = std::make_unique<SceneFlags>(*cmd, SceneOptions{});
  args->tracking = std::make_unique<TrackingFlags>(*cmd, TrackerOptions{});
  cmd->add_flag("--json", args->json, "JSON instead of the table");
  cmd->callback([args, &run] { run = [args] { return RunTracking(*args); }; });
}

}  // namespace objmem::cli
