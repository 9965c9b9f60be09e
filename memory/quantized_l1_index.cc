#include "memory/quantized_l1_index.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string_view>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

namespace objmem {
namespace {

// The kernels below share one contract: for every row and query,
// Σ|query − row| over `stride` bytes (a multiple of 32) into
// sad[q·sad_stride + r]. The caller passes a block of rows small enough to
// stay in cache, so the memory is read from RAM once for the whole batch.
using SadKernel = void (*)(const uint8_t* const* queries, size_t query_count,
                           const uint8_t* const* rows, size_t row_count,
                           size_t stride, uint32_t* sad, size_t sad_stride);

void SadPortable(const uint8_t* const* queries, size_t query_count,
                 const uint8_t* const* rows, size_t row_count, size_t stride,
                 uint32_t* sad, size_t sad_stride) {
  for (size_t r = 0; r < row_count; ++r) {
    const uint8_t* row = rows[r];
    for (size_t q = 0; q < query_count; ++q) {
      uint32_t sum = 0;
      for (size_t i = 0; i < stride; ++i) {
        sum += static_cast<uint32_t>(std::abs(static_cast<int>(queries[q][i]) -
                                              static_cast<int>(row[i])));
      }
      sad[q * sad_stride + r] = sum;
    }
  }
}

#if defined(__x86_64__) && defined(__GNUC__)

// psadbw leaves 64-bit partial sums; these add them up.
inline uint32_t Total(__m128i sums) {
  return static_cast<uint32_t>(_mm_cvtsi128_si32(sums) +
                               _mm_cvtsi128_si32(_mm_srli_si128(sums, 8)));
}

__attribute__((target("avx2"))) inline uint32_t Total(__m256i sums) {
  return Total(_mm_add_epi64(_mm256_castsi256_si128(sums),
                             _mm256_extracti128_si256(sums, 1)));
}

__attribute__((target("avx2"))) inline __m256i Load32(const uint8_t* p) {
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
}

// Rows are read where a ball's members are, not in order: each is asked
// for a few rows ahead, so that its lines arrive while earlier rows sum.
constexpr size_t kPrefetchRows = 4;
inline void PrefetchRow(const uint8_t* const* rows, size_t r, size_t row_count,
                        size_t stride) {
  if (r + kPrefetchRows >= row_count) return;
  const char* row = reinterpret_cast<const char*>(rows[r + kPrefetchRows]);
  for (size_t i = 0; i < stride; i += 64) {
    _mm_prefetch(row + i, _MM_HINT_T0);
  }
}

__attribute__((target("avx2"))) void SadAvx2(const uint8_t* const* queries,
                                             size_t query_count,
                                             const uint8_t* const* rows,
                                             size_t row_count, size_t stride,
                                             uint32_t* sad, size_t sad_stride) {
  size_t q = 0;
  // Four queries (in L1) against every row of the block (in L2): each row
  // load serves four sums.
  for (; q + 4 <= query_count; q += 4) {
    const uint8_t *q0 = queries[q], *q1 = queries[q + 1], *q2 = queries[q + 2],
                  *q3 = queries[q + 3];
    for (size_t r = 0; r < row_count; ++r) {
      PrefetchRow(rows, r, row_count, stride);
      const uint8_t* row = rows[r];
      __m256i s0 = _mm256_setzero_si256(), s1 = s0, s2 = s0, s3 = s0;
      for (size_t i = 0; i < stride; i += 32) {
        const __m256i x = Load32(row + i);
        s0 = _mm256_add_epi64(s0, _mm256_sad_epu8(x, Load32(q0 + i)));
        s1 = _mm256_add_epi64(s1, _mm256_sad_epu8(x, Load32(q1 + i)));
        s2 = _mm256_add_epi64(s2, _mm256_sad_epu8(x, Load32(q2 + i)));
        s3 = _mm256_add_epi64(s3, _mm256_sad_epu8(x, Load32(q3 + i)));
      }
      sad[q * sad_stride + r] = Total(s0);
      sad[(q + 1) * sad_stride + r] = Total(s1);
      sad[(q + 2) * sad_stride + r] = Total(s2);
      sad[(q + 3) * sad_stride + r] = Total(s3);
    }
  }
  for (; q < query_count; ++q) {
    const uint8_t* query = queries[q];
    for (size_t r = 0; r < row_count; ++r) {
      PrefetchRow(rows, r, row_count, stride);
      const uint8_t* row = rows[r];
      // Two sums in flight, so the additions do not wait on each other.
      __m256i s0 = _mm256_setzero_si256(), s1 = s0;
      size_t i = 0;
      for (; i + 64 <= stride; i += 64) {
        s0 = _mm256_add_epi64(
            s0, _mm256_sad_epu8(Load32(row + i), Load32(query + i)));
        s1 = _mm256_add_epi64(
            s1, _mm256_sad_epu8(Load32(row + i + 32), Load32(query + i + 32)));
      }
      if (i < stride) {
        s0 = _mm256_add_epi64(
            s0, _mm256_sad_epu8(Load32(row + i), Load32(query + i)));
      }
      sad[q * sad_stride + r] = Total(_mm256_add_epi64(s0, s1));
    }
  }
}

inline __m128i Load16(const uint8_t* p) {
  return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
}

// SSE2 is part of x86-64 itself: the baseline every such CPU runs.
void SadSse2(const uint8_t* const* queries, size_t query_count,
             const uint8_t* const* rows, size_t row_count, size_t stride,
             uint32_t* sad, size_t sad_stride) {
  for (size_t r = 0; r < row_count; ++r) {
    PrefetchRow(rows, r, row_count, stride);
    const uint8_t* row = rows[r];
    for (size_t q = 0; q < query_count; ++q) {
      __m128i s0 = _mm_setzero_si128(), s1 = s0;
      for (size_t i = 0; i < stride; i += 32) {
        s0 = _mm_add_epi64(
            s0, _mm_sad_epu8(Load16(row + i), Load16(queries[q] + i)));
        s1 = _mm_add_epi64(s1, _mm_sad_epu8(Load16(row + i + 16),
                                            Load16(queries[q] + i + 16)));
      }
      sad[q * sad_stride + r] = Total(_mm_add_epi64(s0, s1));
    }
  }
}

#endif

SadKernel ChooseSadKernel() {
  const char* pinned = std::getenv("OBJMEM_SIMD");
  const std::string_view level = pinned ? pinned : "";
  if (level == "portable") return SadPortable;
#if defined(__x86_64__) && defined(__GNUC__)
  if (level == "sse2" || !__builtin_cpu_supports("avx2")) return SadSse2;
  return SadAvx2;
#else
  return SadPortable;
#endif
}

// The code of one value and the error it leaves. Rounding half up instead
// of to even is fine: the error is measured, whatever the code.
uint8_t Encode(float value, float step, float& error) {
  const float scaled = std::min(255.0f, std::max(0.0f, value / step));
  const uint8_t code = static_cast<uint8_t>(scaled + 0.5f);
  error += std::fabs(value - static_cast<float>(code) * step);
  return code;
}

}  // namespace

QuantizedL1Index::QuantizedL1Index(size_t dimension, float step)
    : dimension_(dimension),
      step_(step),
      codes_(dimension, (dimension + 31) / 32 * 32) {}

void QuantizedL1Index::Grow(size_t rows) {
  codes_.Grow(rows);
  errors_.Grow(rows);
}

void QuantizedL1Index::Set(size_t row, std::span<const float> values) {
  uint8_t* codes = codes_.Fill(row, {});
  float error = 0;
  for (size_t i = 0; i < dimension_; ++i) {
    codes[i] = Encode(values[i], step_, error);
  }
  errors_[row] = error;
}

void QuantizedL1Index::RemoveRow(size_t row) {
  codes_.RemoveRow(row);
  errors_.RemoveRow(row);
}

QuantizedL1Index::Query QuantizedL1Index::Quantize(
    std::span<const float> values) const {
  Query query;
  query.codes.assign(codes_.stride(), 0);
  for (size_t i = 0; i < dimension_; ++i) {
    query.codes[i] = Encode(values[i], step_, query.error);
  }
  return query;
}

void QuantizedL1Index::SumsOfAbsoluteDifferences(
    std::span<const Query* const> queries, std::span<const uint32_t> rows,
    uint32_t* sad) const {
  static const SadKernel kernel = ChooseSadKernel();
  constexpr size_t kMaxQueries = 64, kMaxRows = 64;
  const uint8_t* query_codes[kMaxQueries];
  const uint8_t* row_codes[kMaxRows];
  for (size_t first_row = 0; first_row < rows.size(); first_row += kMaxRows) {
    const size_t row_count = std::min(kMaxRows, rows.size() - first_row);
    for (size_t r = 0; r < row_count; ++r) {
      row_codes[r] = codes_.Row(rows[first_row + r]);
    }
    for (size_t first = 0; first < queries.size(); first += kMaxQueries) {
      const size_t count = std::min(kMaxQueries, queries.size() - first);
      for (size_t q = 0; q < count; ++q) {
        query_codes[q] = queries[first + q]->codes.data();
      }
      kernel(query_codes, count, row_codes, row_count, codes_.stride(),
             sad + first * rows.size() + first_row, rows.size());
    }
  }
}

}  // namespace objmem
