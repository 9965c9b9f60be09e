#ifndef OBJMEM_CLOUD_IO_HEADER_LINE_H_
#define OBJMEM_CLOUD_IO_HEADER_LINE_H_

#include <algorithm>
#include <string>

namespace objmem {

// Header lines are printable ASCII (and tabs): PCL's parsers and objmem's
// checks would otherwise split them differently.
inline bool IsPrintableLine(const std::string& line) {
  return std::all_of(line.begin(), line.end(), [](char c) {
    return c == '\t' || (c >= 0x20 && c < 0x7f);
  });
}

}  // namespace objmem

#endif  // OBJMEM_CLOUD_IO_HEADER_LINE_H_
