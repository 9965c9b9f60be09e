#include "cloud_io/lzf.h"

#include <cstdint>

namespace objmem {

std::optional<std::string> DecompressLzf(std::string_view compressed,
                                         size_t size) {
  std::string out(size, '\0');
  size_t in = 0, at = 0;
  while (in < compressed.size()) {
    const unsigned control = static_cast<uint8_t>(compressed[in++]);
    if (control < 32) {
      const size_t run = control + 1;
      if (run > compressed.size() - in || run > size - at) return std::nullopt;
      out.replace(at, run, compressed.substr(in, run));
      in += run;
      at += run;
      continue;
    }
    size_t length = control >> 5;
    if (length == 7) {
      if (in >= compressed.size()) return std::nullopt;
      length += static_cast<uint8_t>(compressed[in++]);
    }
    length += 2;
    if (in >= compressed.size()) return std::nullopt;
    const size_t distance = (size_t{control & 0x1f} << 8) +
                            static_cast<uint8_t>(compressed[in++]) + 1;
    if (distance > at || length > size - at) return std::nullopt;
    // Byte by byte: a reference may overlap what it writes.
    for (size_t i = 0; i < length; ++i, ++at) out[at] = out[at - distance];
  }
  if (at != size) return std::nullopt;
  return out;
}

}  // namespace objmem
