#ifndef OBJMEM_CLOUD_IO_LZF_H_
#define OBJMEM_CLOUD_IO_LZF_H_

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace objmem {

// LZF-compressed bytes (liblzf's format, which PCD's binary_compressed data
// uses) expanded to exactly `size` bytes. Each control byte starts either a
// run of 1..32 literal bytes (values 0..31) or a back-reference of 3..264
// bytes to at most 8 KiB before (the top three bits the length, the rest and
// the next byte the distance). nullopt when the input does not expand to
// exactly `size` bytes: a truncated run, a reference before the start, or
// output beyond `size`. Reads nothing outside `compressed`.
std::optional<std::string> DecompressLzf(std::string_view compressed,
                                         size_t size);

}  // namespace objmem

#endif  // OBJMEM_CLOUD_IO_LZF_H_
