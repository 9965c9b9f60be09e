#ifndef OBJMEM_CLOUD_IO_PLY_HEADER_H_
#define OBJMEM_CLOUD_IO_PLY_HEADER_H_

#include <string>

#include "absl/status/status.h"

namespace objmem {

// PCL's PLY reader asserts (aborting the process) on some headers, e.g.
// colour without all of red, green and blue, so the header is checked
// first: known lines only, one vertex element first with float x, y, z,
// colour channels uchar and complete, no list in it, each property once,
// and binary data as long as the fixed-size elements declare.
// InvalidArgument naming the path and the problem.
absl::Status CheckPlyHeader(const std::string& path);

}  // namespace objmem

#endif  // OBJMEM_CLOUD_IO_PLY_HEADER_H_
