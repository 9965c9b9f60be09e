#ifndef OBJMEM_CLOUD_IO_BINARY_PCD_READER_H_
#define OBJMEM_CLOUD_IO_BINARY_PCD_READER_H_

#include <string>

#include "cloud_io/pcd_header.h"

namespace pcl {
struct PCLPointCloud2;
}  // namespace pcl

namespace objmem {

// The points of a binary PCD whose header CheckPcdHeader accepted, as the
// blob PCL's reader would have made (0 on success, as PCL returns).
// Read by objmem, not PCL: PCL's reader crashes on some well-formed
// headers with arbitrary point bytes (found by cloud_file_fuzzer).
int ReadBinaryPcd(const std::string& path, const PcdLayout& layout,
                  pcl::PCLPointCloud2& blob);

}  // namespace objmem

#endif  // OBJMEM_CLOUD_IO_BINARY_PCD_READER_H_
