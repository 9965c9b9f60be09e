#include "scene/scene_options.h"

#include <cmath>
#include <string>
#include <string_view>

#include "absl/strings/str_cat.h"

namespace objmem {
namespace {

absl::Status Positive(std::string_view name, double value) {
  if (std::isfinite(value) && value > 0) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat(std::string(name), " is ", value,
                   "; it must be a finite value > 0 (metres)"));
}

absl::Status InRange(std::string_view name, double value, double low,
                     double high) {
  if (value >= low && value <= high) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat(std::string(name), " is ",
                                                 value, "; it must be in [",
                                                 low, ", ", high, "]"));
}

}  // namespace

absl::Status ValidateSceneOptions(const SceneOptions& options) {
  if (options.up) {
    const auto& up = *options.up;
    const double length = std::sqrt(
        double{up[0]} * up[0] + double{up[1]} * up[1] + double{up[2]} * up[2]);
    if (!std::isfinite(length) || length < 1e-6) {
      return absl::InvalidArgumentError(absl::StrCat(
          "up is (", up[0], ", ", up[1], ", ", up[2],
          "); it must be a finite vector of length > 0 (or unset)"));
    }
  }
  for (const auto& [name, value] :
       {std::pair<std::string_view, double>{"plane_distance",
                                            options.plane_distance},
        {"cluster_tolerance", options.cluster_tolerance},
        {"max_range", options.max_range},
        {"voxel_size", options.voxel_size},
        {"max_height", options.max_height}}) {
    if (absl::Status valid = Positive(name, value); !valid.ok()) return valid;
  }
  if (!(options.min_height >= 0) || !std::isfinite(options.min_height)) {
    return absl::InvalidArgumentError(
        absl::StrCat("min_height is ", options.min_height,
                     "; it must be a finite value >= 0 (metres)"));
  }
  if (options.min_height >= options.max_height) {
    return absl::InvalidArgumentError(absl::StrCat(
        "min_height is ", options.min_height, "; it must be below max_height (",
        options.max_height, ")"));
  }
  if (options.voxel_size > options.cluster_tolerance) {
    return absl::InvalidArgumentError(absl::StrCat(
        "voxel_size is ", options.voxel_size,
        "; it must be at most cluster_tolerance (", options.cluster_tolerance,
        "), or objects closer than a voxel would merge"));
  }
  // PCL's VoxelGrid numbers its cubes in an int32: at most 1000 along each
  // side of the range's cube.
  if (options.voxel_size < options.max_range / 500) {
    return absl::InvalidArgumentError(absl::StrCat(
        "voxel_size is ", options.voxel_size, "; with max_range ",
        options.max_range, " it must be at least max_range / 500 (",
        options.max_range / 500, ")"));
  }
  if (absl::Status valid = InRange("max_plane_tilt_degrees",
                                   options.max_plane_tilt_degrees, 0, 90);
      !valid.ok()) {
    return valid;
  }
  if (absl::Status valid =
          InRange("min_plane_points", options.min_plane_points, 3, 1e9);
      !valid.ok()) {
    return valid;
  }
  if (absl::Status valid =
          InRange("min_object_voxels", options.min_object_voxels, 1, 1e9);
      !valid.ok()) {
    return valid;
  }
  if (options.max_object_voxels < options.min_object_voxels) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_object_voxels is ", options.max_object_voxels,
                     "; it must be at least min_object_voxels (",
                     options.min_object_voxels, ")"));
  }
  return InRange("max_objects", options.max_objects, 1, kMaxSceneObjects);
}

}  // namespace objmem
