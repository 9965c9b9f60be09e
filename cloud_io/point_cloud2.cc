#include "cloud_io/point_cloud2.h"

#include <bit>
#include <cstring>
#include <type_traits>

#include "absl/strings/str_cat.h"

namespace objmem {
namespace {

// Bytes of one value of a datatype; 0 for an unknown one.
uint64_t DatatypeSize(uint32_t datatype) {
  switch (datatype) {
    case PointField::kInt8:
    case PointField::kUint8:
      return 1;
    case PointField::kInt16:
    case PointField::kUint16:
      return 2;
    case PointField::kInt32:
    case PointField::kUint32:
    case PointField::kFloat32:
      return 4;
    case PointField::kFloat64:
      return 8;
    default:
      return 0;
  }
}

template <typename T>
T Read(const char* bytes, bool swap) {
  using Bits = std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>;
  Bits bits;
  std::memcpy(&bits, bytes, sizeof(bits));
  if (swap) {
    if constexpr (sizeof(T) == 4) {
      bits = __builtin_bswap32(bits);
    } else {
      bits = __builtin_bswap64(bits);
    }
  }
  return std::bit_cast<T>(bits);
}

enum class Color { kNone, kPacked, kChannels };

struct Offsets {
  uint32_t axes[3];
  uint32_t packed;
  uint32_t channels[3];
};

template <typename Coordinate, bool kSwap, Color kColor>
void DecodeRows(const PointCloud2Layout& layout, std::string_view data,
                const Offsets& at, PointCloud& cloud) {
  // Locals, not loads through `layout` and `at`: the colour stores are
  // bytes, which may alias anything.
  const uint32_t width = layout.width, step = layout.point_step;
  const uint32_t x = at.axes[0], y = at.axes[1], z = at.axes[2];
  const uint32_t packed = at.packed, r = at.channels[0], g = at.channels[1],
                 b = at.channels[2];
  const auto coordinate = [](const char* bytes) {
    const Coordinate value = Read<Coordinate>(bytes, kSwap);
    if constexpr (std::is_same_v<Coordinate, float>) {
      return value;
    } else {
      return CoordinateFromDouble(value);
    }
  };
  float* xyz = cloud.xyz.data();
  uint8_t* rgb = cloud.rgb.data();
  for (uint64_t row = 0; row < layout.height; ++row) {
    const char* point = data.data() + row * layout.row_step;
    for (uint32_t column = 0; column < width; ++column, point += step) {
      xyz[0] = coordinate(point + x);
      xyz[1] = coordinate(point + y);
      xyz[2] = coordinate(point + z);
      xyz += 3;
      if constexpr (kColor == Color::kPacked) {
        const uint32_t value = Read<uint32_t>(point + packed, kSwap);
        rgb[0] = static_cast<uint8_t>(value >> 16);
        rgb[1] = static_cast<uint8_t>(value >> 8);
        rgb[2] = static_cast<uint8_t>(value);
        rgb += 3;
      } else if constexpr (kColor == Color::kChannels) {
        rgb[0] = static_cast<uint8_t>(point[r]);
        rgb[1] = static_cast<uint8_t>(point[g]);
        rgb[2] = static_cast<uint8_t>(point[b]);
        rgb += 3;
      }
    }
  }
}

const PointField* Find(const PointCloud2Layout& layout, std::string_view name) {
  for (const PointField& field : layout.fields) {
    if (field.name == name) return &field;
  }
  return nullptr;
}

}  // namespace

absl::StatusOr<PointCloud> DecodePointCloud2(const PointCloud2Layout& layout,
                                             std::string_view data,
                                             uint64_t max_points) {
  // 64-bit products of 32-bit values cannot overflow.
  const uint64_t points = uint64_t{layout.width} * layout.height;
  if (points > max_points) {
    return absl::ResourceExhaustedError(
        absl::StrCat("cloud.ros has ", points, " points (width ", layout.width,
                     " × height ", layout.height, "); at most ", max_points,
                     " are accepted (the server's max_points)"));
  }
  for (const PointField& field : layout.fields) {
    const uint64_t size = DatatypeSize(field.datatype);
    if (size == 0) {
      return absl::InvalidArgumentError(absl::StrCat(
          "cloud.ros field '", field.name, "' has datatype ", field.datatype,
          "; PointField's are 1 (INT8) to 8 (FLOAT64)"));
    }
    const uint64_t end = uint64_t{field.offset} + size * field.count;
    if (end > layout.point_step) {
      return absl::InvalidArgumentError(
          absl::StrCat("cloud.ros field '", field.name, "' ends at byte ", end,
                       " of a point, past point_step ", layout.point_step));
    }
  }
  if (uint64_t{layout.row_step} < uint64_t{layout.width} * layout.point_step) {
    return absl::InvalidArgumentError(absl::StrCat(
        "cloud.ros row_step is ", layout.row_step, "; a row of width ",
        layout.width, " × point_step ", layout.point_step, " needs ",
        uint64_t{layout.width} * layout.point_step));
  }
  const uint64_t needed = uint64_t{layout.row_step} * layout.height;
  if (data.size() < needed) {
    return absl::InvalidArgumentError(absl::StrCat(
        "cloud.ros data has ", data.size(), " bytes; row_step ",
        layout.row_step, " × height ", layout.height, " needs ", needed));
  }
  const PointField* axes[3] = {Find(layout, "x"), Find(layout, "y"),
                               Find(layout, "z")};
  for (int axis = 0; axis < 3; ++axis) {
    const PointField* field = axes[axis];
    const char* name = axis == 0 ? "x" : axis == 1 ? "y" : "z";
    if (field == nullptr) {
      return absl::InvalidArgumentError(absl::StrCat(
          "cloud.ros has no field '", name, "'; x, y and z are required"));
    }
    if (field->datatype != PointField::kFloat32 &&
        field->datatype != PointField::kFloat64) {
      return absl::InvalidArgumentError(absl::StrCat(
          "cloud.ros field '", name, "' has datatype ", field->datatype,
          "; x, y and z must be FLOAT32 (7) or FLOAT64 (8)"));
    }
  }
  if (axes[1]->datatype != axes[0]->datatype ||
      axes[2]->datatype != axes[0]->datatype) {
    return absl::InvalidArgumentError(
        "cloud.ros fields x, y and z must have one datatype");
  }
  const PointField* packed = Find(layout, "rgb");
  if (packed == nullptr) packed = Find(layout, "rgba");
  if (packed != nullptr && packed->datatype != PointField::kFloat32 &&
      packed->datatype != PointField::kUint32) {
    return absl::InvalidArgumentError(absl::StrCat(
        "cloud.ros field '", packed->name, "' has datatype ", packed->datatype,
        "; packed colour must be FLOAT32 (7) or UINT32 (6)"));
  }
  const PointField* channels[3] = {Find(layout, "r"), Find(layout, "g"),
                                   Find(layout, "b")};
  const bool separate = packed == nullptr && channels[0] != nullptr &&
                        channels[1] != nullptr && channels[2] != nullptr;
  if (separate) {
    for (const PointField* channel : channels) {
      if (channel->datatype != PointField::kUint8) {
        return absl::InvalidArgumentError(absl::StrCat(
            "cloud.ros field '", channel->name, "' has datatype ",
            channel->datatype, "; colour channels r, g, b must be UINT8 (2)"));
      }
    }
  }

  const bool swap =
      layout.is_bigendian != (std::endian::native == std::endian::big);
  const Color color = packed != nullptr ? Color::kPacked
                      : separate        ? Color::kChannels
                                        : Color::kNone;
  PointCloud cloud;
  cloud.xyz.resize(3 * points);
  if (color != Color::kNone) cloud.rgb.resize(3 * points);
  const Offsets offsets{
      {axes[0]->offset, axes[1]->offset, axes[2]->offset},
      packed != nullptr ? packed->offset : 0,
      {separate ? channels[0]->offset : 0, separate ? channels[1]->offset : 0,
       separate ? channels[2]->offset : 0}};
  // One loop per combination, so the per-point work has no branches.
  const bool float64 = axes[0]->datatype == PointField::kFloat64;
  const auto decode = [&]<typename Coordinate, bool kSwap>() {
    switch (color) {
      case Color::kNone:
        DecodeRows<Coordinate, kSwap, Color::kNone>(layout, data, offsets,
                                                    cloud);
        break;
      case Color::kPacked:
        DecodeRows<Coordinate, kSwap, Color::kPacked>(layout, data, offsets,
                                                      cloud);
        break;
      case Color::kChannels:
        DecodeRows<Coordinate, kSwap, Color::kChannels>(layout, data, offsets,
                                                        cloud);
        break;
    }
  };
  if (float64) {
    swap ? decode.template operator()<double, true>()
         : decode.template operator()<double, false>();
  } else {
    swap ? decode.template operator()<float, true>()
         : decode.template operator()<float, false>();
  }
  return cloud;
}

}  // namespace objmem
