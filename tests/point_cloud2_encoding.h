#ifndef OBJMEM_TESTS_POINT_CLOUD2_ENCODING_H_
#define OBJMEM_TESTS_POINT_CLOUD2_ENCODING_H_

#include <string>
#include <utility>

#include "cloud/point_cloud.h"
#include "cloud_io/point_cloud2.h"

namespace objmem::testing {

// How a ROS driver might lay a cloud out as a PointCloud2.
struct Encoding {
  bool float64 = false;
  bool big_endian = false;
  enum class Color {
    kNone,
    kPackedFloat,
    kPackedUint,
    kChannels
  } color = Color::kPackedFloat;
  uint32_t height = 1;       // rows; the cloud's size must divide by it
  uint32_t row_padding = 0;  // bytes after each row
};

// `cloud` as a ROS driver would send it: PCL's PointXYZRGB layout (x y z,
// intensity, rgb, ring) or its FLOAT64 cousin, with the extra fields a
// driver adds, which must be ignored.
std::pair<PointCloud2Layout, std::string> Encode(const PointCloud& cloud,
                                                 const Encoding& encoding);

}  // namespace objmem::testing

#endif  // OBJMEM_TESTS_POINT_CLOUD2_ENCODING_H_
