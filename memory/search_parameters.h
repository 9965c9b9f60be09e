#ifndef OBJMEM_MEMORY_SEARCH_PARAMETERS_H_
#define OBJMEM_MEMORY_SEARCH_PARAMETERS_H_

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"

namespace objmem {

// How many neighbours a recognition answers: kDefaultNeighbours unless a
// caller asks for more, at most kMaxNeighbours. Every door (gRPC, HTTP, the
// CLI) takes the range from here, and ValidateTopK is its one check.
inline constexpr int kDefaultNeighbours = 1;
inline constexpr int kMaxNeighbours = 100;
// InvalidArgument "top_k is N; it must be in [1, 100]" outside the range.
absl::Status ValidateTopK(int top_k);

// Which stored instances one search may answer with, beside its view and
// top_k (as FAISS's SearchParameters and IDSelector sit beside a query and
// its k): the nearest among those admitted, exactly. Each list is a filter;
// an empty list admits every instance, and an instance must pass both. A
// name the memory does not know admits nothing.
struct SearchParameters {
  // Instances of these categories only.
  std::vector<std::string> categories;
  // Instances these robots taught or corrected only (their provenance).
  std::vector<std::string> robots;

  bool filters() const { return !categories.empty() || !robots.empty(); }
};

// What searches cost, kept beside their results (as FAISS's IndexIVFStats),
// summed over the searches a caller asked it for.
struct SearchStats {
  uint64_t queries = 0;
  // Stored instances bounded; the others were ruled out by their ball's
  // bound, or not admitted.
  uint64_t rows_bounded = 0;
  // Of those, the ones measured exactly (each one's exact values read, and
  // rebuilt where the index keeps them as counts).
  uint64_t rows_measured = 0;

  SearchStats& operator+=(const SearchStats& other) {
    queries += other.queries;
    rows_bounded += other.rows_bounded;
    rows_measured += other.rows_measured;
    return *this;
  }
};

}  // namespace objmem

#endif  // OBJMEM_MEMORY_SEARCH_PARAMETERS_H_
