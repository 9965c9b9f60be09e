#ifndef OBJMEM_MEMORY_CANDIDATE_SEARCH_H_
#define OBJMEM_MEMORY_CANDIDATE_SEARCH_H_

#include <cstdint>
#include <span>
#include <vector>

#include "memory/quantized_l1_index.h"
#include "recognition/color_constancy.h"
#include "recognition/recognition_options.h"

namespace objmem {

// One view to find the nearest instances of.
struct CandidateQuery {
  QuantizedL1Index::Query codes;
  Color color{};
  int top_k = 1;
};

// For each query, the rows that can still be among its top_k under the
// weighted distance D = (1 − w)·s·L1 + w·d_colour (s = 1, or 1/dimension for
// Gower) — every row whose lower bound does not exceed the top_k-th smallest
// upper bound. The index bounds L1 (see QuantizedL1Index), the colour term
// is computed exactly, and the margins cover float rounding generously, so
// measuring only these rows exactly gives the exact answer. Rows come out in
// ascending order, into rows[q].
//
// The memory is read once for the whole batch, in chunks spread over the
// shared WorkerPool's threads. `colors` holds one colour per index row (any
// value when w = 0). Thread-safe for concurrent calls on an index that is
// not being modified.
void FindCandidates(const QuantizedL1Index& index,
                    std::span<const Color> colors,
                    const RecognitionOptions& options,
                    std::span<const CandidateQuery> queries,
                    std::vector<std::vector<uint32_t>>& rows);

}  // namespace objmem

#endif  // OBJMEM_MEMORY_CANDIDATE_SEARCH_H_
