#include "cli/scene_evaluation_command.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/evaluation_fields.h"
#include "cli/plot_script.h"
#include "cli/recognition_flags.h"
#include "cli/scene_flags.h"
#include "evaluation/evaluation_dataset.h"
#include "evaluation/scene_evaluation.h"

namespace objmem::cli {
namespace {

using nlohmann::json;

struct SceneArguments {
  std::string dataset;
  int scenes = 50;
  int objects = 3;
  std::vector<double> gaps = {0.05};
  bool edge = false;
  double sensor_noise = 1;
  double camera_noise = 0;
  std::string teach_from = "views";
  int folds = 10;
  uint64_t seed = 1;
  std::unique_ptr<RecognitionFlags> recognition;
  std::unique_ptr<SceneFlags> segmentation;
  std::string csv;
  std::string plots;
  bool json = false;
};

struct Row {
  std::string placement;  // "row" or "edge"
  double gap;
  SceneEvaluationResult result;
};

json RowJson(const Row& row, const std::vector<std::string>& categories) {
  const SceneEvaluationResult& r = row.result;
  const DetectionCounts& d = r.detection;
  json by_category = json::object();
  for (size_t c = 0; c < r.by_category.size(); ++c) {
    by_category[categories[c]] = {{"truth", r.by_category[c].truth},
                                  {"found", r.by_category[c].found},
                                  {"recognized", r.by_category[c].recognized}};
  }
  return {
      {"placement", row.placement},
      {"by_category", std::move(by_category)},
      {"gap", row.gap},
      {"truth", d.truth},
      {"found", d.found},
      {"missed", d.missed},
      {"split", d.split},
      {"merged", d.merged},
      {"spurious", d.spurious},
      {"recognized", r.recognized},
      {"recognized_correct", r.recognized_correct},
      {"scene_accuracy",
       r.recognized > 0 ? double(r.recognized_correct) / r.recognized : 0},
      {"alone", r.alone},
      {"not_taught", r.not_taught},
      {"alone_accuracy", r.alone > 0 ? double(r.alone_correct) / r.alone : 0},
      {"median_ms",
       {{"voxels", r.times.voxels},
        {"plane", r.times.plane},
        {"objects", r.times.objects},
        {"describe", r.times.describe},
        {"total", r.times.total}}}};
}

// The figure's scene as the plot script reads it: every pixel with its
// colour, and the objects found with their labels and box corners.
json FigureJson(const SceneFigure& figure,
                const SceneEvaluationOptions& options) {
  const SceneCloud& cloud = figure.scene.cloud;
  json out = {{"width", cloud.width},
              {"height", cloud.height},
              {"fx", options.rendering.sensor.fx},
              {"fy", options.rendering.sensor.fy},
              {"cx", options.rendering.sensor.cx},
              {"cy", options.rendering.sensor.cy}};
  json rgb = json::array();
  for (size_t p = 0; p < cloud.size(); ++p) {
    const bool seen = std::isfinite(cloud.points.xyz[3 * p + 2]);
    for (int c = 0; c < 3; ++c) {
      rgb.push_back(seen ? cloud.points.rgb[3 * p + c] : 255);
    }
  }
  out["rgb"] = std::move(rgb);
  json objects = json::array();
  for (const SceneFigure::Object& object : figure.objects) {
    objects.push_back({{"label", object.label}, {"corners", object.corners}});
  }
  out["objects"] = std::move(objects);
  return out;
}

int RunScenes(const SceneArguments& args) {
  absl::StatusOr<std::vector<RecognitionOptions>> recognition =
      args.recognition->Sweep();
  if (!recognition.ok() || recognition->size() != 1) {
    std::cerr << "objmem-lab evaluate scenes: "
              << (recognition.ok()
                      ? "give one configuration"
                      : std::string(recognition.status().message()))
              << "\n";
    return 2;
  }
  absl::StatusOr<SceneOptions> segmentation = args.segmentation->Options();
  if (!segmentation.ok()) {
    std::cerr << "objmem-lab evaluate scenes: "
              << segmentation.status().message() << "\n";
    return 2;
  }
  absl::StatusOr<EvaluationDataset> dataset =
      LoadEvaluationDataset(args.dataset, args.camera_noise);
  if (!dataset.ok()) {
    std::cerr << "objmem-lab evaluate scenes: " << dataset.status().message()
              << "\n";
    return 1;
  }
  SceneEvaluationOptions options;
  options.scenes = args.scenes;
  options.objects = args.objects;
  options.folds = args.folds;
  options.rendering.seed = args.seed;
  options.rendering.sensor.noise = args.sensor_noise;
  options.teach_from_scenes = args.teach_from == "scenes";
  options.segmentation = *segmentation;
  options.recognition = recognition->front();

  std::vector<Row> rows;
  std::vector<std::pair<std::string, double>> runs;
  for (double gap : args.gaps) runs.emplace_back("row", gap);
  if (args.edge) runs.emplace_back("edge", args.gaps.back());
  for (const auto& [placement, gap] : runs) {
    options.rendering.gap = gap;
    options.rendering.at_edge = placement == "edge";
    absl::StatusOr<SceneEvaluationResult> result =
        EvaluateScenes(*dataset, options);
    if (!result.ok()) {
      std::cerr << "objmem-lab evaluate scenes: " << result.status().message()
                << "\n";
      return result.status().code() == absl::StatusCode::kInvalidArgument ? 2
                                                                          : 1;
    }
    rows.push_back({placement, gap, *result});
  }

  json all = json::array();
  for (const Row& row : rows) {
    all.push_back(RowJson(row, dataset->teaching.categories));
  }
  const std::string csv_path =
      !args.csv.empty()
          ? args.csv
          : (args.plots.empty() ? "" : args.plots + "/scenes.csv");
  if (!args.plots.empty()) std::filesystem::create_directories(args.plots);
  if (!csv_path.empty()) {
    std::ofstream csv(csv_path);
    csv << "placement,gap,truth,found,missed,split,merged,spurious,"
           "recognized,recognized_correct,alone,alone_correct,voxels_ms,"
           "plane_ms,objects_ms,describe_ms,total_ms\n";
    for (const Row& row : rows) {
      const SceneEvaluationResult& r = row.result;
      const DetectionCounts& d = r.detection;
      csv << row.placement << "," << row.gap << "," << d.truth << "," << d.found
          << "," << d.missed << "," << d.split << "," << d.merged << ","
          << d.spurious << "," << r.recognized << "," << r.recognized_correct
          << "," << r.alone << "," << r.alone_correct << "," << r.times.voxels
          << "," << r.times.plane << "," << r.times.objects << ","
          << r.times.describe << "," << r.times.total << "\n";
    }
  }
  if (!args.plots.empty()) {
    options.rendering.gap = args.gaps.front();
    options.rendering.at_edge = false;
    // The figure's pixels (a few MB) are the plot's input only.
    const std::string figure = args.plots + "/scene.json";
    absl::StatusOr<SceneFigure> drawn = RenderSceneFigure(*dataset, options);
    if (!drawn.ok()) {
      std::cerr << "objmem-lab evaluate scenes: the figure: "
                << drawn.status().message() << "\n";
      return 1;
    }
    std::ofstream(figure) << FigureJson(*drawn, options).dump();
    const int plotted = RunPlotScript({"--scene", figure}, args.plots);
    std::filesystem::remove(figure);
    if (plotted != 0) return 1;
  }
  if (args.json) {
    std::cout << json{{"scenes", args.scenes},
                      {"objects", args.objects},
                      {"seed", args.seed},
                      {"results", all}}
                     .dump()
              << "\n";
    return 0;
  }
  std::printf(
      "| placement | gap (m) | objects | found | missed | split | merged | "
      "spurious | accuracy in scene | accuracy alone | median ms (voxels / "
      "plane / objects / describe / total) |\n"
      "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
  for (const Row& row : rows) {
    const SceneEvaluationResult& r = row.result;
    const DetectionCounts& d = r.detection;
    std::printf(
        "| %s | %.3f | %d | %d | %d | %d | %d | %d | %.3f (%d) | %.3f (%d) | "
        "%.1f / %.1f / %.1f / %.1f / %.1f |\n",
        row.placement.c_str(), row.gap, d.truth, d.found, d.missed, d.split,
        d.merged, d.spurious,
        r.recognized > 0 ? double(r.recognized_correct) / r.recognized : 0,
        r.recognized, r.alone > 0 ? double(r.alone_correct) / r.alone : 0,
        r.alone, r.times.voxels, r.times.plane, r.times.objects,
        r.times.describe, r.times.total);
  }
  return 0;
}

}  // namespace

void AddSceneEvaluationCommand(CLI::App& evaluate, std::function<int()>& run) {
  auto args = std::make_shared<SceneArguments>();
  CLI::App* cmd = evaluate.add_subcommand(
      "scenes",
      "Synthetic table-top frames of the dataset's views: detection and "
      "recognition of every object, k-fold");
  cmd->add_option("--dataset", args->dataset, "one subfolder per category")
      ->required();
  cmd->add_option("--scenes", args->scenes, "frames per gap")
      ->capture_default_str()
      ->check(CLI::Range(1, 100'000));
  cmd->add_option("--objects", args->objects, "views per frame (1 to 8)")
      ->capture_default_str()
      ->check(CLI::Range(1, 8));
  cmd->add_option("--gap", args->gaps,
                  "metres between neighbouring objects (a list: a row each)")
      ->capture_default_str()
      ->delimiter(',')
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_flag("--edge", args->edge,
                "also a row along the table's front edge (at the last gap)");
  AddTeachFromOption(*cmd, args->teach_from);
  AddCameraNoiseOption(*cmd, args->camera_noise);
  cmd->add_option("--sensor-noise", args->sensor_noise,
                  "the rendered depth noise in Kinects (Nguyen et al. 2012's "
                  "model times this; 0: none)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 10.0));
  cmd->add_option("--folds", args->folds, "k")
      ->capture_default_str()
      ->check(CLI::Range(2, 100));
  cmd->add_option("--seed", args->seed, "seed of the folds and the frames")
      ->capture_default_str();
  args->recognition = std::make_unique<RecognitionFlags>(
      *cmd, ServiceDefaultRecognitionOptions(), RecognitionFlags::kAll);
  args->segmentation = std::make_unique<SceneFlags>(*cmd, SceneOptions{});
  cmd->add_option("--csv", args->csv, "also write every result here");
  cmd->add_flag("--json", args->json, "JSON instead of the table");
  cmd->add_option("--plots", args->plots,
                  "write the CSV and a figure of a rendered scene here");
  cmd->callback([args, &run] { run = [args] { return RunScenes(*args); }; });
}

}  // namespace objmem::cli
