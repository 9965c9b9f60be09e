#ifndef OBJMEM_STORAGE_INSTANCE_CODEC_H_
#define OBJMEM_STORAGE_INSTANCE_CODEC_H_

// How both stores keep an instance's parts as bytes: descriptors, clouds
// and lists of ids as arrays in host (little-endian) order.

#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "cloud/point_cloud.h"
#include "memory/instance.h"
#include "storage/memory_store.h"

namespace objmem::storage {

template <typename T>
std::span<const uint8_t> AsBytes(std::span<const T> values) {
  return {reinterpret_cast<const uint8_t*>(values.data()),
          values.size() * sizeof(T)};
}

// FailedPrecondition naming the column when the bytes are not whole values.
template <typename T>
absl::StatusOr<std::vector<T>> FromBytes(std::span<const uint8_t> bytes,
                                         std::string_view column) {
  if (bytes.size() % sizeof(T) != 0) {
    return absl::FailedPreconditionError(absl::StrCat(
        "column ", std::string(column), " has ", bytes.size(),
        " bytes, not a multiple of ", sizeof(T), " (corrupt database)"));
  }
  std::vector<T> values(bytes.size() / sizeof(T));
  if (!bytes.empty()) std::memcpy(values.data(), bytes.data(), bytes.size());
  return values;
}

inline std::span<const uint8_t> AsBytes(std::string_view text) {
  return {reinterpret_cast<const uint8_t*>(text.data()), text.size()};
}

// An instance's stored columns. FailedPrecondition (corrupt database) when
// the descriptors are not whole floats; whether their sizes fit the memory
// is the memory's check.
struct StoredInstance {
  InstanceId id = 0;
  std::string_view label;
  std::string_view robot_id;
  int64_t created_unix_micros = 0;
  int64_t event = 0;  // 0 teach, 1 correct
  std::span<const uint8_t> shape;
  std::span<const uint8_t> color;
};
absl::StatusOr<Instance> DecodeInstance(const StoredInstance& stored);

// A stored raw cloud: float32 xyz and uint8 rgb bytes. FailedPrecondition
// (corrupt database) when xyz is not whole floats.
absl::StatusOr<PointCloud> DecodeCloud(std::span<const uint8_t> xyz,
                                       std::span<const uint8_t> rgb);

// How both stores keep a learning event and a change's kind: 0 teach, 1
// correct; LoggedChange::Kind's values. FailedPrecondition (corrupt
// database) for any other code.
inline int64_t EventCode(LearningEvent event) {
  return event == LearningEvent::kCorrect ? 1 : 0;
}
absl::StatusOr<LearningEvent> EventFromCode(int64_t code);
absl::StatusOr<LoggedChange::Kind> ChangeKindFromCode(int64_t code);

}  // namespace objmem::storage

#endif  // OBJMEM_STORAGE_INSTANCE_CODEC_H_
