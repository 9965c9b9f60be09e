#include "evaluation/evaluation_dataset.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "absl/strings/str_cat.h"
#include "cloud_io/cloud_io.h"
#include "evaluation/lighting.h"
#include "recognition/cloud_validation.h"

namespace objmem {

namespace {

void AddCameraNoise(EvaluationDataset& dataset, double sigma) {
  for (size_t v = 0; v < dataset.clouds.size(); ++v) {
    // FNV-1a of the file's name: the same seed wherever the dataset lies.
    uint64_t seed = 14695981039346656037ull;
    for (const char c :
         std::filesystem::path(dataset.files[v]).filename().string()) {
      seed = (seed ^ static_cast<unsigned char>(c)) * 1099511628211ull;
    }
    dataset.clouds[v] =
        ApplyLightChange(dataset.clouds[v], LightChange::kNoise, sigma, seed);
  }
}

}  // namespace

absl::StatusOr<EvaluationDataset> LoadEvaluationDataset(const std::string& dir,
                                                        double camera_noise) {
  if (!(camera_noise >= 0 && camera_noise <= 255)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "camera_noise is ", camera_noise, "; it must be in [0, 255] (of 255)"));
  }
  namespace fs = std::filesystem;
  EvaluationDataset dataset;
  std::error_code error;
  std::vector<fs::path> categories;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, error)) {
    if (e.is_directory()) categories.push_back(e.path());
  }
  if (error) return absl::NotFoundError(dir + ": " + error.message());
  std::sort(categories.begin(), categories.end());
  for (const fs::path& category : categories) {
    std::vector<fs::path> files;
    for (const fs::directory_entry& e : fs::directory_iterator(category)) {
      const std::string extension = e.path().extension().string();
      if (e.is_regular_file() && (extension == ".pcd" || extension == ".ply")) {
        files.push_back(e.path());
      }
    }
    if (files.empty()) continue;
    std::sort(files.begin(), files.end());
    const int id = static_cast<int>(dataset.teaching.categories.size());
    dataset.teaching.categories.push_back(category.filename().string());
    for (const fs::path& file : files) {
      absl::StatusOr<PointCloud> cloud = LoadPointCloudFile(file.string());
      if (!cloud.ok()) return cloud.status();
      absl::StatusOr<PointCloud> prepared = PrepareCloud(*std::move(cloud));
      if (!prepared.ok()) {
        return absl::InvalidArgumentError(
            file.string() + ": " + std::string(prepared.status().message()));
      }
      dataset.files.push_back(file.string());
      dataset.clouds.push_back(*std::move(prepared));
      dataset.teaching.category_of_view.push_back(id);
    }
  }
  if (dataset.clouds.empty()) return absl::NotFoundError(dir + ": no views");
  if (camera_noise > 0) AddCameraNoise(dataset, camera_noise);
  return dataset;
}

}  // namespace objmem
