#include "storage/memory_store.h"

#include "absl/strings/str_cat.h"

namespace objmem::storage {

absl::StatusOr<InstanceRecord> MemoryStore::Record(InstanceId id) {
  InstanceFilter filter;
  filter.id = id;
  absl::StatusOr<std::vector<InstanceRecord>> records = List(filter, 0, 1);
  if (!records.ok()) return records.status();
  if (records->empty()) {
    return absl::NotFoundError(
        absl::StrCat("instance ", id, " does not exist"));
  }
  return std::move(records->front());
}

}  // namespace objmem::storage
