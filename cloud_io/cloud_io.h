#ifndef OBJMEM_CLOUD_IO_CLOUD_IO_H_
#define OBJMEM_CLOUD_IO_CLOUD_IO_H_

// The cloud_io room: clouds in others' formats read into the plain cloud —
// point cloud files (PCD: pcd_file.h, PLY: ply_file.h) and ROS's PointCloud2
// layout (point_cloud2.h), all read by objmem's own code. It uses the cloud
// room only, never PCL, so that a robot's client reads files without it.
// Every function is a plain function of its arguments (and the file).

#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "cloud/point_cloud.h"
#include "cloud/scene_cloud.h"

namespace objmem {

// Loads a .pcd (ascii, binary or binary_compressed) or .ply (ascii or
// binary) file. x, y and z are required (float); colour is taken from an
// `rgb` or `rgba` field (packed as PCL packs it) or PLY's red, green and blue
// when present. Other fields (normals, imX, imY, curvature, ...) are
// ignored; organized clouds are read point by point. The result is not
// validated: pass it to PrepareCloud.
// Returns NotFound for a missing file and InvalidArgument for an unreadable
// one or one without x/y/z, with the path in the message.
absl::StatusOr<PointCloud> LoadPointCloudFile(const std::string& path);

// The same, keeping what a scene needs: every point in the file's order,
// NaNs included, with the file's width and height (an organized frame stays
// organized).
absl::StatusOr<SceneCloud> LoadSceneFile(const std::string& path);

// The same for a file's bytes received over the network (an HTTP body):
// PLY when they start with the line "ply", else PCD. Messages name the file
// `name` instead of a path.
absl::StatusOr<PointCloud> ParsePointCloudFile(std::string_view bytes,
                                               std::string_view name);
absl::StatusOr<SceneCloud> ParseSceneFile(std::string_view bytes,
                                          std::string_view name);

}  // namespace objmem

#endif  // OBJMEM_CLOUD_IO_CLOUD_IO_H_
