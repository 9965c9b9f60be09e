// libFuzzer over the CLI's cloud loader: arbitrary bytes as a .pcd or .ply
// file (the first byte picks which) → LoadPointCloudFile. A clean error or a
// cloud; never a crash, a hang or a read out of bounds.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include "cloud_io/cloud_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  static const std::string stem =
      "/dev/shm/objmem-fuzz-" + std::to_string(getpid());
  const std::string path = stem + ((data[0] & 1) ? ".ply" : ".pcd");
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data + 1),
              static_cast<std::streamsize>(size - 1));
  }
  (void)objmem::LoadPointCloudFile(path);
  unlink(path.c_str());
  return 0;
}
