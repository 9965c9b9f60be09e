#include "memory/search_parameters.h"

#include "absl/strings/str_cat.h"

namespace objmem {

absl::Status ValidateTopK(int top_k) {
  if (top_k >= 1 && top_k <= kMaxNeighbours) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat(
      "top_k is ", top_k, "; it must be in [1, ", kMaxNeighbours, "]"));
}

}  // namespace objmem
