#include "scene/scene_options.h"

#include <cmath>
#include <string>
#include <string_view>

#include "absl/strings/str_cat.h"

namespace objmem {
namespace {

using Kind = SceneOptionField::Kind;

constexpr double kNoLimit = 1e9;

const SceneOptionField kFields[] = {
    {"up", Kind::kVector, nullptr, nullptr, nullptr, 0, false, 0, "",
     "X,Y,Z: away from gravity in the sensor frame (the table is "
     "perpendicular to it); default: the largest plane with objects on it"},
    {"plane_distance", Kind::kReal, &SceneOptions::plane_distance, nullptr,
     nullptr, 0, true, kNoLimit, "metres",
     "how far a table point may be from its plane"},
    {"min_plane_points", Kind::kCount, nullptr, &SceneOptions::min_plane_points,
     nullptr, 3, false, kNoLimit, "points", "the fewest points of the table"},
    {"max_plane_tilt_degrees", Kind::kReal,
     &SceneOptions::max_plane_tilt_degrees, nullptr, nullptr, 0, false, 90,
     "degrees", "with --up: the table's largest tilt"},
    {"min_height", Kind::kReal, &SceneOptions::min_height, nullptr, nullptr, 0,
     false, kNoLimit, "metres", "above the table where objects start"},
    {"min_height_sigmas", Kind::kReal, &SceneOptions::min_height_sigmas,
     nullptr, nullptr, 0, false, 100, "",
     "the band's floor in spreads of the table about its plane, at each "
     "point's range (0: min_height alone)"},
    {"min_height_cap", Kind::kReal, &SceneOptions::min_height_cap, nullptr,
     nullptr, 0, false, kNoLimit, "metres",
     "the band's floor is never above this"},
    {"max_height", Kind::kReal, &SceneOptions::max_height, nullptr, nullptr, 0,
     true, kNoLimit, "metres", "above the table where objects end"},
    {"cluster_tolerance", Kind::kReal, &SceneOptions::cluster_tolerance,
     nullptr, nullptr, 0, true, kNoLimit, "metres",
     "points of one object are closer than this"},
    {"min_object_voxels", Kind::kCount, nullptr,
     &SceneOptions::min_object_voxels, nullptr, 1, false, kNoLimit, "voxels",
     "an object covers at least this many voxels"},
    {"max_object_voxels", Kind::kCount, nullptr,
     &SceneOptions::max_object_voxels, nullptr, 1, false, kNoLimit, "voxels",
     "an object covers at most this many voxels"},
    {"max_range", Kind::kReal, &SceneOptions::max_range, nullptr, nullptr, 0,
     true, kNoLimit, "metres", "farther points are ignored"},
    {"max_objects", Kind::kCount, nullptr, &SceneOptions::max_objects, nullptr,
     1, false, kMaxSceneObjects, "",
     "objects recognized per scene (the nearest; the rest are counted)"},
    {"voxel_size", Kind::kReal, &SceneOptions::voxel_size, nullptr, nullptr, 0,
     true, kNoLimit, "metres",
     "the side of the voxels the scene is thinned to"},
    {"table_aligned_frame", Kind::kSwitch, nullptr, nullptr,
     &SceneOptions::table_aligned_frame, 0, false, 0, "",
     "the paper's constraint: GOOD's Z axis along the table's normal"},
    {"split_touching", Kind::kSwitch, nullptr, nullptr,
     &SceneOptions::split_touching, 0, false, 0, "",
     "cut objects that touch where their surfaces meet in a concave crease "
     "(LCCP), kept apart where the memory knows the pieces better than the "
     "whole"},
};

// A field's own limits, as the table gives them.
absl::Status CheckField(const SceneOptionField& field,
                        const SceneOptions& options, const std::string& name) {
  if (field.kind == Kind::kVector || field.kind == Kind::kSwitch) {
    return absl::OkStatus();
  }
  const double value = field.kind == Kind::kReal
                           ? options.*field.real
                           : static_cast<double>(options.*field.count);
  const bool low_ok = field.low_open ? value > field.low : value >= field.low;
  const bool unbounded = field.high >= kNoLimit;
  if (std::isfinite(value) && low_ok && (unbounded || value <= field.high)) {
    return absl::OkStatus();
  }
  const std::string unit =
      field.unit.empty() ? ""
                         : absl::StrCat(" (", std::string(field.unit), ")");
  if (field.kind == Kind::kReal && unbounded) {
    return absl::InvalidArgumentError(
        absl::StrCat(name, " is ", value, "; it must be a finite value ",
                     field.low_open ? "> " : ">= ", field.low, unit));
  }
  return absl::InvalidArgumentError(
      absl::StrCat(name, " is ", value, "; it must be in [", field.low, ", ",
                   unbounded ? kNoLimit : field.high, "]", unit));
}

}  // namespace

std::span<const SceneOptionField> SceneOptionFields() { return kFields; }

absl::Status ValidateSceneOptions(const SceneOptions& options,
                                  const OptionNamer& namer) {
  const auto name = [&](std::string_view field) {
    return namer ? namer(field) : std::string(field);
  };
  if (options.up) {
    const auto& up = *options.up;
    const double length = std::sqrt(
        double{up[0]} * up[0] + double{up[1]} * up[1] + double{up[2]} * up[2]);
    if (!std::isfinite(length) || length < 1e-6) {
      return absl::InvalidArgumentError(absl::StrCat(
          name("up"), " is (", up[0], ", ", up[1], ", ", up[2],
          "); it must be a finite vector of length > 0 (or unset)"));
    }
  }
  for (const SceneOptionField& field : kFields) {
    if (absl::Status valid = CheckField(field, options, name(field.name));
        !valid.ok()) {
      return valid;
    }
  }
  if (options.min_height > options.min_height_cap) {
    return absl::InvalidArgumentError(absl::StrCat(
        name("min_height"), " is ", options.min_height, "; it must be at most ",
        name("min_height_cap"), " (", options.min_height_cap, ")"));
  }
  if (options.min_height_cap >= options.max_height) {
    return absl::InvalidArgumentError(
        absl::StrCat(name("min_height_cap"), " is ", options.min_height_cap,
                     "; it must be below ", name("max_height"), " (",
                     options.max_height, ")"));
  }
  if (options.voxel_size > options.cluster_tolerance) {
    return absl::InvalidArgumentError(absl::StrCat(
        name("voxel_size"), " is ", options.voxel_size, "; it must be at most ",
        name("cluster_tolerance"), " (", options.cluster_tolerance,
        "), or objects closer than a voxel would merge"));
  }
  // PCL's VoxelGrid numbers its cubes in an int32: at most 1000 along each
  // side of the range's cube.
  if (options.voxel_size < options.max_range / 500) {
    return absl::InvalidArgumentError(absl::StrCat(
        name("voxel_size"), " is ", options.voxel_size, "; with ",
        name("max_range"), " ", options.max_range, " it must be at least ",
        name("max_range"), " / 500 (", options.max_range / 500, ")"));
  }
  if (options.max_object_voxels < options.min_object_voxels) {
    return absl::InvalidArgumentError(absl::StrCat(
        name("max_object_voxels"), " is ", options.max_object_voxels,
        "; it must be at least ", name("min_object_voxels"), " (",
        options.min_object_voxels, ")"));
  }
  return absl::OkStatus();
}

}  // namespace objmem
