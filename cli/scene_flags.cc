#include "cli/scene_flags.h"

#include <string_view>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"

namespace objmem::cli {
namespace {

// Every field with a flag, in --help's order.
constexpr std::string_view kFields[] = {"up",
                                        "plane_distance",
                                        "min_plane_points",
                                        "max_plane_tilt_degrees",
                                        "min_height",
                                        "max_height",
                                        "cluster_tolerance",
                                        "min_object_voxels",
                                        "max_object_voxels",
                                        "max_range",
                                        "max_objects",
                                        "voxel_size",
                                        "table_aligned_frame"};

}  // namespace

std::string SceneFlags::FlagOf(const std::string& field) {
  return "--" + absl::StrReplaceAll(field, {{"_", "-"}});
}

SceneFlags::SceneFlags(CLI::App& app, const SceneOptions& defaults)
    : options_(defaults) {
  app.add_option("--up", up_,
                 "X,Y,Z: away from gravity in the sensor frame (the table is "
                 "perpendicular to it); default: the largest plane with "
                 "objects on it")
      ->expected(3)
      ->delimiter(',');
  app.add_option("--plane-distance", options_.plane_distance,
                 "metres a table point may be from its plane")
      ->capture_default_str();
  app.add_option("--min-plane-points", options_.min_plane_points,
                 "fewest points of the table")
      ->capture_default_str();
  app.add_option("--max-plane-tilt-degrees", options_.max_plane_tilt_degrees,
                 "with --up: the table's largest tilt")
      ->capture_default_str();
  app.add_option("--min-height", options_.min_height,
                 "metres above the table where objects start")
      ->capture_default_str();
  app.add_option("--max-height", options_.max_height,
                 "metres above the table where objects end")
      ->capture_default_str();
  app.add_option("--cluster-tolerance", options_.cluster_tolerance,
                 "metres: points of one object are closer than this")
      ->capture_default_str();
  app.add_option("--min-object-voxels", options_.min_object_voxels,
                 "an object covers at least this many voxels")
      ->capture_default_str();
  app.add_option("--max-object-voxels", options_.max_object_voxels,
                 "an object covers at most this many voxels")
      ->capture_default_str();
  app.add_option("--max-range", options_.max_range,
                 "metres: farther points are ignored")
      ->capture_default_str();
  app.add_option("--max-objects", options_.max_objects,
                 "objects recognized per scene (the nearest; the rest are "
                 "counted)")
      ->capture_default_str();
  app.add_option("--voxel-size", options_.voxel_size,
                 "metres: the side of the voxels the scene is thinned to")
      ->capture_default_str();
  app.add_flag("--table-aligned-frame", options_.table_aligned_frame,
               "the paper's constraint: GOOD's Z axis along the table's "
               "normal");
}

absl::StatusOr<SceneOptions> SceneFlags::Options() const {
  SceneOptions options = options_;
  if (!up_.empty()) options.up = std::array<float, 3>{up_[0], up_[1], up_[2]};
  absl::Status valid = ValidateSceneOptions(options);
  if (valid.ok()) return options;
  // The message names the field first ("cluster_tolerance is -1; ...").
  std::string message(valid.message());
  for (std::string_view field : kFields) {
    const std::string name(field);
    if (message.rfind(name + " ", 0) == 0) {
      message = FlagOf(name) + message.substr(name.size());
      break;
    }
  }
  return absl::InvalidArgumentError(message);
}

}  // namespace objmem::cli
