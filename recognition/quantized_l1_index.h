#ifndef OBJMEM_RECOGNITION_QUANTIZED_L1_INDEX_H_
#define OBJMEM_RECOGNITION_QUANTIZED_L1_INDEX_H_

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace objmem {

// A compact copy of a memory's histograms for exact L1 search: each value is
// quantized to one byte (step kStep, clamped at 255·kStep), and each row
// keeps its exact quantization error E = Σ|p − kStep·code|. For a query q
// with error E_q, the triangle inequality bounds the true distance by the
// byte-wise sum of absolute differences:
//   |L1(q, p) − kStep·SAD(code_q, code_p)| ≤ E_q + E_p,
// so a scan of one byte per value (a quarter of the float data; the
// bandwidth that bounds a large memory) finds every row that can be among
// the nearest, and only those are measured exactly. The answers are the
// exact float scan's. Values must be >= 0 (histograms).
//
// Not thread-safe on its own: the owning memory's lock guards it.
class QuantizedL1Index {
 public:
  // One byte is this much of a histogram value: GOOD's values up to 0.249
  // quantize without clamping.
  static constexpr float kStep = 1.0f / 1024;

  explicit QuantizedL1Index(size_t dimension);

  size_t dimension() const { return dimension_; }
  size_t size() const { return errors_.size(); }

  void Append(std::span<const float> values);
  // Moves the last row into `row` (as the memory does with its rows).
  void RemoveRow(size_t row);

  // The query in the index's form.
  struct Query {
    std::vector<uint8_t> codes;  // padded to the row stride
    float error = 0;
  };
  Query Quantize(std::span<const float> values) const;

  // For every row: kStep·SAD(query, row) into `approximate` and E_q + E_row
  // into `slack`.
  void Scan(const Query& query, std::vector<float>& approximate,
            std::vector<float>& slack) const;

 private:
  size_t dimension_;
  size_t stride_;  // dimension rounded up to 32 bytes, zero-padded
  std::vector<uint8_t> codes_;
  std::vector<float> errors_;
};

}  // namespace objmem

#endif  // OBJMEM_RECOGNITION_QUANTIZED_L1_INDEX_H_
