#include "recognition/quantized_l1_index.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "recognition/cpu_dispatch.h"

namespace objmem {
namespace {

// Σ|a − b| over `n` bytes (n a multiple of 32); compiles to (v)psadbw.
OBJMEM_CPU_DISPATCH uint32_t SumOfAbsoluteDifferences(const uint8_t* a,
                                                      const uint8_t* b,
                                                      size_t n) {
  uint32_t sum = 0;
  for (size_t i = 0; i < n; ++i) {
    sum += static_cast<uint32_t>(
        std::abs(static_cast<int>(a[i]) - static_cast<int>(b[i])));
  }
  return sum;
}

OBJMEM_CPU_DISPATCH void ScanRows(const uint8_t* query, const uint8_t* codes,
                                  size_t rows, size_t stride, float query_error,
                                  const float* errors, float* approximate,
                                  float* slack) {
  for (size_t r = 0; r < rows; ++r) {
    approximate[r] =
        QuantizedL1Index::kStep * static_cast<float>(SumOfAbsoluteDifferences(
                                      query, codes + r * stride, stride));
    slack[r] = query_error + errors[r];
  }
}

// The code of one value and the error it leaves.
uint8_t Encode(float value, float& error) {
  const float scaled = value / QuantizedL1Index::kStep;
  const float code = std::min(255.0f, std::max(0.0f, std::nearbyint(scaled)));
  error += std::fabs(value - code * QuantizedL1Index::kStep);
  return static_cast<uint8_t>(code);
}

}  // namespace

QuantizedL1Index::QuantizedL1Index(size_t dimension)
    : dimension_(dimension), stride_((dimension + 31) / 32 * 32) {}

void QuantizedL1Index::Append(std::span<const float> values) {
  const size_t row = errors_.size();
  codes_.resize((row + 1) * stride_, 0);
  float error = 0;
  for (size_t i = 0; i < dimension_; ++i) {
    codes_[row * stride_ + i] = Encode(values[i], error);
  }
  errors_.push_back(error);
}

void QuantizedL1Index::RemoveRow(size_t row) {
  const size_t last = errors_.size() - 1;
  if (row != last) {
    std::copy_n(codes_.begin() + last * stride_, stride_,
                codes_.begin() + row * stride_);
    errors_[row] = errors_[last];
  }
  codes_.resize(last * stride_);
  errors_.pop_back();
}

QuantizedL1Index::Query QuantizedL1Index::Quantize(
    std::span<const float> values) const {
  Query query;
  query.codes.assign(stride_, 0);
  for (size_t i = 0; i < dimension_; ++i) {
    query.codes[i] = Encode(values[i], query.error);
  }
  return query;
}

void QuantizedL1Index::Scan(const Query& query, std::vector<float>& approximate,
                            std::vector<float>& slack) const {
  approximate.resize(size());
  slack.resize(size());
  ScanRows(query.codes.data(), codes_.data(), size(), stride_, query.error,
           errors_.data(), approximate.data(), slack.data());
}

}  // namespace objmem
