#ifndef OBJMEM_CLOUD_IO_POINT_CLOUD2_H_
#define OBJMEM_CLOUD_IO_POINT_CLOUD2_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "cloud/point_cloud.h"

namespace objmem {

// ROS's sensor_msgs/PointCloud2 layout (the same in ROS 1 and ROS 2), field
// for field, so a robot forwards a message's bytes as they are.
struct PointField {
  // sensor_msgs/PointField's datatype codes.
  enum Datatype : uint32_t {
    kInt8 = 1,
    kUint8 = 2,
    kInt16 = 3,
    kUint16 = 4,
    kInt32 = 5,
    kUint32 = 6,
    kFloat32 = 7,
    kFloat64 = 8,
  };
  std::string name;
  uint32_t offset = 0;
  uint32_t datatype = 0;
  uint32_t count = 1;
};

struct PointCloud2Layout {
  uint32_t height = 1;  // > 1: an organized cloud, rows of `width` points
  uint32_t width = 0;
  std::vector<PointField> fields;
  bool is_bigendian = false;
  uint32_t point_step = 0;  // bytes per point
  uint32_t row_step = 0;    // bytes per row
};

// The points of `data` laid out as `layout` says: x y z as FLOAT32 or
// FLOAT64; colour from `rgb` or `rgba` (packed 0x00RRGGBB in a FLOAT32 or
// UINT32, as PCL and ROS drivers write it) or from UINT8 fields r, g and b;
// other fields ignored; every point of an organized cloud, NaNs included
// (PrepareCloud drops them); either byte order. ResourceExhausted beyond
// `max_points`; InvalidArgument naming the field for a bad layout: no x, y
// or z, a field past point_step, an unknown datatype, a row shorter than
// its points, data shorter than row_step × height.
absl::StatusOr<PointCloud> DecodePointCloud2(const PointCloud2Layout& layout,
                                             std::string_view data,
                                             uint64_t max_points);

}  // namespace objmem

#endif  // OBJMEM_CLOUD_IO_POINT_CLOUD2_H_
