#ifndef OBJMEM_MEMORY_MEMORY_SEARCH_H_
#define OBJMEM_MEMORY_MEMORY_SEARCH_H_

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>

#include "memory/ball_index.h"
#include "memory/instance.h"
#include "memory/quantized_l1_index.h"
#include "memory/row_blocks.h"
#include "memory/search_parameters.h"
#include "memory/top_k_results.h"
#include "recognition/recognition_options.h"

namespace objmem {

// One view to find the nearest instances of.
struct SearchQuery {
  std::span<const float> shape;  // its descriptors
  std::span<const float> color;
  // Its shape and colour histogram in the byte indexes' form, where the
  // memory has them.
  QuantizedL1Index::Query codes;
  QuantizedL1Index::Query color_codes;
};

// The rows of a memory as a search reads them: their ids (the results'
// keys), their balls, their descriptors, and, for GOOD under Manhattan or
// Gower, the byte indexes that bound the shape's L1 and a histogram's. A
// term without an index is measured exactly for every member bounded, from
// its float rows.
struct SearchRows {
  size_t count = 0;  // rows [0, count)
  const ValueBlocks<InstanceId>* ids = nullptr;
  const BallIndex* balls = nullptr;               // null for a scan
  const QuantizedL1Index* shape_index = nullptr;  // may be null
  const QuantizedL1Index* color_index = nullptr;  // may be null
  const RowBlocks<float>* shapes = nullptr;       // of a term without an index
  const RowBlocks<float>* colors = nullptr;
  // Each row's values, to measure a row exactly; empty for rows that are
  // only bounded (the balls' centers). Called on the searching thread, by a
  // batch's threads at once, so it must be safe to call concurrently (the
  // memory's RowLocked rebuilds into a buffer of each thread's).
  BallIndex::RowSource values;
};

// Which rows a search may answer with (FAISS's IDSelector): true for an
// admitted row. Null admits every row.
using RowFilter = std::function<bool(uint32_t row)>;

// How a memory finds a query's nearest rows under the weighted distance
// D = (1 − w)·d_shape + w·d_colour, exactly: one interface (FAISS's
// Index::search), with a full scan and the balls' search as its two
// implementations. The memory picks one per search; the parameters
// (SearchParameters, as a RowFilter here) and the results (TopKResults,
// which owns the threshold) are the caller's.
//
// Thread-safe for concurrent searches over rows that are not being
// modified (the memory holds its reader lock); each runs on the calling
// thread.
class MemorySearch {
 public:
  // `rows` and `options` must outlive the search.
  MemorySearch(const SearchRows& rows, const RecognitionOptions& options)
      : rows_(rows), options_(options) {}
  virtual ~MemorySearch() = default;
  MemorySearch(const MemorySearch&) = delete;
  MemorySearch& operator=(const MemorySearch&) = delete;
  // Offers `results` every admitted row that can be among its k nearest,
  // measured exactly, and no row twice; counts what it read into `stats`
  // (one query).
  virtual void Search(const SearchQuery& query, const RowFilter& admits,
                      TopKResults& results, SearchStats& stats) const = 0;

 protected:
  const SearchRows& rows_;
  const RecognitionOptions& options_;
};

// Every admitted row measured: for a distance that is not a metric, and for
// a memory whose rows are not grouped (between BeginBulkInsert and
// EndBulkInsert).
class ScanSearch final : public MemorySearch {
 public:
  using MemorySearch::MemorySearch;
  void Search(const SearchQuery& query, const RowFilter& admits,
              TopKResults& results, SearchStats& stats) const override;
};

// The balls' search. Every admitted row whose lower bound does not exceed
// the threshold (the k-th smallest distance among the rows measured so far,
// TopKResults::threshold) is bounded, and a row is measured exactly when its
// upper bound is below that threshold, so the threshold is a distance, not
// a bound's margin above one. Each ball's bound (BallIndex::BoundOf) comes
// from bounds of D(query, center), taken from the centers' codes as a
// member's are (below), or from that D exactly where there are no codes.
// Balls are read lowest bound first; a ball whose bound exceeds the
// threshold is skipped whole, and of the others D(query, center) is
// measured, the bound taken again from it, and only the members within the
// threshold (BallIndex::Within) are bounded. A member's bounds come from the
// byte indexes where there are some (QuantizedL1Index: the shape's L1,
// scaled by 1 − w, or (1 − w)/dimension for Gower; a histogram's alike; any
// other colour term measured exactly), and are its exact D otherwise. Where
// the indexes keep coarse codes, a member is bounded in stages: both terms'
// coarse codes, then the shape's full codes, then the colour histogram's. A
// member that a stage puts beyond the threshold is not read further, and a
// member's lower bound is the highest of its stages'. The margins cover
// float rounding generously, so measuring only these rows exactly gives the
// exact answer. The rows bounded but not yet measured are then measured
// lowest bound first (then by row), until the next bound exceeds the k-th
// distance.
// `rows` must have its balls.
class BallSearch final : public MemorySearch {
 public:
  using MemorySearch::MemorySearch;
  void Search(const SearchQuery& query, const RowFilter& admits,
              TopKResults& results, SearchStats& stats) const override;
};

}  // namespace objmem

#endif  // OBJMEM_MEMORY_MEMORY_SEARCH_H_
