#include "client/evaluation_dataset.h"

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"
#include "recognition/cloud_io.h"
#include "recognition/cloud_validation.h"

namespace objmem::cli {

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

absl::StatusOr<std::vector<double>> ParseValueList(const std::string& text,
                                                   const std::string& flag) {
  std::vector<double> values;
  const std::vector<std::string> range = absl::StrSplit(text, ':');
  if (range.size() == 3) {
    double start, stop, step;
    if (!absl::SimpleAtod(range[0], &start) ||
        !absl::SimpleAtod(range[1], &stop) ||
        !absl::SimpleAtod(range[2], &step) || step <= 0) {
      return absl::InvalidArgumentError(
          flag + " range must be START:STOP:STEP with STEP > 0");
    }
    for (int i = 0; start + i * step <= stop + 1e-9; ++i) {
      values.push_back(std::round((start + i * step) * 1e6) / 1e6);
    }
    return values;
  }
  for (absl::string_view part : absl::StrSplit(text, ',', absl::SkipEmpty())) {
    double value;
    if (!absl::SimpleAtod(part, &value)) {
      return absl::InvalidArgumentError(flag + " value '" + std::string(part) +
                                        "' is not a number");
    }
    values.push_back(value);
  }
  if (values.empty()) return absl::InvalidArgumentError(flag + " is empty");
  return values;
}

int RunPlotScript(const std::string& arguments, const std::string& dir) {
  const std::string command = std::string("/usr/bin/python3 '") +
                              OBJMEM_PLOT_SCRIPT + "' " + arguments +
                              " --out '" + dir + "' 1>&2";  // stdout is ours
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

}  // namespace objmem::cli
