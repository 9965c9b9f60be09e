#ifndef OBJMEM_PROTO_OBJMEM_CLOUD_PROTO_H_
#define OBJMEM_PROTO_OBJMEM_CLOUD_PROTO_H_

#include <string>

#include "cloud/point_cloud.h"
#include "objmem/v1/perceptual_memory.pb.h"

namespace objmem {

// The wire form of a cloud, unchecked (the server checks what it receives
// with its limits).
inline v1::PointCloud CloudToProto(const PointCloud& cloud) {
  v1::PointCloud proto;
  proto.mutable_xyz()->Assign(cloud.xyz.begin(), cloud.xyz.end());
  proto.set_rgb(std::string(cloud.rgb.begin(), cloud.rgb.end()));
  return proto;
}

}  // namespace objmem

#endif  // OBJMEM_PROTO_OBJMEM_CLOUD_PROTO_H_
