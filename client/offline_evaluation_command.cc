#include "client/offline_evaluation_command.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "client/evaluation_dataset.h"
#include "recognition/color_constancy.h"
#include "recognition/cross_validation.h"
#include "recognition/shape_descriptor.h"

namespace objmem::cli {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

struct OfflineArguments {
  std::string dataset;
  std::string descriptors = "good";
  std::string bins = "15";
  std::string sign_modes = "per_axis";  // the service default
  std::string vfh_radii = "0.06";
  std::string distances = "manhattan";
  std::string color_space = "none";
  std::string color_weights = "0";
  int folds = 10;
  uint64_t seed = 1;
  std::string csv;
  std::string cache_dir;
  std::string plots;
  bool json = false;
};

uint64_t Fnv1a(std::string_view bytes, uint64_t hash = 1469598103934665603ull) {
  for (unsigned char c : bytes) hash = (hash ^ c) * 1099511628211ull;
  return hash;
}

std::string DefaultCacheDir() {
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  const char* home = std::getenv("HOME");
  const std::string base =
      xdg ? xdg : (home ? std::string(home) + "/.cache" : "/tmp");
  return base + "/objmem/descriptors";
}

// Every view's shape descriptor under `shape`, from the cache when it has
// it (keyed by the configuration and the file's bytes), computed on all
// cores otherwise.
absl::StatusOr<std::vector<std::vector<float>>> Describe(
    const EvaluationDataset& dataset, const ShapeDescriptorOptions& shape,
    const std::string& cache_dir, const std::string& name) {
  RecognitionOptions for_key;
  for_key.shape = shape;
  const std::string key = DescribeRecognitionOptions(for_key);
  const fs::path dir = fs::path(cache_dir) / absl::StrCat(Fnv1a(key));
  std::error_code ignored;
  fs::create_directories(dir, ignored);
  std::vector<std::vector<float>> shapes(dataset.clouds.size());
  std::atomic<size_t> next{0}, done{0};
  std::mutex failure_mutex;
  absl::Status failure;
  std::vector<std::thread> workers;
  for (unsigned t = 0; t < std::max(1u, std::thread::hardware_concurrency());
       ++t) {
    workers.emplace_back([&] {
      for (size_t v; (v = next++) < dataset.clouds.size();) {
        std::ifstream in(dataset.files[v], std::ios::binary);
        const std::string bytes((std::istreambuf_iterator<char>(in)), {});
        const fs::path file = dir / absl::StrCat(Fnv1a(bytes), ".f32");
        const size_t size = static_cast<size_t>(ShapeDescriptorSize(shape));
        std::ifstream cached(file, std::ios::binary);
        std::vector<float> values(size);
        if (cached.read(reinterpret_cast<char*>(values.data()),
                        size * sizeof(float)) &&
            cached.peek() == EOF) {
          shapes[v] = std::move(values);
        } else {
          absl::StatusOr<std::vector<float>> computed =
              ComputeShapeDescriptor(dataset.clouds[v], shape);
          if (!computed.ok()) {
            std::lock_guard lock(failure_mutex);
            failure = absl::InvalidArgumentError(
                dataset.files[v] + ": " +
                std::string(computed.status().message()));
            continue;
          }
          const fs::path partial = file.string() + ".tmp" + std::to_string(v);
          std::ofstream(partial, std::ios::binary)
              .write(reinterpret_cast<const char*>(computed->data()),
                     computed->size() * sizeof(float));
          fs::rename(partial, file, ignored);  // atomic: never half a file
          shapes[v] = *std::move(computed);
        }
        const size_t finished = ++done;
        if (finished % 50 == 0 || finished == dataset.clouds.size()) {
          std::fprintf(stderr, "\rdescribing %-24s %zu/%zu", name.c_str(),
                       finished, dataset.clouds.size());
        }
      }
    });
  }
  for (std::thread& t : workers) t.join();
  std::fprintf(stderr, "\n");
  if (!failure.ok()) return failure;
  return shapes;
}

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
    std::cerr << "objmem evaluate offline: " << status.message() << "\n";
    return 2;
  };
  // The grid of shape descriptors.
  std::vector<ShapeDescriptorOptions> shapes;
  absl::StatusOr<std::vector<double>> bins =
      ParseValueList(args.bins, "--bins");
  absl::StatusOr<std::vector<double>> radii =
      ParseValueList(args.vfh_radii, "--vfh-radius");
  absl::StatusOr<std::vector<double>> weights =
      ParseValueList(args.color_weights, "--color-weight");
  for (const absl::Status& s :
       {bins.status(), radii.status(), weights.status()}) {
    if (!s.ok()) return usage(s);
  }
  for (absl::string_view name :
       absl::StrSplit(args.descriptors, ',', absl::SkipEmpty())) {
    absl::StatusOr<ShapeDescriptorKind> kind =
        ParseShapeDescriptor(std::string(name));
    if (!kind.ok()) return usage(kind.status());
    ShapeDescriptorOptions shape;
    shape.kind = *kind;
    if (*kind == ShapeDescriptorKind::kGood) {
      for (absl::string_view mode :
           absl::StrSplit(args.sign_modes, ',', absl::SkipEmpty())) {
        absl::StatusOr<SignMode> sign = ParseSignMode(std::string(mode));
        if (!sign.ok()) return usage(sign.status());
        for (double b : *bins) {
          shape.good.bins = static_cast<int>(b);
          shape.good.sign_mode = *sign;
          shapes.push_back(shape);
        }
      }
    } else if (*kind == ShapeDescriptorKind::kVfh) {
      for (double r : *radii) {
        shape.vfh_normal_radius = r;
        shapes.push_back(shape);
      }
    } else {
      shapes.push_back(shape);
    }
  }
  std::vector<DistanceFunction> distances;
  if (args.distances == "all") {
    distances.assign(kAllDistanceFunctions.begin(),
                     kAllDistanceFunctions.end());
  } else {
    for (absl::string_view name :
         absl::StrSplit(args.distances, ',', absl::SkipEmpty())) {
      absl::StatusOr<DistanceFunction> d =
          ParseDistanceFunction(std::string(name));
      if (!d.ok()) return usage(d.status());
      distances.push_back(*d);
    }
  }
  absl::StatusOr<ColorSpace> space = ParseColorSpace(args.color_space);
  if (!space.ok()) return usage(space.status());
  for (const ShapeDescriptorOptions& shape : shapes) {
    if (absl::Status valid = ValidateShapeDescriptorOptions(shape);
        !valid.ok()) {
      return usage(valid);
    }
  }

  absl::StatusOr<EvaluationDataset> dataset =
      LoadEvaluationDataset(args.dataset);
  if (!dataset.ok()) {
    std::cerr << "objmem evaluate offline: " << dataset.status().message()
              << "\n";
    return 1;
  }
  absl::StatusOr<std::vector<int>> folds = StratifiedFolds(
      dataset->teaching.category_of_view, args.folds, args.seed);
  if (!folds.ok()) return usage(folds.status());
  std::vector<Color> colors(dataset->clouds.size(), Color{0, 0, 0});
  if (*space != ColorSpace::kNone) {
    for (size_t v = 0; v < dataset->clouds.size(); ++v) {
      absl::StatusOr<Color> color =
          ComputeColorConstancy(dataset->clouds[v], *space);
      if (!color.ok()) return usage(color.status());
      colors[v] = *color;
    }
  }
  const std::string cache =
      args.cache_dir.empty() ? DefaultCacheDir() : args.cache_dir;
  const int threads =
      static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<Row> rows;
  const size_t total = shapes.size() * distances.size() * weights->size();
  for (const ShapeDescriptorOptions& shape : shapes) {
    RecognitionOptions named;
    named.shape = shape;
    absl::StatusOr<std::vector<std::vector<float>>> described =
        Describe(*dataset, shape, cache,
                 DescribeRecognitionOptions(named).substr(11, 24));
    if (!described.ok()) {
      std::cerr << "objmem evaluate offline: " << described.status().message()
                << "\n";
      return 1;
    }
    std::vector<ObjectView> views(dataset->clouds.size());
    for (size_t v = 0; v < views.size(); ++v)
      views[v] = {(*described)[v], colors[v]};
    for (DistanceFunction distance : distances) {
      for (double w : *weights) {
        Row row;
        row.options.shape = shape;
        row.options.distance = distance;
        row.options.color_space = *space;
        row.options.color_weight = static_cast<float>(w);
        const auto start = std::chrono::steady_clock::now();
        absl::StatusOr<CrossValidationResult> result =
            CrossValidate(views, dataset->teaching.category_of_view, *folds,
                          row.options, threads);
        if (!result.ok()) return usage(result.status());
        row.seconds = std::chrono::duration<double>(
                          std::chrono::steady_clock::now() - start)
                          .count();
        row.accuracy = result->accuracy;
        row.fold_accuracy = result->fold_accuracy;
        rows.push_back(row);
        std::fprintf(stderr, "\r%zu/%zu configurations", rows.size(), total);
      }
    }
  }
  std::fprintf(stderr, "\n");
  std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
    return a.accuracy > b.accuracy ||
           (a.accuracy == b.accuracy && a.seconds < b.seconds);
  });

  const auto row_json = [&](const Row& r) {
    return json{
        {"descriptor", std::string(ShapeDescriptorName(r.options.shape.kind))},
        {"bins", r.options.shape.good.bins},
        {"sign_mode",
         std::string(SignModeName(r.options.shape.good.sign_mode))},
        {"vfh_normal_radius", r.options.shape.vfh_normal_radius},
        {"distance", std::string(DistanceFunctionName(r.options.distance))},
        {"color_space", std::string(ColorSpaceName(r.options.color_space))},
        {"color_weight", r.options.color_weight},
        {"accuracy", r.accuracy},
        {"fold_accuracy", r.fold_accuracy},
        {"seconds", r.seconds},
        {"folds", args.folds},
        {"seed", args.seed}};
  };
  const std::string csv_path =
      !args.csv.empty()
          ? args.csv
          : (args.plots.empty() ? "" : args.plots + "/offline.csv");
  if (!args.plots.empty()) fs::create_directories(args.plots);
  if (!csv_path.empty()) {
    std::ofstream csv(csv_path);
    csv << "descriptor,bins,sign_mode,vfh_normal_radius,distance,color_space,"
           "color_weight,accuracy,seconds\n";
    for (const Row& r : rows) {
      const json j = row_json(r);
      csv << j["descriptor"].get<std::string>() << "," << j["bins"] << ","
          << j["sign_mode"].get<std::string>() << "," << j["vfh_normal_radius"]
          << "," << j["distance"].get<std::string>() << ","
          << j["color_space"].get<std::string>() << "," << j["color_weight"]
          << "," << r.accuracy << "," << r.seconds << "\n";
    }
  }
  if (!args.plots.empty() &&
      RunPlotScript("--offline '" + csv_path + "'", args.plots) != 0) {
    std::cerr << "objmem evaluate offline: plotting failed\n";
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
        o.color_space == ColorSpace::kNone
            ? "---"
            : absl::StrCat(std::string(ColorSpaceName(o.color_space)),
                           " w=", o.color_weight);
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
  cmd->add_option("--descriptor", args->descriptors, "list of good, esf, vfh")
      ->capture_default_str();
  cmd->add_option("--bins", args->bins, "GOOD bins: list or START:STOP:STEP")
      ->capture_default_str();
  cmd->add_option("--sign-mode", args->sign_modes,
                  "list of reference, per_axis")
      ->capture_default_str();
  cmd->add_option("--vfh-radius", args->vfh_radii, "VFH normal radii (m)")
      ->capture_default_str();
  cmd->add_option("--distance", args->distances, "list, or all (the 14)")
      ->capture_default_str();
  cmd->add_option("--color-space", args->color_space, "none, rgb, yuv or hsv")
      ->capture_default_str();
  cmd->add_option("--color-weight", args->color_weights,
                  "list or START:STOP:STEP")
      ->capture_default_str();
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
