#ifndef OBJMEM_MEMORY_QUANTIZED_L1_INDEX_H_
#define OBJMEM_MEMORY_QUANTIZED_L1_INDEX_H_

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "memory/row_blocks.h"

namespace objmem {

// A compact copy of a memory's histograms for exact L1 search: each value is
// quantized to one byte (step s, clamped at 255·s), and each row keeps its
// exact quantization error E = Σ|p − s·code|. For a query q with error E_q,
// the triangle inequality bounds the true distance by the byte-wise sum of
// absolute differences:
//   |L1(q, p) − s·SAD(code_q, code_p)| ≤ E_q + E_p,
// so a scan of one byte per value (a quarter of the float data; the
// bandwidth that bounds a large memory) finds every row that can be among
// the nearest, and only those are measured exactly. The answers are the
// exact float scan's. Values must be >= 0 (histograms).
//
// The scan uses AVX2 when the CPU has it and SSE2 (the x86-64 baseline)
// otherwise; OBJMEM_SIMD=sse2 or =portable in the environment pins a lower
// level (the tests run every level).
//
// Not thread-safe on its own: the owning memory's lock guards it.
class QuantizedL1Index {
 public:
  // One byte is this much of a GOOD value: values up to 0.249 quantize
  // without clamping.
  static constexpr float kGoodStep = 1.0f / 1024;
  // ... and of a colour histogram's value, which can reach 1.
  static constexpr float kColorHistogramStep = 1.0f / 255;

  QuantizedL1Index(size_t dimension, float step);

  size_t dimension() const { return dimension_; }
  float step() const { return step_; }
  // RAM held by the codes and errors.
  size_t bytes() const { return codes_.bytes() + errors_.bytes(); }
  size_t size() const { return errors_.size(); }

  // `rows` new last rows, each unset until Set quantizes its values there.
  // The Set calls for them may run on several threads at once, while
  // nothing else touches the index.
  void Grow(size_t rows);
  void Set(size_t row, std::span<const float> values);
  // Moves the last row into `row` (as the memory does with its rows).
  void RemoveRow(size_t row);

  // The query in the index's form.
  struct Query {
    std::vector<uint8_t> codes;  // padded to the row stride
    float error = 0;
  };
  Query Quantize(std::span<const float> values) const;

  // SAD(query, row) = Σ|query code − row code| for every row of `rows`
  // (any order, each < size()) and every query, into
  // sad[q·rows.size() + i] for rows[i]; step()·SAD approximates L1 within
  // query.error + error(row). Each row is read once for all the queries, so
  // a batch costs one pass over the data.
  void SumsOfAbsoluteDifferences(std::span<const Query* const> queries,
                                 std::span<const uint32_t> rows,
                                 uint32_t* sad) const;

  // The exact quantization error Σ|value − step()·code| of row `row`.
  float error(size_t row) const { return errors_[row]; }

 private:
  size_t dimension_;
  float step_;
  // Each row's codes, its stride the dimension rounded up to 32 bytes
  // (zero-padded).
  RowBlocks<uint8_t> codes_;
  ValueBlocks<float> errors_;
};

}  // namespace objmem

#endif  // OBJMEM_MEMORY_QUANTIZED_L1_INDEX_H_
