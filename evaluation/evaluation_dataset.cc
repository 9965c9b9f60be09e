#include "evaluation/evaluation_dataset.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "cloud_io/cloud_io.h"
#include "recognition/cloud_validation.h"

namespace objmem {

absl::StatusOr<EvaluationDataset> LoadEvaluationDataset(
    const std::string& dir) {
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
  return dataset;
}

}  // namespace objmem
