#ifndef OBJMEM_MEMORY_CANDIDATE_SEARCH_H_
#define OBJMEM_MEMORY_CANDIDATE_SEARCH_H_

#include <cstdint>
#include <span>
#include <vector>

#include "memory/quantized_l1_index.h"
#include "recognition/recognition_options.h"

namespace objmem {

// One view to find the nearest instances of.
struct CandidateQuery {
  QuantizedL1Index::Query codes;
  std::span<const float> color;  // its colour descriptor
  // Its colour histogram in the colour index's form, when there is one.
  QuantizedL1Index::Query color_codes;
  int top_k = 1;
};

// The rows of a memory as the search reads them: the shape index, and the
// colour descriptors, exactly (`colors`, color_size values per row) and,
// for a histogram under Manhattan or Gower, in their own index.
struct CandidateRows {
  const QuantizedL1Index* shape = nullptr;
  const QuantizedL1Index* color_index = nullptr;  // may be null
  std::span<const float> colors;
  size_t color_size = 0;
};

// For each query, the rows that can still be among its top_k under the
// weighted distance D = (1 − w)·s·L1 + w·d_colour (s = 1, or 1/dimension for
// Gower) — every row whose lower bound does not exceed the top_k-th smallest
// upper bound. The shape index bounds the shape's L1 (see
// QuantizedL1Index); the colour term is bounded by the colour index where
// there is one (a histogram's L1, scaled alike) and computed exactly
// otherwise; the margins cover float rounding generously, so measuring only
// these rows exactly gives the exact answer. Rows come out in ascending
// order, into rows[q].
//
// The memory is read once for the whole batch, in chunks spread over the
// shared WorkerPool's threads. Colours are not read when w = 0.
// Thread-safe for concurrent calls on indexes that are not being modified.
void FindCandidates(const CandidateRows& memory,
                    const RecognitionOptions& options,
                    std::span<const CandidateQuery> queries,
                    std::vector<std::vector<uint32_t>>& rows);

}  // namespace objmem

#endif  // OBJMEM_MEMORY_CANDIDATE_SEARCH_H_
