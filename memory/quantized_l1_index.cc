#include "memory/quantized_l1_index.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <string_view>

#include "absl/strings/str_cat.h"
#include "recognition/cpu_dispatch.h"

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

struct ChosenKernel {
  SadKernel kernel;
  std::string_view name;
};

// The best level the CPU has, or the lower one OBJMEM_SIMD pins (an unknown
// value pins nothing here: CheckSimdEnvironment refuses it).
ChosenKernel ChooseSadKernel() {
  const char* pinned = std::getenv("OBJMEM_SIMD");
  const std::string_view level = pinned ? pinned : "";
  if (level == "portable") return {SadPortable, "portable"};
#if defined(__x86_64__) && defined(__GNUC__)
  if (level == "sse2" || !__builtin_cpu_supports("avx2")) {
    return {SadSse2, "sse2"};
  }
  return {SadAvx2, "avx2"};
#else
  return {SadPortable, "portable"};
#endif
}

const ChosenKernel& Kernel() {
  static const ChosenKernel chosen = ChooseSadKernel();
  return chosen;
}

// The code of one value (a value or a coarse code's sum), clamped at 255.
// Rounding half up instead of to even is fine: the error is measured,
// whatever the code.
uint8_t CodeOf(float value, float step) {
  const float scaled = std::min(255.0f, std::max(0.0f, value / step));
  return static_cast<uint8_t>(scaled + 0.5f);
}

// The codes of `values` into `codes`, and the L1 error they leave: the
// codes in a loop of their own, then the error in kLanes running sums added
// at the end. Both loops vectorize (one running sum would be a chain of
// dependent additions), and a row and a query of the same values get the
// same float error.
float Encode(std::span<const float> values, float step, uint8_t* codes) {
  const size_t n = values.size();
  for (size_t i = 0; i < n; ++i) codes[i] = CodeOf(values[i], step);
  constexpr size_t kLanes = 16;
  float lanes[kLanes] = {};
  size_t i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    for (size_t l = 0; l < kLanes; ++l) {
      lanes[l] +=
          std::fabs(values[i + l] - static_cast<float>(codes[i + l]) * step);
    }
  }
  for (size_t l = 0; i < n; ++i, ++l) {
    lanes[l] += std::fabs(values[i] - static_cast<float>(codes[i]) * step);
  }
  float error = 0;
  for (float lane : lanes) error += lane;
  return error;
}

// A row of `width` codes padded to whole 32-byte blocks, as the kernels
// read them.
size_t StrideOf(size_t width) { return (width + 31) / 32 * 32; }

// How many coarse codes a row of `dimension` values has: one per `pool`
// values (the last of fewer), none without pooling.
size_t CoarseWidth(size_t dimension, size_t pool) {
  return pool ? (dimension + pool - 1) / pool : 0;
}

// Totals above this (8 million points in a view) are not looked for, so
// that every count and code·step·T below fits a float's 24 bits exactly.
constexpr double kMaxTotal = 1 << 23;

// The count a value's code predicts in a part of total T: round(code·step·T),
// with scale = (float)T·step, in float operations that every CPU (and
// every clone of the kernels below) rounds alike.
inline int32_t Predicted(uint8_t code, float scale) {
  return static_cast<int32_t>(static_cast<float>(code) * scale + 0.5f);
}

// x >= 0 rounded to the nearest integer, ties to even: std::nearbyint in
// the default rounding mode, without its call into libm (the baseline
// x86-64 has no rounding instruction, and those calls were half of
// SetExact's time in a start-up). Adding 1.5·2^52 leaves no bits below the
// units for x < 2^51; a larger x is returned as it is, which differs from
// nearbyint only below 2^52 and in no way a caller sees (each compares it
// with a total of at most kMaxTotal first).
inline double RoundToNearest(double x) {
  constexpr double kShift = 0x1.8p52;
  return x < 0x1p51 ? (x + kShift) - kShift : x;
}

// Whether every value is (float)k / (float)total for the nearest count k,
// each k at most the total (as a part's counts are).
bool Reproduces(std::span<const float> values, double total) {
  const float divisor = static_cast<float>(total);
  for (float value : values) {
    const double count = RoundToNearest(static_cast<double>(value) * total);
    if (count > total || static_cast<float>(count) / divisor != value) {
      return false;
    }
  }
  return true;
}

// The total T for which each value is a count over T, as GOOD and the colour
// histogram divide them; 0 when every value is +0; none when the values are
// not counts (negative, -0 or not finite among them) or no T up to
// kMaxTotal gives them. The smallest positive value is the smallest count
// k over T: T = k / value for k = 1, 2, ... up to kMaxSmallest (a wrong T
// fails at the first few values, so the search is short), the smallest
// such T first.
constexpr int kMaxSmallest = 1024;

