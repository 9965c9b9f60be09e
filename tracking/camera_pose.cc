#include "tracking/camera_pose.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "absl/strings/str_cat.h"

namespace objmem {
namespace {

using Quaternion = std::array<double, 4>;  // x, y, z, w

Quaternion Normalized(const Quaternion& q) {
  const double norm =
      std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  return {q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm};
}

Quaternion Product(const Quaternion& a, const Quaternion& b) {
  return {a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1],
          a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
          a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3],
          a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2]};
}

// q·v·q* for a unit q.
std::array<double, 3> Rotate(const Quaternion& q,
                             const std::array<double, 3>& v) {
  // v + 2w(u × v) + 2u × (u × v), u the vector part.
  const std::array<double, 3> u = {q[0], q[1], q[2]};
  const std::array<double, 3> t = {2 * (u[1] * v[2] - u[2] * v[1]),
                                   2 * (u[2] * v[0] - u[0] * v[2]),
                                   2 * (u[0] * v[1] - u[1] * v[0])};
  return {v[0] + q[3] * t[0] + (u[1] * t[2] - u[2] * t[1]),
          v[1] + q[3] * t[1] + (u[2] * t[0] - u[0] * t[2]),
          v[2] + q[3] * t[2] + (u[0] * t[1] - u[1] * t[0])};
}

}  // namespace

absl::Status ValidateCameraPose(const CameraPose& pose,
                                std::string_view field) {
  const std::string name(field);
  for (double value : pose.position) {
    if (!std::isfinite(value)) {
      return absl::InvalidArgumentError(absl::StrCat(
          name, ".position is not finite (", value, "); it must be metres"));
    }
  }
  double norm_squared = 0;
  for (double value : pose.orientation) {
    if (!std::isfinite(value)) {
      return absl::InvalidArgumentError(
          absl::StrCat(name, ".orientation is not finite (", value, ")"));
    }
    norm_squared += value * value;
  }
  const double norm = std::sqrt(norm_squared);
  if (std::abs(norm - 1) > kUnitQuaternionTolerance) {
    return absl::InvalidArgumentError(
        absl::StrCat(name, ".orientation has norm ", norm,
                     "; it must be a unit quaternion (x, y, z, w) within ",
                     kUnitQuaternionTolerance));
  }
  return absl::OkStatus();
}

std::array<float, 3> ToFixedFrame(const CameraPose& pose,
                                  const std::array<float, 3>& point) {
  const std::array<double, 3> rotated =
      Rotate(Normalized(pose.orientation), {point[0], point[1], point[2]});
  return {static_cast<float>(rotated[0] + pose.position[0]),
          static_cast<float>(rotated[1] + pose.position[1]),
          static_cast<float>(rotated[2] + pose.position[2])};
}

SceneObjectGeometry ToFixedFrame(const CameraPose& pose,
                                 const SceneObjectGeometry& camera) {
  SceneObjectGeometry fixed = camera;
  fixed.centroid = ToFixedFrame(pose, camera.centroid);
  fixed.box_center = ToFixedFrame(pose, camera.box_center);
  const Quaternion box =
      Product(Normalized(pose.orientation),
              {camera.box_orientation[0], camera.box_orientation[1],
               camera.box_orientation[2], camera.box_orientation[3]});
  for (int i = 0; i < 4; ++i) {
    fixed.box_orientation[i] = static_cast<float>(box[i]);
  }
  fixed.min.fill(INFINITY);
  fixed.max.fill(-INFINITY);
  for (int corner = 0; corner < 8; ++corner) {
    const std::array<float, 3> point = {
        (corner & 1) ? camera.max[0] : camera.min[0],
        (corner & 2) ? camera.max[1] : camera.min[1],
        (corner & 4) ? camera.max[2] : camera.min[2]};
    const std::array<float, 3> moved = ToFixedFrame(pose, point);
    for (int axis = 0; axis < 3; ++axis) {
      fixed.min[axis] = std::min(fixed.min[axis], moved[axis]);
      fixed.max[axis] = std::max(fixed.max[axis], moved[axis]);
    }
  }
  return fixed;
}

}  // namespace objmem
