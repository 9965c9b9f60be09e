#include "cli/lighting_evaluation_command.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "cli/evaluation_fields.h"
#include "cli/plot_script.h"
#include "cli/recognition_flags.h"
#include "cloud/float_text.h"
#include "evaluation/cross_validation.h"
#include "evaluation/evaluation_dataset.h"
#include "evaluation/lighting.h"

namespace objmem::cli {
namespace {

using nlohmann::json;

struct LightingArguments {
  std::string dataset;
  std::unique_ptr<RecognitionFlags> recognition;
  std::string changes = "brightness,temperature,lamp,noise";
  std::string strengths;  // with one change: its sweep instead of the default
  int folds = 10;
  uint64_t seed = 1;
  std::string csv;
  std::string plots;
  bool json = false;
};

// The conditions the flags name. InvalidArgument naming the flag.
absl::StatusOr<std::vector<LightingCondition>> Conditions(
    const LightingArguments& args) {
  std::vector<LightChange> changes;
  const std::vector<std::string> change_words =
      absl::StrSplit(args.changes, ',', absl::SkipEmpty());
  for (const std::string& word : change_words) {
    absl::StatusOr<LightChange> change = ParseLightChange(word);
    if (!change.ok()) return change.status();
    changes.push_back(*change);
  }
  if (changes.empty()) return absl::InvalidArgumentError("--change is empty");
  std::vector<double> strengths;
  if (!args.strengths.empty()) {
    if (changes.size() != 1) {
      return absl::InvalidArgumentError(
          "--strengths needs exactly one --change");
    }
    const std::vector<std::string> words =
        absl::StrSplit(args.strengths, ',', absl::SkipEmpty());
    for (const std::string& word : words) {
      double value;
      if (!absl::SimpleAtod(word, &value)) {
        return absl::InvalidArgumentError(
            absl::StrCat("--strengths value '", word, "' is not a number"));
      }
      strengths.push_back(value);
    }
  }
  std::vector<LightingCondition> conditions;
  for (LightChange change : changes) {
    for (double s : strengths.empty() ? DefaultStrengths(change) : strengths) {
      if (absl::Status valid = ValidateStrength(change, s); !valid.ok()) {
        return valid;
      }
      conditions.push_back({change, s});
    }
  }
  return conditions;
}

// Every configuration: the flags' sweep, or (no colour flag given) every
// colour space and model at the flags' weights (none at w = 0); and shape
// only, once per shape and distance.
absl::StatusOr<std::vector<RecognitionOptions>> Configurations(
    const LightingArguments& args) {
  absl::StatusOr<std::vector<RecognitionOptions>> sweep =
      args.recognition->Sweep();
  if (!sweep.ok()) return sweep.status();
  std::vector<RecognitionOptions> out;
  std::set<std::string> seen;
  const auto add = [&](const RecognitionOptions& options) {
    if (seen.insert(DescribeRecognitionOptions(options)).second) {
      out.push_back(options);
    }
  };
  for (const RecognitionOptions& options : *sweep) {
    RecognitionOptions shape_only = options;
    shape_only.color = ColorOptions{};
    shape_only.color_weight = 0;
    add(shape_only);
    if (args.recognition->AnyGiven(RecognitionFlags::kColor)) {
      if (options.color.space != ColorSpace::kNone) add(options);
      continue;
    }
    if (options.color_weight == 0) continue;  // colour would not count
    for (ColorSpace space :
         {ColorSpace::kRgb, ColorSpace::kYuv, ColorSpace::kHsv}) {
      for (ColorModel model :
           {ColorModel::kPerPoint, ColorModel::kMeanColor,
            ColorModel::kHistogram, ColorModel::kUniformHistogram,
            ColorModel::kNoiseFloorHistogram}) {
        RecognitionOptions colour = options;
        colour.color.space = space;
        colour.color.model = model;
        add(colour);
      }
    }
  }
  return out;
}

int RunLighting(const LightingArguments& args) {
  const auto usage = [](const absl::Status& status) {
    std::cerr << "objmem-lab evaluate lighting: " << status.message() << "\n";
    return 2;
  };
  absl::StatusOr<std::vector<LightingCondition>> conditions = Conditions(args);
  if (!conditions.ok()) return usage(conditions.status());
  absl::StatusOr<std::vector<RecognitionOptions>> configurations =
      Configurations(args);
  if (!configurations.ok()) return usage(configurations.status());
  absl::StatusOr<EvaluationDataset> dataset =
      LoadEvaluationDataset(args.dataset);
  if (!dataset.ok()) {
    std::cerr << "objmem-lab evaluate lighting: " << dataset.status().message()
              << "\n";
    return 1;
  }
  absl::StatusOr<std::vector<int>> folds = StratifiedFolds(
      dataset->teaching.category_of_view, args.folds, args.seed);
  if (!folds.ok()) return usage(folds.status());
  const auto start = std::chrono::steady_clock::now();
  absl::StatusOr<std::vector<LightingResult>> results =
      EvaluateLighting(dataset->clouds, dataset->teaching.category_of_view,
                       *folds, *configurations, *conditions, args.seed);
  if (!results.ok()) {
    std::cerr << "objmem-lab evaluate lighting: " << results.status().message()
              << "\n";
    return 1;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  std::fprintf(stderr, "%zu results in %.1f s\n", results->size(), seconds);

  const auto row_json = [&](const LightingResult& r) {
    const ColorOptions& c = r.options.color;
    json row{{"change", std::string(LightChangeName(r.condition.change))},
             {"strength", r.condition.strength},
             {"colour", ColorOptionsName(c)},
             {"configuration", DescribeRecognitionOptions(r.options)},
             {"accuracy", r.accuracy},
             {"fold_accuracy", r.fold_accuracy}};
    row.update(ColorFields(r.options));
    return row;
  };
  const std::string csv_path =
      !args.csv.empty()
          ? args.csv
          : (args.plots.empty() ? "" : args.plots + "/lighting.csv");
  if (!args.plots.empty()) std::filesystem::create_directories(args.plots);
  if (!csv_path.empty()) {
    std::ofstream csv(csv_path);
    csv << "change,strength,colour,color_space,color_model,color_bins,"
           "color_weight,accuracy\n";
    for (const LightingResult& r : *results) {
      const json j = row_json(r);
      csv << j["change"].get<std::string>() << "," << r.condition.strength
          << "," << j["colour"].get<std::string>() << ","
          << j["color_space"].get<std::string>() << ","
          << j["color_model"].get<std::string>() << ","
          << j["color_bins"].get<std::string>() << ","
          << FloatText(r.options.color_weight) << "," << r.accuracy << "\n";
    }
  }
  if (!args.plots.empty() &&
      RunPlotScript({"--lighting", csv_path}, args.plots) != 0) {
    std::cerr << "objmem-lab evaluate lighting: plotting failed\n";
    return 1;
  }
  if (args.json) {
    json list = json::array();
    for (const LightingResult& r : *results) list.push_back(row_json(r));
    std::cout << json{{"results", list}, {"seconds", seconds}}.dump() << "\n";
    return 0;
  }
  // One table per change: a row per strength, a column per configuration.
  std::map<std::pair<int, double>, std::vector<const LightingResult*>> cells;
  for (const LightingResult& r : *results) {
    cells[{static_cast<int>(r.condition.change), r.condition.strength}]
        .push_back(&r);
  }
  int change = -1;
  for (const auto& [key, row] : cells) {
    if (key.first != change) {
      change = key.first;
      std::printf(
          "\n%s\n\n| strength |",
          std::string(LightChangeName(row[0]->condition.change)).c_str());
      for (const LightingResult* r : row) {
        std::printf(" %s |", ColorOptionsName(r->options.color).c_str());
      }
      std::printf("\n| --- |");
      for (size_t i = 0; i < row.size(); ++i) std::printf(" --- |");
      std::printf("\n");
    }
    std::printf("| %g |", key.second);
    for (const LightingResult* r : row) std::printf(" %.3f |", r->accuracy);
    std::printf("\n");
  }
  return 0;
}

}  // namespace

void AddLightingEvaluationCommand(CLI::App& evaluate,
                                  std::function<int()>& run) {
  auto args = std::make_shared<LightingArguments>();
  CLI::App* cmd = evaluate.add_subcommand(
      "lighting",
      "Recognition under changed light (brightness, colour temperature, a "
      "lamp, sensor noise), k-fold");
  cmd->add_option("--dataset", args->dataset, "one subfolder per category")
      ->required();
  args->recognition = std::make_unique<RecognitionFlags>(
      *cmd, ServiceDefaultRecognitionOptions(),
      RecognitionFlags::kShape | RecognitionFlags::kColor |
          RecognitionFlags::kColorWeight | RecognitionFlags::kDistance);
  cmd->add_option("--change", args->changes,
                  "brightness, temperature, lamp, noise (a list)")
      ->capture_default_str();
  cmd->add_option("--strengths", args->strengths,
                  "with one --change: its strengths (a list) instead of the "
                  "default sweep");
  cmd->add_option("--folds", args->folds, "k")->capture_default_str();
  cmd->add_option("--seed", args->seed,
                  "seed of the folds, the lamp positions and the noise")
      ->capture_default_str();
  cmd->add_option("--csv", args->csv, "also write every result here");
  cmd->add_flag("--json", args->json, "JSON instead of the tables");
  cmd->add_option("--plots", args->plots,
                  "write the CSV and PNG/SVG figures here");
  cmd->callback([args, &run] { run = [args] { return RunLighting(*args); }; });
}

}  // namespace objmem::cli
