#ifndef OBJMEM_MEMORY_QUANTIZED_L1_INDEX_H_
#define OBJMEM_MEMORY_QUANTIZED_L1_INDEX_H_

#include <cstddef>
#include <cstdint>
#include <mutex>
#include <span>
#include <string_view>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/status/status.h"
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
// The index also keeps each row's values exactly, in RAM, so that the
// memory needs no other copy of them. GOOD's and a colour histogram's values
// are counts over a total: `segments` equal parts (GOOD's three
// projections; a colour histogram is one), each value h = (float)k /
// (float)T for a count k and its part's total T. A row keeps each part's T
// and, per value, the difference between k and the count its code predicts
// (round(code·step·T)) in 4 bits; the few differences outside [−8, 7] (a
// part of more than about 14 / step points) are kept beside the row as
// outliers. That is about half a byte a value where the float took four.
// Values rebuilds each float from them; Set keeps a row so only when that
// rebuilds the given floats bit for bit, and otherwise keeps the floats
// (values that are not such counts).
//
// With pooling, a row also keeps coarse codes: the sums of each `pool`
// consecutive values, quantized with the same step, and their exact error.
// An L1 of such sums is at most the L1 of the values (per group,
// |Σ(q − p)| ≤ Σ|q − p|), so a scan of a fraction of the bytes rules out
// most rows before their full codes are read
// (CoarseSumsOfAbsoluteDifferences).
//
// The scan uses AVX2 when the CPU has it and SSE2 (the x86-64 baseline)
// otherwise; OBJMEM_SIMD=sse2 or =portable in the environment pins a lower
// level (the tests run every level, and check which one ran).
//
// Not thread-safe on its own: the owning memory's lock guards it.
class QuantizedL1Index {
 public:
  // The kernel the scans use: "avx2", "sse2" or "portable", chosen once per
  // process from the CPU and OBJMEM_SIMD.
  static std::string_view KernelName();
  // InvalidArgument naming OBJMEM_SIMD and its values when it is set to
  // anything but avx2, sse2 or portable (PerceptualMemory::Create refuses
  // it, rather than scan with another kernel than the one asked for).
  static absl::Status CheckSimdEnvironment();

  // One byte is this much of a GOOD value: values up to 0.249 quantize
  // without clamping.
  static constexpr float kGoodStep = 1.0f / 1024;
  // ... and of a colour histogram's value, which can reach 1.
  static constexpr float kColorHistogramStep = 1.0f / 255;

  // Consecutive values a coarse code sums, for GOOD and for a colour
  // histogram: a group of 8 keeps most of the pruning of a group of 4 at
  // half the bytes (BENCHMARKS, issue 25).
  static constexpr size_t kShapePool = 8;
  static constexpr size_t kHistogramPool = 8;

  // `segments` must divide `dimension`; `pool` 0 keeps no coarse codes.
  QuantizedL1Index(size_t dimension, float step, size_t segments = 1,
                   size_t pool = 0);

  size_t dimension() const { return dimension_; }
  float step() const { return step_; }
  size_t segments() const { return segments_; }
  // RAM held by the codes, errors and exact values.
  size_t bytes() const;
  size_t size() const { return errors_.size(); }

  // `rows` new last rows, each unset until Set quantizes its values there.
  // The Set calls for them may run on several threads at once, while
  // nothing else touches the index.
  void Grow(size_t rows);
  void Set(size_t row, std::span<const float> values);
  // Row `row`'s values, bit for bit as Set was given them, into
  // out[0, dimension()). Several threads may read rows at once, while no
  // Set, Grow or RemoveRow runs.
  void Values(size_t row, float* out) const;
  // Moves the last row into `row` (as the memory does with its rows).
  void RemoveRow(size_t row);
  // Puts row order[i] at row i, for each i: `order` is a permutation of
  // [0, size()), and `inverse` its inverse (row r goes to inverse[r]).
  void Permute(std::span<const uint32_t> order,
               std::span<const uint32_t> inverse);
  // Rows a and b trade places.
  void SwapRows(size_t a, size_t b);

