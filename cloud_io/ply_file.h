#ifndef OBJMEM_CLOUD_IO_PLY_FILE_H_
#define OBJMEM_CLOUD_IO_PLY_FILE_H_

#include <string_view>

#include "absl/status/statusor.h"
#include "cloud/scene_cloud.h"

namespace objmem {

// A PLY file's bytes read by objmem itself, without PCL: its vertex element
// (ascii, binary_little_endian or binary_big_endian), which must come first,
// as an unorganized cloud; later elements (faces, ...) are not read. The
// header is checked whole first: known lines only, one vertex element first
// with x, y and z of float or double, colour channels uchar and complete
// (red, green and blue), no list in it, each property once, and binary data
// as long as the fixed-size elements declare. Other vertex properties
// (normals, alpha, ...) are ignored. InvalidArgument naming `name` and the
// problem. A plain function of its arguments.
absl::StatusOr<SceneCloud> ReadPly(std::string_view bytes,
                                   std::string_view name);

}  // namespace objmem

#endif  // OBJMEM_CLOUD_IO_PLY_FILE_H_
