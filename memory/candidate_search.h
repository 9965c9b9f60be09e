#ifndef OBJMEM_MEMORY_CANDIDATE_SEARCH_H_
#define OBJMEM_MEMORY_CANDIDATE_SEARCH_H_

#include <cstdint>
#include <span>
#include <vector>

#include "memory/ball_index.h"
#include "memory/quantized_l1_index.h"
#include "memory/row_blocks.h"
#include "recognition/recognition_options.h"

namespace objmem {

// One view to find the nearest instances of.
struct CandidateQuery {
  std::span<const float> shape;  // its descriptors
  std::span<const float> color;
  // Its shape and colour histogram in the byte indexes' form, where the
  // memory has them.
  QuantizedL1Index::Query codes;
  QuantizedL1Index::Query color_codes;
  int top_k = 0;  // the caller's, checked by the memory (ValidateTopK)
};

// The rows of a memory as the search reads them: their balls, their
// descriptors, and, for GOOD under Manhattan or Gower, the byte indexes that
// bound the shape's L1 and a histogram's. A term without an index is
// measured exactly for every member bounded, from its float rows.
struct CandidateRows {
  const BallIndex* balls = nullptr;
  const QuantizedL1Index* shape_index = nullptr;  // may be null
  const QuantizedL1Index* color_index = nullptr;  // may be null
  const RowBlocks<float>* shapes = nullptr;       // of a term without an index
  const RowBlocks<float>* colors = nullptr;
  // Each row's values, to measure exactly the rows that set the threshold;
  // empty for rows that are only bounded (RowBounds of the centers). Called
  // on FindCandidates' thread, by a batch's threads at once, so it must be
  // safe to call concurrently (the memory's RowLocked rebuilds into a
  // buffer of each thread's).
  BallIndex::RowSource rows;
};

// A row that may be among a query's nearest, and a lower bound of its D.
struct Candidate {
  float lower;
  uint32_t row;
};

// The rows that can still be among the query's top_k under the weighted
// distance D = (1 − w)·d_shape + w·d_colour: every row whose lower bound
// does not exceed the threshold: the top_k-th smallest distance among the
// rows measured so far. A row is measured exactly (CandidateRows::rows)
// when its upper bound is below the threshold, so the threshold is a
// distance, not a bound's margin above one. Each ball's bound
// (BallIndex::BoundOf) comes from bounds of D(query, center), taken from the
// centers' codes as a member's are (below), or from that D exactly where
// there are no codes. Balls are read lowest bound first; a ball whose bound
// exceeds that threshold is skipped whole, and of the others D(query,
// center) is measured, the bound taken again from it, and only the members
// within the threshold (BallIndex::Within) are bounded. A member's bounds come
// from the byte indexes where there are some (QuantizedL1Index: the shape's L1,
// scaled by 1 − w, or (1 − w)/dimension for Gower; a histogram's alike; any
// other colour term measured exactly), and are its exact D otherwise. Where the
// indexes keep coarse codes, a member is bounded in stages: both terms' coarse
// codes, then the shape's full codes, then the colour histogram's. A member
// that a stage puts beyond the threshold is not read further, and a member's
// lower bound is the highest of its stages'. The margins cover float
// rounding generously, so measuring only these rows exactly gives the exact
// answer. They come out lowest bound first (then by row), into `candidates`, so
// that their exact distances can be measured in that order until the next bound
// exceeds the k-th distance. Returns how many rows were bounded.
//
// Runs on the calling thread (a batch's caller spreads its queries over
// threads). Thread-safe for concurrent calls on rows that are not being
// modified.
size_t FindCandidates(const CandidateRows& memory,
                      const RecognitionOptions& options,
                      const CandidateQuery& query,
                      std::vector<Candidate>& candidates);

}  // namespace objmem

#endif  // OBJMEM_MEMORY_CANDIDATE_SEARCH_H_