  // The query in the index's form.
  struct Query {
    std::vector<uint8_t> codes;  // padded to the row stride
    float error = 0;
    std::vector<uint8_t> coarse_codes;  // padded alike; empty without pooling
    float coarse_error = 0;
  };
  Query Quantize(std::span<const float> values) const;
  // Row `row`'s codes and error as a query (to compare rows by their codes).
  Query RowQuery(size_t row) const;

  // SAD(query, row) = Σ|query code − row code| for every row of `rows`
  // (any order, each < size()) and every query, into
  // sad[q·rows.size() + i] for rows[i]; step()·SAD approximates L1 within
  // query.error + error(row). Each row is read once for all the queries
  // given; the memory's searches give one (each query reads the rows its
  // own bounds leave, so queries share no reads).
  void SumsOfAbsoluteDifferences(std::span<const Query* const> queries,
                                 std::span<const uint32_t> rows,
                                 uint32_t* sad) const;

  // The same sums over the coarse codes, for one query: step()·SAD bounds
  // the L1 of the values from below within query.coarse_error +
  // coarse_error(row). Only with pooling.
  void CoarseSumsOfAbsoluteDifferences(const Query& query,
                                       std::span<const uint32_t> rows,
                                       uint32_t* sad) const;
  bool pooled() const { return pool_ > 0; }

  // The exact quantization error Σ|value − step()·code| of row `row`.
  float error(size_t row) const { return errors_[row]; }
  // The coarse codes' error, Σ|sum − step()·code| over the sums (taken in
  // double, and rounded up): it covers their rounding as well.
  float coarse_error(size_t row) const { return coarse_errors_[row]; }

  // How a row keeps its exact values (Set chooses).
  enum class Form : uint8_t {
    kNibbles,  // totals, and a 4-bit count difference per value
    kPatched,  // the same, with outliers (in wide_)
    kFloats,   // the floats themselves (in wide_)
  };
  Form form(size_t row) const { return forms_[row]; }

 private:
  // Keeps row `row`'s exact values; its codes are set.
  void SetExact(size_t row, std::span<const float> values);
  // Rebuilds a kNibbles or kPatched row from its codes, totals, 4-bit
  // differences and `outliers` (kPatched's wide_ bytes).
  void Decode(size_t row, std::span<const uint8_t> outliers, float* out) const;

  // Row codes' sums of absolute differences to each query, over `codes`;
  // the rows' `errors` are fetched into the cache meanwhile.
  void Sums(const RowBlocks<uint8_t>& codes, const ValueBlocks<float>& errors,
            std::span<const uint8_t* const> queries,
            std::span<const uint32_t> rows, uint32_t* sad) const;
  // The coarse codes of `values` into out[0, coarse stride); their error.
  float EncodeCoarse(std::span<const float> values, uint8_t* out) const;

  size_t dimension_;
  float step_;
  size_t segments_;
  size_t pool_;
  // Each row's codes, its stride the dimension rounded up to 32 bytes
  // (zero-padded).
  RowBlocks<uint8_t> codes_;
  ValueBlocks<float> errors_;
  RowBlocks<uint8_t> coarse_codes_;  // width 0 without pooling
  ValueBlocks<float> coarse_errors_;
  // Each row's form, its parts' totals, and its count differences: value
  // i's in the low four bits of byte i, value h + i's (h = ⌈dimension / 2⌉)
  // in the high four bits, each plus 8.
  ValueBlocks<Form> forms_;
  RowBlocks<uint32_t> totals_;
  RowBlocks<uint8_t> nibbles_;
  // The bytes of the rows of the other forms: kPatched's outliers, or
  // kFloats' floats.
  std::mutex wide_mutex_;  // for Set on several threads
  absl::flat_hash_map<uint32_t, std::vector<uint8_t>> wide_;
};

}  // namespace objmem

#endif  // OBJMEM_MEMORY_QUANTIZED_L1_INDEX_H_