std::optional<uint32_t> TotalOf(std::span<const float> values) {
  float smallest = std::numeric_limits<float>::infinity();
  for (float value : values) {
    if (!(value >= 0) || std::signbit(value) || std::isinf(value)) {
      return std::nullopt;
    }
    if (value > 0) smallest = std::min(smallest, value);
  }
  if (std::isinf(smallest)) return 0;
  for (int count = 1; count <= kMaxSmallest; ++count) {
    const double total = RoundToNearest(count / static_cast<double>(smallest));
    if (total > kMaxTotal) break;
    if (total >= 1 && Reproduces(values, total)) {
      return static_cast<uint32_t>(total);
    }
  }
  return std::nullopt;
}

// out[i] = (Predicted(codes[i]) + d_i) / T for a run of values whose 4-bit
// differences d_i + 8 are the bits of nibbles[i] from `shift`: the inverse
// of SetExact, vectorized. The quotient is the float division GOOD and the
// colour histogram divide by (a count and a total below 2^24 are exact
// floats, and IEEE division rounds correctly on every CPU), so it is the
// value itself; SetExact checks every row it keeps this way all the same.
OBJMEM_CPU_DISPATCH void Rebuild(const uint8_t* codes, const uint8_t* nibbles,
                                 int shift, size_t n, float scale, float total,
                                 float* out) {
  for (size_t i = 0; i < n; ++i) {
    const int32_t difference = ((nibbles[i] >> shift) & 15) - 8;
    out[i] =
        static_cast<float>(Predicted(codes[i], scale) + difference) / total;
  }
}

// A count difference outside the 4 bits: kPatched's wide_ bytes hold these.
struct Outlier {
  uint16_t index;
  int16_t difference;
};

}  // namespace

QuantizedL1Index::QuantizedL1Index(size_t dimension, float step,
                                   size_t segments, size_t pool)
    : dimension_(dimension),
      step_(step),
      segments_(segments),
      pool_(pool),
      codes_(dimension, StrideOf(dimension)),
      coarse_codes_(CoarseWidth(dimension, pool),
                    StrideOf(CoarseWidth(dimension, pool))),
      totals_(segments),
      nibbles_((dimension + 1) / 2) {}

size_t QuantizedL1Index::bytes() const {
  size_t wide = 0;
  for (const auto& [row, bytes] : wide_) wide += bytes.capacity();
  return codes_.bytes() + errors_.bytes() + coarse_codes_.bytes() +
         coarse_errors_.bytes() + forms_.bytes() + totals_.bytes() +
         nibbles_.bytes() + wide;
}

void QuantizedL1Index::Grow(size_t rows) {
  codes_.Grow(rows);
  errors_.Grow(rows);
  if (pool_) {
    coarse_codes_.Grow(rows);
    coarse_errors_.Grow(rows);
  }
  forms_.Grow(rows);
  totals_.Grow(rows);
  nibbles_.Grow(rows);
}

void QuantizedL1Index::Set(size_t row, std::span<const float> values) {
  errors_[row] = Encode(values.first(dimension_), step_, codes_.Fill(row, {}));
  if (pool_) {
    coarse_errors_[row] = EncodeCoarse(values, coarse_codes_.Fill(row, {}));
  }
  SetExact(row, values);
}

float QuantizedL1Index::EncodeCoarse(std::span<const float> values,
                                     uint8_t* out) const {
  double error = 0;
  for (size_t first = 0, g = 0; first < dimension_; first += pool_, ++g) {
    double sum = 0;
    for (size_t i = first; i < std::min(dimension_, first + pool_); ++i) {
      sum += values[i];
    }
    out[g] = CodeOf(static_cast<float>(sum), step_);
    error += std::fabs(sum - static_cast<double>(out[g]) * step_);
  }
  return std::nextafter(static_cast<float>(error),
                        std::numeric_limits<float>::infinity());
}

