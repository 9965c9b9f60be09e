#ifndef OBJMEM_CLOUD_POINT_CLOUD_H_
#define OBJMEM_CLOUD_POINT_CLOUD_H_

// The cloud room: the plain point cloud every other room passes around. It
// depends on nothing (the standard library only), so the client library can
// carry clouds without PCL.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace objmem {

// A segmented object view as the service receives it: contiguous x y z
// triples in metres and, optionally, r g b triples (one per point). The
// layout matches the wire format so no per-point conversion is needed.
struct PointCloud {
  std::vector<float> xyz;    // 3 values per point
  std::vector<uint8_t> rgb;  // empty, or 3 values per point

  size_t size() const { return xyz.size() / 3; }
  bool has_color() const { return !rgb.empty(); }
};

// A coordinate received as a double (JSON, a FLOAT64 PointCloud2) as the
// float a cloud keeps: beyond float's range it is infinite, so the point is
// dropped as any non-finite one (PrepareCloud), never undefined behaviour.
inline float CoordinateFromDouble(double value) {
  constexpr float kMax = std::numeric_limits<float>::max();
  constexpr float kInfinity = std::numeric_limits<float>::infinity();
  if (value > kMax) return kInfinity;
  if (value < -kMax) return -kInfinity;
  return static_cast<float>(value);
}

}  // namespace objmem

#endif  // OBJMEM_CLOUD_POINT_CLOUD_H_
