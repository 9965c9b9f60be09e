#include "cloud_io/cloud_io.h"

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <stdlib.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "cloud_io/binary_pcd_reader.h"
#include "cloud_io/pcd_header.h"
#include "cloud_io/ply_header.h"

namespace objmem {
namespace {

// PCL reports failures on its console as well as in its return value; the
// returned status is the one place they are reported here. The console's
// verbosity is process-global and unguarded, so it is set once, while the
// program starts (before main, on one thread), never per call.
[[maybe_unused]] const bool kPclConsoleQuiet = [] {
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  return true;
}();

const pcl::PCLPointField* FindField(const pcl::PCLPointCloud2& blob,
                                    std::string_view name) {
  for (const pcl::PCLPointField& field : blob.fields) {
    if (field.name == name) return &field;
  }
  return nullptr;
}

}  // namespace

absl::StatusOr<SceneCloud> LoadSceneFile(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    return absl::NotFoundError(absl::StrCat(path, ": no such file"));
  }
  const std::string extension =
      absl::AsciiStrToLower(std::filesystem::path(path).extension().string());
  pcl::PCLPointCloud2 blob;
  int rc = -1;
  try {
    if (extension == ".pcd") {
      absl::StatusOr<PcdLayout> layout = CheckPcdHeader(path);
      if (!layout.ok()) return layout.status();
      // Binary data (the dataset's format) is read here: PCL's reader
      // crashes on some well-formed headers with arbitrary point bytes
      // (found by cloud_file_fuzzer).
      rc = layout->mode == "binary" ? ReadBinaryPcd(path, *layout, blob)
                                    : pcl::io::loadPCDFile(path, blob);
    } else if (extension == ".ply") {
      if (absl::Status header = CheckPlyHeader(path); !header.ok()) {
        return header;
      }
      rc = pcl::io::loadPLYFile(path, blob);
    } else {
      return absl::InvalidArgumentError(
          absl::StrCat(path, ": unsupported file type '", extension,
                       "'; expected .pcd or .ply"));
    }
  } catch (const std::exception& e) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": cannot be parsed: ", e.what()));
  }
  if (rc < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": cannot be parsed as ", extension.substr(1)));
  }

  const pcl::PCLPointField* axes[3] = {
      FindField(blob, "x"), FindField(blob, "y"), FindField(blob, "z")};
  for (const pcl::PCLPointField* field : axes) {
    if (field == nullptr || field->datatype != pcl::PCLPointField::FLOAT32) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, ": fields x, y and z of type float are required"));
    }
  }
  const pcl::PCLPointField* color = FindField(blob, "rgb");
  if (color == nullptr) color = FindField(blob, "rgba");
  if (color != nullptr && color->datatype != pcl::PCLPointField::FLOAT32 &&
      color->datatype != pcl::PCLPointField::UINT32 &&
      color->datatype != pcl::PCLPointField::INT32) {
    return absl::InvalidArgumentError(absl::StrCat(
        path, ": field ", color->name, " must be a packed 4-byte colour"));
  }

  const size_t n = static_cast<size_t>(blob.width) * blob.height;
  if (blob.data.size() < n * blob.point_step) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": data is shorter than its header declares"));
  }
  SceneCloud scene;
  scene.width = blob.width;
  scene.height = blob.height;
  PointCloud& cloud = scene.points;
  cloud.xyz.resize(3 * n);
  if (color != nullptr) cloud.rgb.resize(3 * n);
  for (size_t i = 0; i < n; ++i) {
    const uint8_t* point = blob.data.data() + i * blob.point_step;
    for (int c = 0; c < 3; ++c) {
      std::memcpy(&cloud.xyz[3 * i + c], point + axes[c]->offset,
                  sizeof(float));
    }
    if (color != nullptr) {
      uint32_t packed;
      std::memcpy(&packed, point + color->offset, sizeof(packed));
      cloud.rgb[3 * i] = static_cast<uint8_t>(packed >> 16);
      cloud.rgb[3 * i + 1] = static_cast<uint8_t>(packed >> 8);
      cloud.rgb[3 * i + 2] = static_cast<uint8_t>(packed);
    }
  }
  return scene;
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
  // PCL reads files only: the bytes go through a private temporary one.
  std::string path =
      (std::filesystem::temp_directory_path() / "objmem-cloud-XXXXXX").string();
  const char* extension = ply ? ".ply" : ".pcd";
  path += extension;
  const int fd = mkstemps(path.data(), 4);
  if (fd < 0) {
    return absl::InternalError(
        absl::StrCat("cannot create a temporary file for ", std::string(name),
                     ": ", std::strerror(errno)));
  }
  size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = write(fd, bytes.data() + written, bytes.size() - written);
    if (n <= 0) break;
    written += static_cast<size_t>(n);
  }
  close(fd);
  absl::StatusOr<SceneCloud> cloud =
      written == bytes.size()
          ? LoadSceneFile(path)
          : absl::InternalError(
                absl::StrCat("cannot write a temporary file for ",
                             std::string(name), ": ", std::strerror(errno)));
  unlink(path.c_str());
  if (cloud.ok()) return cloud;
  return absl::Status(cloud.status().code(),
                      absl::StrReplaceAll(cloud.status().message(),
                                          {{path, std::string(name)}}));
}

}  // namespace objmem