void QuantizedL1Index::SetExact(size_t row, std::span<const float> values) {
  const uint8_t* codes = codes_.Row(row);
  uint32_t* totals = totals_.Row(row);
  uint8_t* nibbles = nibbles_.Fill(row, {});
  const size_t part = dimension_ / segments_;
  std::vector<uint8_t> wide;
  // Counts, their differences from the codes' predictions in 4 bits, the
  // rest as outliers.
  const size_t half = (dimension_ + 1) / 2;
  bool counts = dimension_ <= std::numeric_limits<uint16_t>::max();
  for (size_t s = 0; s < segments_ && counts; ++s) {
    const std::optional<uint32_t> total =
        TotalOf(values.subspan(s * part, part));
    counts = total.has_value();
    if (!counts) break;
    totals[s] = *total;
    const float scale = static_cast<float>(*total) * step_;
    for (size_t i = s * part; i < (s + 1) * part; ++i) {
      const auto count = static_cast<int32_t>(
          RoundToNearest(static_cast<double>(values[i]) * *total));
      const int32_t difference = count - Predicted(codes[i], scale);
      const bool outlier = difference < -8 || difference > 7;
      if (outlier) {
        if (difference < std::numeric_limits<int16_t>::min() ||
            difference > std::numeric_limits<int16_t>::max()) {
          counts = false;
        }
        const Outlier kept{static_cast<uint16_t>(i),
                           static_cast<int16_t>(difference)};
        const auto* bytes = reinterpret_cast<const uint8_t*>(&kept);
        wide.insert(wide.end(), bytes, bytes + sizeof(kept));
      }
      const auto nibble = static_cast<uint8_t>(outlier ? 8 : difference + 8);
      nibbles[i % half] |= static_cast<uint8_t>(nibble << (i < half ? 0 : 4));
    }
  }
  Form form = wide.empty() ? Form::kNibbles : Form::kPatched;
  if (counts) {
    // Kept only if it rebuilds the floats bit for bit.
    thread_local std::vector<float> rebuilt;
    rebuilt.resize(dimension_);
    Decode(row, wide, rebuilt.data());
    counts = std::memcmp(rebuilt.data(), values.data(),
                         dimension_ * sizeof(float)) == 0;
  }
  if (!counts) {
    form = Form::kFloats;
    std::fill_n(nibbles, nibbles_.stride(), 0);
    wide.resize(dimension_ * sizeof(float));
    std::memcpy(wide.data(), values.data(), wide.size());
  }
  forms_[row] = form;
  if (form == Form::kNibbles) return;
  wide.shrink_to_fit();
  const std::lock_guard lock(wide_mutex_);
  wide_[static_cast<uint32_t>(row)] = std::move(wide);
}

void QuantizedL1Index::Decode(size_t row, std::span<const uint8_t> outliers,
                              float* out) const {
  const uint8_t* codes = codes_.Row(row);
  const uint32_t* totals = totals_.Row(row);
  const uint8_t* nibbles = nibbles_.Row(row);
  const size_t part = dimension_ / segments_;
  const size_t half = (dimension_ + 1) / 2;
  for (size_t s = 0; s < segments_; ++s) {
    const size_t first = s * part, end = first + part;
    if (totals[s] == 0) {
      std::fill(out + first, out + end, 0.0f);
      continue;
    }
    const float total = static_cast<float>(totals[s]);
    const float scale = total * step_;
    // Values below `half` in the low bits, the others in the high bits.
    const size_t low_end = std::min(end, half);
    if (first < low_end) {
      Rebuild(codes + first, nibbles + first, 0, low_end - first, scale, total,
              out + first);
    }
    const size_t high = std::max(first, half);
    if (high < end) {
      Rebuild(codes + high, nibbles + (high - half), 4, end - high, scale,
              total, out + high);
    }
  }
  for (size_t o = 0; o < outliers.size(); o += sizeof(Outlier)) {
    Outlier outlier;
    std::memcpy(&outlier, outliers.data() + o, sizeof(outlier));
    const size_t i = outlier.index, s = i / part;
    const float total = static_cast<float>(totals[s]);
    out[i] = static_cast<float>(Predicted(codes[i], total * step_) +
                                outlier.difference) /
             total;
  }
}

void QuantizedL1Index::Values(size_t row, float* out) const {
  const Form form = forms_[row];
  if (form == Form::kNibbles) {
    Decode(row, {}, out);
    return;
  }
  const std::vector<uint8_t>& wide = wide_.at(static_cast<uint32_t>(row));
  if (form == Form::kPatched) {
    Decode(row, wide, out);
  } else {
    std::memcpy(out, wide.data(), dimension_ * sizeof(float));
  }
}

void QuantizedL1Index::RemoveRow(size_t row) {
  const auto last = static_cast<uint32_t>(size() - 1);
  if (forms_[row] != Form::kNibbles) wide_.erase(static_cast<uint32_t>(row));
  if (row != last && forms_[last] != Form::kNibbles) {
    std::vector<uint8_t> moved = std::move(wide_.at(last));
    wide_.erase(last);
    wide_[static_cast<uint32_t>(row)] = std::move(moved);
  }
  codes_.RemoveRow(row);
  errors_.RemoveRow(row);
  if (pool_) {
    coarse_codes_.RemoveRow(row);
    coarse_errors_.RemoveRow(row);
  }
  forms_.RemoveRow(row);
  totals_.RemoveRow(row);
  nibbles_.RemoveRow(row);
}

