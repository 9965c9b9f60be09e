#include "cloud_io/binary_pcd_reader.h"

#include <pcl/PCLPointCloud2.h>

#include <fstream>

namespace objmem {

int ReadBinaryPcd(const std::string& path, const PcdLayout& layout,
                  pcl::PCLPointCloud2& blob) {
  uint32_t offset = 0;
  for (size_t i = 0; i < layout.names.size(); ++i) {
    pcl::PCLPointField field;
    field.name = layout.names[i];
    field.offset = offset;
    field.count = static_cast<uint32_t>(layout.counts[i]);
    const uint64_t size = layout.sizes[i];
    const std::string& type = layout.types[i];
    using F = pcl::PCLPointField;
    field.datatype = type == "F"   ? (size == 4 ? F::FLOAT32 : F::FLOAT64)
                     : type == "I" ? (size == 1   ? F::INT8
                                      : size == 2 ? F::INT16
                                      : size == 4 ? F::INT32
                                                  : F::INT64)
                                   : (size == 1   ? F::UINT8
                                      : size == 2 ? F::UINT16
                                      : size == 4 ? F::UINT32
                                                  : F::UINT64);
    offset += static_cast<uint32_t>(size * layout.counts[i]);
    blob.fields.push_back(field);
  }
  blob.width = static_cast<uint32_t>(layout.width);
  blob.height = static_cast<uint32_t>(layout.height);
  blob.point_step = static_cast<uint32_t>(layout.point_bytes);
  blob.row_step = blob.point_step * blob.width;
  blob.is_bigendian = false;
  blob.data.resize(layout.point_bytes * layout.width * layout.height);
  std::ifstream in(path, std::ios::binary);
  in.seekg(layout.data_offset);
  in.read(reinterpret_cast<char*>(blob.data.data()),
          static_cast<std::streamsize>(blob.data.size()));
  return in ? 0 : -1;
}

}  // namespace objmem
