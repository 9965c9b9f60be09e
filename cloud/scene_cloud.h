#ifndef OBJMEM_CLOUD_SCENE_CLOUD_H_
#define OBJMEM_CLOUD_SCENE_CLOUD_H_

#include <cstddef>
#include <cstdint>

#include "cloud/point_cloud.h"

namespace objmem {

// A whole frame as a robot's camera sees it, before anything is cut out of
// it: every point the sensor reported, NaN where it saw nothing. An
// organized frame (height > 1) keeps its pixels row by row, width × height
// of them, so that neighbouring pixels are neighbouring points; an
// unorganized one has height 1 and width = size().
struct SceneCloud {
  PointCloud points;
  uint32_t width = 0;
  uint32_t height = 1;

  size_t size() const { return points.size(); }
  bool organized() const { return height > 1; }
};

}  // namespace objmem

#endif  // OBJMEM_CLOUD_SCENE_CLOUD_H_
