#include "cli/offline_evaluation_command.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "absl/strings/str_cat.h"
#include "cli/evaluation_fields.h"
#include "cli/plot_script.h"
#include "cli/recognition_flags.h"
#include "evaluation/cross_validation.h"
#include "evaluation/descriptor_cache.h"
#include "evaluation/evaluation_dataset.h"
#include "evaluation/view_descriptions.h"
#include "recognition/color_descriptor.h"
#include "recognition/shape_descriptor.h"

namespace objmem::cli {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

struct OfflineArguments {
  std::string dataset;
  // Any grid of configurations; by default GOOD-15 per_axis, Manhattan,
  // shape only.
  std::unique_ptr<RecognitionFlags> recognition;
  double camera_noise = 0;
  int folds = 10;
  uint64_t seed = 1;
  std::string csv;
  std::string cache_dir;
  std::string plots;
  bool json = false;
};

struct Row {
  RecognitionOptions options;
  double accuracy = 0;
  std::vector<double> fold_accuracy;
  double seconds = 0;
};

std::string ParameterCell(const RecognitionOptions& o) {
  switch (o.shape.kind) {
    case ShapeDescriptorKind::kGood:
      return absl::StrCat(
          o.shape.good.bins,
          o.shape.good.sign_mode == SignMode::kPerAxis ? " (per_axis)" : "");
    case ShapeDescriptorKind::kVfh:
      return absl::StrCat(o.shape.vfh_normal_radius * 100, " cm");
    case ShapeDescriptorKind::kEsf:
      return "---";
  }
  return "";
}

int RunOffline(const OfflineArguments& args) {
  const auto usage = [](const absl::Status& status) {
    std::cerr << "objmem-lab evaluate offline: " << status.message() << "\n";
    return 2;
  };
  absl::StatusOr<std::vector<RecognitionOptions>> sweep =
      args.recognition->Sweep();
  if (!sweep.ok()) return usage(sweep.status());

  absl::StatusOr<EvaluationDataset> dataset =
      LoadEvaluationDataset(args.dataset, args.camera_noise);
  if (!dataset.ok()) {
    std::cerr << "objmem-lab evaluate offline: " << dataset.status().message()
              << "\n";
    return 1;
  }
  absl::StatusOr<std::vector<int>> folds = StratifiedFolds(
      dataset->teaching.category_of_view, args.folds, args.seed);
  if (!folds.ok()) return usage(folds.status());
  // Colour descriptors once per colour description, the shape once per run
  // of configurations that share it (the sweep is shape-major).
  absl::StatusOr<ColorDescriptions> colors =
      ColorDescriptions::Compute(dataset->clouds, *sweep);
  if (!colors.ok()) return usage(colors.status());
  const DescriptorCache cache(args.cache_dir.empty()
                                  ? DescriptorCache::DefaultDirectory()
                                  : args.cache_dir);
  std::vector<Row> rows;
  std::optional<ShapeDescriptorOptions> described_shape;
  std::vector<std::vector<float>> described;
  for (const RecognitionOptions& options : *sweep) {
    if (!described_shape || *described_shape != options.shape) {
      RecognitionOptions shape_only;
      shape_only.shape = options.shape;
      // "good bins=15 sign_mode=..." for the progress line.
      const std::string name =
          DescribeRecognitionOptions(shape_only).substr(11, 24);
      absl::StatusOr<std::vector<std::vector<float>>> shapes = cache.Describe(
          *dataset, options.shape, [&](size_t done, size_t total) {
            if (done % 50 == 0 || done == total) {
              std::fprintf(stderr, "\rdescribing %-24s %zu/%zu", name.c_str(),
                           done, total);
            }
          });
      std::fprintf(stderr, "\n");
      if (!shapes.ok()) {
        std::cerr << "objmem-lab evaluate offline: "
                  << shapes.status().message() << "\n";
        return 1;
      }
      described = *std::move(shapes);
      described_shape = options.shape;
    }
    const std::vector<std::vector<float>>& color = colors->Of(options.color);
    std::vector<ObjectView> views(dataset->clouds.size());
    for (size_t v = 0; v < views.size(); ++v) {
      views[v] = {described[v], color[v]};
    }
    Row row;
    row.options = options;
    const auto start = std::chrono::steady_clock::now();
    absl::StatusOr<CrossValidationResult> result = CrossValidate(
        views, dataset->teaching.category_of_view, *folds, row.options);
    if (!result.ok()) return usage(result.status());
    row.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
            .count();
    row.accuracy = result->accuracy;
    row.fold_accuracy = result->fold_accuracy;
    rows.push_back(row);
    std::fprintf(stderr, "\r%zu/%zu configurations", rows.size(),
                 sweep->size());
  }
  std::fprintf(stderr, "\n");
  std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
    return a.accuracy > b.accuracy ||
           (a.accuracy == b.accuracy && a.seconds < b.seconds);
  });

  const auto row_json = [&](const Row& r) {
    json row{
        {"descriptor", std::string(ShapeDescriptorName(r.options.shape.kind))},
        {"bins", r.options.shape.good.bins},
        {"sign_mode",
         std::string(SignModeName(r.options.shape.good.sign_mode))},
        {"vfh_normal_radius", r.options.shape.vfh_normal_radius},
        {"distance", std::string(DistanceFunctionName(r.options.distance))},
        {"accuracy", r.accuracy},
        {"fold_accuracy", r.fold_accuracy},
        {"seconds", r.seconds},
        {"folds", args.folds},
        {"seed", args.seed}};
    row.update(ColorFields(r.options));
    return row;
  };
  const std::string csv_path =
      !args.csv.empty()
          ? args.csv
          : (args.plots.empty() ? "" : args.plots + "/offline.csv");
  if (!args.plots.empty()) fs::create_directories(args.plots);
  if (!csv_path.empty()) {
    std::ofstream csv(csv_path);
    csv << "descriptor,bins,sign_mode,vfh_normal_radius,distance,color_space,"
           "color_model,color_bins,color_weight,accuracy,seconds\n";
    for (const Row& r : rows) {
      const json j = row_json(r);
      csv << j["descriptor"].get<std::string>() << "," << j["bins"] << ","
          << j["sign_mode"].get<std::string>() << "," << j["vfh_normal_radius"]
          << "," << j["distance"].get<std::string>() << ","
          << j["color_space"].get<std::string>() << ","
          << j["color_model"].get<std::string>() << ","
          << j["color_bins"].get<std::string>() << "," << j["color_weight"]
          << "," << r.accuracy << "," << r.seconds << "\n";
    }
  }
  if (!args.plots.empty() &&
      RunPlotScript({"--offline", csv_path}, args.plots) != 0) {
    std::cerr << "objmem-lab evaluate offline: plotting failed\n";
    return 1;
  }
  if (args.json) {
    if (rows.size() == 1) {
      std::cout << row_json(rows[0]).dump() << "\n";
    } else {
      json list = json::array();
      for (const Row& r : rows) list.push_back(row_json(r));
      std::cout << json{{"results", list}}.dump() << "\n";
    }
    return 0;
  }
  std::printf(
      "| No. | Descriptor | #bins / radius | Distance Function | Colour | "
      "Accuracy | Time (s) |\n| --- | --- | --- | --- | --- | --- | --- |\n");
  for (size_t i = 0; i < rows.size(); ++i) {
    const RecognitionOptions& o = rows[i].options;
    const std::string colour =
        o.color.space == ColorSpace::kNone
            ? "---"
            : absl::StrCat(ColorOptionsName(o.color), " w=", o.color_weight);
    std::printf("| %zu | %s | %s | %s | %s | %.3f | %.3f |\n", i + 1,
                std::string(ShapeDescriptorName(o.shape.kind)).c_str(),
                ParameterCell(o).c_str(),
                std::string(DistanceFunctionName(o.distance)).c_str(),
                colour.c_str(), rows[i].accuracy, rows[i].seconds);
  }
  return 0;
}

}  // namespace

