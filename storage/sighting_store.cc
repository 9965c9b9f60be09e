#include "storage/sighting_store.h"

#include <cstring>

#include "absl/strings/str_cat.h"

namespace objmem::storage {
namespace {

// The numbers' order in the state column; `S` is Sighting or const
// Sighting (encoding reads them, decoding writes them).
template <typename S, typename Visit>
void VisitState(S& sighting, Visit&& visit) {
  visit(sighting.confidence);
  visit(sighting.first_stamp);
  visit(sighting.last_stamp);
  for (auto* values : {&sighting.position, &sighting.box_min, &sighting.box_max,
                       &sighting.box_center, &sighting.box_extents}) {
    for (auto& value : *values) visit(value);
  }
  for (auto& value : sighting.box_orientation) visit(value);
}

}  // namespace

absl::Status SightingStore::Record(std::span<const Sighting> sightings) {
  if (sightings.empty()) return absl::OkStatus();
  std::lock_guard<std::mutex> lock(mutex_);
  return Upsert(sightings);
}

absl::StatusOr<std::vector<Sighting>> SightingStore::Find(
    const SightingQuery& query) {
  std::lock_guard<std::mutex> lock(mutex_);
  return Select(query);
}

absl::StatusOr<int64_t> SightingStore::RemoveSeenBefore(
    int64_t cutoff_unix_micros, int limit) {
  std::lock_guard<std::mutex> lock(mutex_);
  return DeleteBefore(cutoff_unix_micros, limit);
}

std::vector<uint8_t> SightingStore::EncodeState(const Sighting& sighting) {
  std::vector<uint8_t> bytes;
  bytes.reserve(kStateValues * sizeof(double));
  VisitState(sighting, [&bytes](double value) {
    uint8_t raw[sizeof(double)];
    std::memcpy(raw, &value, sizeof(double));
    bytes.insert(bytes.end(), raw, raw + sizeof(double));
  });
  return bytes;
}

absl::Status SightingStore::DecodeState(std::span<const uint8_t> bytes,
                                        Sighting& sighting) {
  if (bytes.size() != kStateValues * sizeof(double)) {
    return absl::FailedPreconditionError(
        absl::StrCat("column state has ", bytes.size(), " bytes, not ",
                     kStateValues * sizeof(double), " (corrupt database)"));
  }
  size_t offset = 0;
  VisitState(sighting, [&](double& value) {
    std::memcpy(&value, bytes.data() + offset, sizeof(double));
    offset += sizeof(double);
  });
  return absl::OkStatus();
}

}  // namespace objmem::storage
