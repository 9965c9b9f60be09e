#ifndef OBJMEM_CLOUD_IO_PCD_FILE_H_
#define OBJMEM_CLOUD_IO_PCD_FILE_H_

#include <string_view>

#include "absl/status/statusor.h"
#include "cloud/scene_cloud.h"

namespace objmem {

// A PCD file's bytes (PCL's format, versions 0.6 and 0.7) read by objmem
// itself, without PCL: ascii, binary or binary_compressed (LZF) data, every
// point in the file's order, NaNs included, with the file's width and height.
// The header is checked whole before any point is read: every line up to
// DATA is a known keyword (or a comment), once; FIELDS, SIZE, TYPE and COUNT
// agree; types and sizes are PCD's; WIDTH × HEIGHT = POINTS; the data holds
// every point the header declares. x, y and z are required (F, 4 or 8
// bytes); colour comes from an `rgb` or `rgba` field of 4 bytes (packed
// 0x??RRGGBB, as PCL writes it); other fields are ignored. InvalidArgument
// naming `name` (a path, or what the bytes were received as) and the problem.
// A plain function of its arguments.
absl::StatusOr<SceneCloud> ReadPcd(std::string_view bytes,
                                   std::string_view name);

}  // namespace objmem

#endif  // OBJMEM_CLOUD_IO_PCD_FILE_H_
