#ifndef OBJMEM_EVALUATION_SYNTHETIC_SCENE_H_
#define OBJMEM_EVALUATION_SYNTHETIC_SCENE_H_

#include <array>
#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "cloud/point_cloud.h"
#include "cloud/scene_cloud.h"

namespace objmem {

// A pinhole depth camera as the Kinect: 640 × 480, fx = fy = 525,
// principal point (319.5, 239.5), depth noise growing with the square of
// the distance (Nguyen, Izadi and Lovell 2012: σ = 1.2 mm + 1.9 mm ·
// (z − 0.4 m)²), times `noise` (0: none; 2: a camera twice as noisy).
struct SensorModel {
  int width = 640;
  int height = 480;
  double fx = 525, fy = 525, cx = 319.5, cy = 239.5;
  double noise = 1;
};

struct SyntheticSceneOptions {
  // Objects stand in a row (two when one does not fit) across the table,
  // this far apart (metres between neighbouring footprints, >= 0).
  double gap = 0.05;
  // Or each view's footprint centre on the table (x, y in the world's
  // metres: x to the right, y away from the default camera, the table
  // [-0.6, 0.6] × [-0.35, 0.45]), one per view, when not empty: a sequence's
  // objects stay where they are while others come and go.
  std::vector<std::array<double, 2>> positions;
  // The camera turned this far about the table's vertical axis through the
  // point it looks at (degrees; 0: in front of the table): a camera on an
  // arc around the table.
  double camera_azimuth_degrees = 0;
  // A box between the camera and the table (a hand passing in front), in
  // the world's metres, when min < max on every axis; rendered as a grey
  // surface, part of no object.
  std::array<double, 3> occluder_min = {0, 0, 0};
  std::array<double, 3> occluder_max = {0, 0, 0};
  // The row stands along the table's front edge instead, each footprint
  // within 5 mm of it.
  bool at_edge = false;
  uint64_t seed = 1;
  SensorModel sensor;
};

// A rendered table-top frame and what is truly in it.
struct SyntheticScene {
  SceneCloud cloud;  // organized, NaN where nothing is seen
  // Per object (in the order of the views given): the pixels (indices into
  // cloud) where it is seen.
  std::vector<std::vector<int>> truth;
  // The table's up in the sensor frame (unit).
  std::array<float, 3> up;
  // Where the sensor is in the world (the table's frame, z up): its
  // optical frame's origin and the rotation from it to the world, a unit
  // quaternion (x, y, z, w) — the pose a robot's tf gives.
  std::array<double, 3> camera_position;
  std::array<double, 4> camera_orientation;
};

// Stands each view on a simulated table (1.2 × 0.8 m, on a floor 0.72 m
// below) and renders what the sensor sees from 1 m away, looking down at
// about 37°, with a z-buffer: the table and floor analytically, each view's
// points as discs as wide as its point spacing (so its surface has no
// holes). A view's frame is the dataset's, object-centred with z up (the
// restaurant set's Gazebo frame: cans stand along z, plates and cutlery
// lie in x–y): it is only moved, its lowest point onto the table. Colours
// are the views' own; table and floor are grey. Deterministic in `seed`
// (the row's jitter and the depth noise).
//
// InvalidArgument when a view has no points, for a negative gap or sensor
// noise, or for positions that are not one per view.
absl::StatusOr<SyntheticScene> RenderSyntheticScene(
    const std::vector<const PointCloud*>& views,
    const SyntheticSceneOptions& options);

}  // namespace objmem

#endif  // OBJMEM_EVALUATION_SYNTHETIC_SCENE_H_
