#ifndef OBJMEM_CLOUD_IO_PCD_HEADER_H_
#define OBJMEM_CLOUD_IO_PCD_HEADER_H_

#include <cstdint>
#include <ios>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace objmem {

// PCL's PCD reader trusts its header and crashes on some malformed files, so
// the header is checked first: every line up to DATA is a known keyword (or a
// comment), FIELDS/SIZE/TYPE/COUNT agree, types and sizes are PCD's,
// WIDTH·HEIGHT = POINTS, and binary data is as long as the header declares.
struct PcdLayout {
  std::string mode;  // ascii, binary or binary_compressed
  std::vector<std::string> names, types;
  std::vector<uint64_t> sizes, counts;
  uint64_t width = 0, height = 1, point_bytes = 0;
  std::streamoff data_offset = 0;  // binary: where the points start
};

// The layout of a PCD file, from its header; InvalidArgument naming the path
// and the problem for a header PCL's reader must not see.
absl::StatusOr<PcdLayout> CheckPcdHeader(const std::string& path);

}  // namespace objmem

#endif  // OBJMEM_CLOUD_IO_PCD_HEADER_H_
