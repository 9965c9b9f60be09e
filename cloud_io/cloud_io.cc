#include "cloud_io/cloud_io.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "cloud_io/pcd_file.h"
#include "cloud_io/ply_file.h"

namespace objmem {

absl::StatusOr<SceneCloud> LoadSceneFile(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    return absl::NotFoundError(absl::StrCat(path, ": no such file"));
  }
  const std::string extension =
      absl::AsciiStrToLower(std::filesystem::path(path).extension().string());
  if (extension != ".pcd" && extension != ".ply") {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": unsupported file type '", extension,
                     "'; expected .pcd or .ply"));
  }
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)),
                    std::istreambuf_iterator<char>());
  if (in.bad() || !in.is_open()) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": cannot be read: ", std::strerror(errno)));
  }
  return extension == ".pcd" ? ReadPcd(bytes, path) : ReadPly(bytes, path);
}

absl::StatusOr<PointCloud> LoadPointCloudFile(const std::string& path) {
  absl::StatusOr<SceneCloud> scene = LoadSceneFile(path);
  if (!scene.ok()) return scene.status();
  return std::move(scene->points);
}

absl::StatusOr<PointCloud> ParsePointCloudFile(std::string_view bytes,
                                               std::string_view name) {
  absl::StatusOr<SceneCloud> scene = ParseSceneFile(bytes, name);
  if (!scene.ok()) return scene.status();
  return std::move(scene->points);
}

absl::StatusOr<SceneCloud> ParseSceneFile(std::string_view bytes,
                                          std::string_view name) {
  const bool ply =
      bytes.substr(0, 4) == "ply\n" || bytes.substr(0, 5) == "ply\r\n";
  return ply ? ReadPly(bytes, name) : ReadPcd(bytes, name);
}

}  // namespace objmem