void QuantizedL1Index::Permute(std::span<const uint32_t> order,
                               std::span<const uint32_t> inverse) {
  codes_.Permute(order);
  errors_.Permute(order);
  if (pool_) {
    coarse_codes_.Permute(order);
    coarse_errors_.Permute(order);
  }
  forms_.Permute(order);
  totals_.Permute(order);
  nibbles_.Permute(order);
  absl::flat_hash_map<uint32_t, std::vector<uint8_t>> wide;
  wide.reserve(wide_.size());
  for (auto& [row, bytes] : wide_) wide[inverse[row]] = std::move(bytes);
  wide_ = std::move(wide);
}

void QuantizedL1Index::SwapRows(size_t a, size_t b) {
  codes_.SwapRows(a, b);
  errors_.SwapRows(a, b);
  if (pool_) {
    coarse_codes_.SwapRows(a, b);
    coarse_errors_.SwapRows(a, b);
  }
  forms_.SwapRows(a, b);
  totals_.SwapRows(a, b);
  nibbles_.SwapRows(a, b);
  auto node_a = wide_.extract(static_cast<uint32_t>(a));
  auto node_b = wide_.extract(static_cast<uint32_t>(b));
  if (node_a) {
    node_a.key() = static_cast<uint32_t>(b);
    wide_.insert(std::move(node_a));
  }
  if (node_b) {
    node_b.key() = static_cast<uint32_t>(a);
    wide_.insert(std::move(node_b));
  }
}

QuantizedL1Index::Query QuantizedL1Index::Quantize(
    std::span<const float> values) const {
  Query query;
  query.codes.assign(codes_.stride(), 0);
  query.error = Encode(values.first(dimension_), step_, query.codes.data());
  if (pool_) {
    query.coarse_codes.assign(coarse_codes_.stride(), 0);
    query.coarse_error = EncodeCoarse(values, query.coarse_codes.data());
  }
  return query;
}

QuantizedL1Index::Query QuantizedL1Index::RowQuery(size_t row) const {
  const uint8_t* codes = codes_.Row(row);
  Query query;
  query.codes.assign(codes, codes + codes_.stride());
  query.error = errors_[row];
  if (pool_) {
    const uint8_t* coarse = coarse_codes_.Row(row);
    query.coarse_codes.assign(coarse, coarse + coarse_codes_.stride());
    query.coarse_error = coarse_errors_[row];
  }
  return query;
}

std::string_view QuantizedL1Index::KernelName() { return Kernel().name; }

absl::Status QuantizedL1Index::CheckSimdEnvironment() {
  const char* pinned = std::getenv("OBJMEM_SIMD");
  if (pinned == nullptr) return absl::OkStatus();
  const std::string_view level = pinned;
  if (level == "avx2" || level == "sse2" || level == "portable") {
    return absl::OkStatus();
  }
  return absl::InvalidArgumentError(
      absl::StrCat("OBJMEM_SIMD is '", std::string(level.substr(0, 40)),
                   "'; it must be avx2, sse2 or portable (or unset)"));
}

void QuantizedL1Index::SumsOfAbsoluteDifferences(
    std::span<const Query* const> queries, std::span<const uint32_t> rows,
    uint32_t* sad) const {
  thread_local std::vector<const uint8_t*> query_codes;
  query_codes.clear();
  for (const Query* query : queries) query_codes.push_back(query->codes.data());
  Sums(codes_, errors_, query_codes, rows, sad);
}

void QuantizedL1Index::CoarseSumsOfAbsoluteDifferences(
    const Query& query, std::span<const uint32_t> rows, uint32_t* sad) const {
  const uint8_t* codes = query.coarse_codes.data();
  Sums(coarse_codes_, coarse_errors_, {&codes, 1}, rows, sad);
}

void QuantizedL1Index::Sums(const RowBlocks<uint8_t>& codes,
                            const ValueBlocks<float>& errors,
                            std::span<const uint8_t* const> queries,
                            std::span<const uint32_t> rows,
                            uint32_t* sad) const {
  const SadKernel kernel = Kernel().kernel;
  constexpr size_t kMaxQueries = 64, kMaxRows = 64;
  const uint8_t* row_codes[kMaxRows];
  for (size_t first_row = 0; first_row < rows.size(); first_row += kMaxRows) {
    const size_t row_count = std::min(kMaxRows, rows.size() - first_row);
    for (size_t r = 0; r < row_count; ++r) {
      row_codes[r] = codes.Row(rows[first_row + r]);
      // The caller reads each row's error next: it arrives meanwhile.
      __builtin_prefetch(&errors[rows[first_row + r]]);
    }
    for (size_t first = 0; first < queries.size(); first += kMaxQueries) {
      const size_t count = std::min(kMaxQueries, queries.size() - first);
      kernel(queries.data() + first, count, row_codes, row_count,
             codes.stride(), sad + first * rows.size() + first_row,
             rows.size());
    }
  }
}

}  // namespace objmem
