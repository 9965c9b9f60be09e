#include "tests/point_cloud2_encoding.h"

#include <algorithm>
#include <cstring>

namespace objmem::testing {
namespace {

template <typename T>
void Put(std::string& data, size_t at, T value, bool big_endian) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  if (big_endian) std::reverse(bytes, bytes + sizeof(T));
  std::memcpy(data.data() + at, bytes, sizeof(T));
}

}  // namespace

std::pair<PointCloud2Layout, std::string> Encode(const PointCloud& cloud,
                                                 const Encoding& e) {
  PointCloud2Layout layout;
  const uint32_t size = e.float64 ? 8 : 4;
  const uint32_t datatype =
      e.float64 ? PointField::kFloat64 : PointField::kFloat32;
  layout.fields = {{"x", 0, datatype, 1},
                   {"y", size, datatype, 1},
                   {"z", 2 * size, datatype, 1},
                   {"intensity", 3 * size, PointField::kFloat32, 1}};
  const uint32_t color_at = 3 * size + 4;
  switch (e.color) {
    case Encoding::Color::kNone:
      break;
    case Encoding::Color::kPackedFloat:
      layout.fields.push_back({"rgb", color_at, PointField::kFloat32, 1});
      break;
    case Encoding::Color::kPackedUint:
      layout.fields.push_back({"rgba", color_at, PointField::kUint32, 1});
      break;
    case Encoding::Color::kChannels:
      layout.fields.push_back({"b", color_at, PointField::kUint8, 1});
      layout.fields.push_back({"g", color_at + 1, PointField::kUint8, 1});
      layout.fields.push_back({"r", color_at + 2, PointField::kUint8, 1});
      break;
  }
  layout.fields.push_back({"ring", color_at + 4, PointField::kUint16, 1});
  layout.point_step = color_at + 8;
  layout.height = e.height;
  layout.width = static_cast<uint32_t>(cloud.size() / e.height);
  layout.row_step = layout.width * layout.point_step + e.row_padding;
  layout.is_bigendian = e.big_endian;
  std::string data(size_t{layout.row_step} * layout.height, '\x7f');
  for (size_t i = 0; i < layout.width * layout.height; ++i) {
    const size_t at = (i / layout.width) * layout.row_step +
                      (i % layout.width) * layout.point_step;
    for (int k = 0; k < 3; ++k) {
      if (e.float64) {
        Put<double>(data, at + k * size, cloud.xyz[3 * i + k], e.big_endian);
      } else {
        Put<float>(data, at + k * size, cloud.xyz[3 * i + k], e.big_endian);
      }
    }
    if (cloud.rgb.empty()) continue;
    const uint32_t packed = (uint32_t{cloud.rgb[3 * i]} << 16) |
                            (uint32_t{cloud.rgb[3 * i + 1]} << 8) |
                            cloud.rgb[3 * i + 2] | 0xff000000u;
    if (e.color == Encoding::Color::kChannels) {
      data[at + color_at] = static_cast<char>(cloud.rgb[3 * i + 2]);
      data[at + color_at + 1] = static_cast<char>(cloud.rgb[3 * i + 1]);
      data[at + color_at + 2] = static_cast<char>(cloud.rgb[3 * i]);
    } else if (e.color != Encoding::Color::kNone) {
      Put<uint32_t>(data, at + color_at, packed, e.big_endian);
    }
  }
  return {layout, data};
}

}  // namespace objmem::testing
