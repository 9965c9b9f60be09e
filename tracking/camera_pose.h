#ifndef OBJMEM_TRACKING_CAMERA_POSE_H_
#define OBJMEM_TRACKING_CAMERA_POSE_H_

// The tracking room: the objects a robot's camera sees, kept frame after
// frame as tracks with stable ids, each recognized from all its views. It
// may use the memory and scene rooms (their types: a search's result, an
// object's geometry); it knows nothing of gRPC, storage or sessions, which
// the server keeps.

#include <array>
#include <string_view>

#include "absl/status/status.h"
#include "scene/scene_object.h"

namespace objmem {

// Where the camera is in a fixed frame (tf's `map → camera`): the camera
// frame's origin in the fixed frame and the rotation from the camera frame
// to the fixed frame as a unit quaternion (x, y, z, w). The identity is a
// fixed camera, whose frame is the fixed frame.
struct CameraPose {
  std::array<double, 3> position = {0, 0, 0};
  std::array<double, 4> orientation = {0, 0, 0, 1};
};

// How far a quaternion's norm may be from 1 (tf's own tolerance for a
// normalized quaternion).
inline constexpr double kUnitQuaternionTolerance = 1e-3;

// InvalidArgument naming `field` ("camera_pose.orientation") for a
// non-finite value or a quaternion whose norm is not 1 within
// kUnitQuaternionTolerance.
absl::Status ValidateCameraPose(const CameraPose& pose, std::string_view field);

// A point of the camera frame in the fixed frame: R·p + t.
std::array<float, 3> ToFixedFrame(const CameraPose& pose,
                                  const std::array<float, 3>& point);

// An object's geometry in the fixed frame: its centroid, its oriented box
// (centre and rotation), and the axis-aligned box of the camera-frame box's
// eight corners (which holds every point of the object).
SceneObjectGeometry ToFixedFrame(const CameraPose& pose,
                                 const SceneObjectGeometry& camera);

}  // namespace objmem

#endif  // OBJMEM_TRACKING_CAMERA_POSE_H_