void AddOfflineEvaluationCommand(CLI::App& evaluate,
                                 std::function<int()>& run) {
  auto args = std::make_shared<OfflineArguments>();
  CLI::App* cmd = evaluate.add_subcommand(
      "offline",
      "Stratified k-fold cross-validation of 1-NN (the paper's Table 1)");
  cmd->add_option("--dataset", args->dataset, "one subfolder per category")
      ->required();
  RecognitionOptions defaults;
  defaults.shape.good.sign_mode = SignMode::kPerAxis;  // the service's
  args->recognition = std::make_unique<RecognitionFlags>(
      *cmd, defaults,
      RecognitionFlags::kShape | RecognitionFlags::kColor |
          RecognitionFlags::kColorWeight | RecognitionFlags::kDistance);
  AddCameraNoiseOption(*cmd, args->camera_noise);
  cmd->add_option("--folds", args->folds, "k")->capture_default_str();
  cmd->add_option("--seed", args->seed, "seed of the fold assignment")
      ->capture_default_str();
  cmd->add_option("--csv", args->csv, "also write every result here");
  cmd->add_option(
      "--cache-dir", args->cache_dir,
      "descriptor cache (default $XDG_CACHE_HOME/objmem/descriptors)");
  cmd->add_flag("--json", args->json, "JSON instead of the table");
  cmd->add_option("--plots", args->plots,
                  "write the CSV and PNG/SVG figures here");
  cmd->callback([args, &run] { run = [args] { return RunOffline(*args); }; });
}

}  // namespace objmem::cli
