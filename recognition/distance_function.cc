#include "recognition/distance_function.h"

#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "recognition/cpu_dispatch.h"

// This file is compiled with reassociation allowed so that the reductions
// vectorize (see recognition/CMakeLists.txt).

namespace objmem {
namespace {

OBJMEM_CPU_DISPATCH float Euclidean(const float* p, const float* q, size_t n) {
  float sum = 0;
  for (size_t i = 0; i < n; ++i) sum += (p[i] - q[i]) * (p[i] - q[i]);
  return std::sqrt(sum);
}

OBJMEM_CPU_DISPATCH float Manhattan(const float* p, const float* q, size_t n) {
  float sum = 0;
  for (size_t i = 0; i < n; ++i) sum += std::fabs(p[i] - q[i]);
  return sum;
}

OBJMEM_CPU_DISPATCH float ChiSquared(const float* p, const float* q, size_t n) {
  float sum = 0;
  for (size_t i = 0; i < n; ++i) {
    const float d = p[i] - q[i], s = p[i] + q[i];
    sum += s != 0 ? d * d / s : 0.0f;
  }
  return sum;
}

// Σ (P−Q)² / R over the bins where R != 0.
OBJMEM_CPU_DISPATCH float SquaredOver(const float* p, const float* q,
                                      const float* r, size_t n) {
  float sum = 0;
  for (size_t i = 0; i < n; ++i) {
    const float d = p[i] - q[i];
    sum += r[i] != 0 ? d * d / r[i] : 0.0f;
  }
  return sum;
}

OBJMEM_CPU_DISPATCH float Canberra(const float* p, const float* q, size_t n) {
  float sum = 0;
  for (size_t i = 0; i < n; ++i) {
    const float s = std::fabs(p[i]) + std::fabs(q[i]);
    sum += s != 0 ? std::fabs(p[i] - q[i]) / s : 0.0f;
  }
  return sum;
}

float KullbackLeibler(const float* p, const float* q, size_t n) {
  float sum = 0;
  for (size_t i = 0; i < n; ++i) {
    if (p[i] > 0 && q[i] > 0) sum += p[i] * std::log(p[i] / q[i]);
  }
  return sum;
}

float Jeffreys(const float* p, const float* q, size_t n) {
  float sum = 0;
  for (size_t i = 0; i < n; ++i) {
    if (p[i] > 0 && q[i] > 0) sum += (p[i] - q[i]) * std::log(p[i] / q[i]);
  }
  return sum;
}

OBJMEM_CPU_DISPATCH float Motyka(const float* p, const float* q, size_t n) {
  float max_sum = 0, total = 0;
  for (size_t i = 0; i < n; ++i) {
    max_sum += std::max(p[i], q[i]);
    total += p[i] + q[i];
  }
  return total != 0 ? max_sum / total : 0.0f;
}

OBJMEM_CPU_DISPATCH float Cosine(const float* p, const float* q, size_t n) {
  float dot = 0, pp = 0, qq = 0;
  for (size_t i = 0; i < n; ++i) {
    dot += p[i] * q[i];
    pp += p[i] * p[i];
    qq += q[i] * q[i];
  }
  if (pp == 0 && qq == 0) return 0;
  if (pp == 0 || qq == 0) return 1;
  return std::max(0.0f, 1.0f - dot / (std::sqrt(pp) * std::sqrt(qq)));
}

OBJMEM_CPU_DISPATCH float Dice(const float* p, const float* q, size_t n) {
  float diff = 0, pp = 0, qq = 0;
  for (size_t i = 0; i < n; ++i) {
    diff += (p[i] - q[i]) * (p[i] - q[i]);
    pp += p[i] * p[i];
    qq += q[i] * q[i];
  }
  return pp + qq != 0 ? diff / (pp + qq) : 0.0f;
}

OBJMEM_CPU_DISPATCH float Bhattacharyya(const float* p, const float* q,
                                        size_t n) {
  float coefficient = 0;
  for (size_t i = 0; i < n; ++i) coefficient += std::sqrt(p[i] * q[i]);
  if (!(coefficient > 0)) return std::numeric_limits<float>::infinity();
  // Rounding can push the coefficient of two normalized histograms just
  // above 1; a distance is never negative.
  return std::max(0.0f, -std::log(coefficient));
}

OBJMEM_CPU_DISPATCH float Sorensen(const float* p, const float* q, size_t n) {
  float diff = 0, total = 0;
  for (size_t i = 0; i < n; ++i) {
    diff += std::fabs(p[i] - q[i]);
    total += p[i] + q[i];
  }
  return total != 0 ? diff / total : 0.0f;
}

}  // namespace

std::string_view DistanceFunctionName(DistanceFunction function) {
  switch (function) {
    case DistanceFunction::kEuclidean:
      return "euclidean";
    case DistanceFunction::kManhattan:
      return "manhattan";
    case DistanceFunction::kChiSquared:
      return "chi_squared";
    case DistanceFunction::kPearson:
      return "pearson";
    case DistanceFunction::kNeyman:
      return "neyman";
    case DistanceFunction::kCanberra:
      return "canberra";
    case DistanceFunction::kKullbackLeibler:
      return "kl";
    case DistanceFunction::kJeffreys:
      return "jeffreys";
    case DistanceFunction::kMotyka:
      return "motyka";
    case DistanceFunction::kCosine:
      return "cosine";
    case DistanceFunction::kDice:
      return "dice";
    case DistanceFunction::kBhattacharyya:
      return "bhattacharyya";
    case DistanceFunction::kGower:
      return "gower";
    case DistanceFunction::kSorensen:
      return "sorensen";
  }
  return "?";
}

absl::StatusOr<DistanceFunction> ParseDistanceFunction(std::string_view name) {
  for (DistanceFunction function : kAllDistanceFunctions) {
    if (DistanceFunctionName(function) == name) return function;
  }
  std::string known;
  for (DistanceFunction function : kAllDistanceFunctions) {
    absl::StrAppend(&known, known.empty() ? "" : ", ",
                    std::string(DistanceFunctionName(function)));
  }
  return absl::InvalidArgumentError(
      absl::StrCat("distance '", std::string(name),
                   "' is unknown; expected one of ", known));
}

bool IsSymmetric(DistanceFunction function) {
  return function != DistanceFunction::kPearson &&
         function != DistanceFunction::kNeyman &&
         function != DistanceFunction::kKullbackLeibler;
}

bool HasIdentity(DistanceFunction function) {
  return function != DistanceFunction::kMotyka;
}

float Distance(DistanceFunction function, std::span<const float> p,
               std::span<const float> q) {
  const float* a = p.data();
  const float* b = q.data();
  const size_t n = p.size();
  switch (function) {
    case DistanceFunction::kEuclidean:
      return Euclidean(a, b, n);
    case DistanceFunction::kManhattan:
      return Manhattan(a, b, n);
    case DistanceFunction::kChiSquared:
      return ChiSquared(a, b, n);
    case DistanceFunction::kPearson:
      return SquaredOver(a, b, b, n);
    case DistanceFunction::kNeyman:
      return SquaredOver(a, b, a, n);
    case DistanceFunction::kCanberra:
      return Canberra(a, b, n);
    case DistanceFunction::kKullbackLeibler:
      return KullbackLeibler(a, b, n);
    case DistanceFunction::kJeffreys:
      return Jeffreys(a, b, n);
    case DistanceFunction::kMotyka:
      return Motyka(a, b, n);
    case DistanceFunction::kCosine:
      return Cosine(a, b, n);
    case DistanceFunction::kDice:
      return Dice(a, b, n);
    case DistanceFunction::kBhattacharyya:
      return Bhattacharyya(a, b, n);
    case DistanceFunction::kGower:
      return n != 0 ? Manhattan(a, b, n) / static_cast<float>(n) : 0.0f;
    case DistanceFunction::kSorensen:
      return Sorensen(a, b, n);
  }
  return 0;
}

}  // namespace objmem
