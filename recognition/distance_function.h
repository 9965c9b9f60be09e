#ifndef OBJMEM_RECOGNITION_DISTANCE_FUNCTION_H_
#define OBJMEM_RECOGNITION_DISTANCE_FUNCTION_H_

#include <array>
#include <span>
#include <string_view>

#include "absl/status/statusor.h"

namespace objmem {

// The 14 dissimilarity measures of the paper, with the formulas of S.-H. Cha,
// "Comprehensive Survey on Distance/Similarity Measures between Probability
// Density Functions", Int. J. Math. Models Methods Appl. Sci. 1(4), 2007
// (the family below is the one Cha lists the measure in).
//
// Zero bins: a term whose denominator is zero (0/0 in χ² and Canberra, a zero
// P or Q inside a ratio or logarithm in Pearson, Neyman, KL and Jeffreys)
// contributes 0, which is the limit of x·ln x as x → 0 and keeps every
// measure finite on sparse histograms. Bhattacharyya of two histograms with
// no common mass is +infinity (nothing is farther).
enum class DistanceFunction {
  kEuclidean,        // Lp Minkowski: sqrt(Σ (P−Q)²)
  kManhattan,        // Lp Minkowski: Σ |P−Q|  (city block)
  kChiSquared,       // squared L2 / χ²: Σ (P−Q)² / (P+Q)  (squared χ²)
  kPearson,          // squared L2 / χ²: Σ (P−Q)² / Q
  kNeyman,           // squared L2 / χ²: Σ (P−Q)² / P
  kCanberra,         // L1: Σ |P−Q| / (P+Q)
  kKullbackLeibler,  // Shannon entropy: Σ P ln(P/Q)
  kJeffreys,         // Shannon entropy: Σ (P−Q) ln(P/Q)  (symmetric KL)
  kMotyka,           // intersection: Σ max(P,Q) / Σ (P+Q); d(P,P) = 1/2
  kCosine,         // inner product: 1 − Σ PQ / (sqrt(Σ P²)·sqrt(Σ Q²))
  kDice,           // inner product: Σ (P−Q)² / (Σ P² + Σ Q²)
  kBhattacharyya,  // fidelity: −ln Σ sqrt(PQ)
  kGower,          // L1: (1/d) Σ |P−Q|, d = number of bins
  kSorensen,       // L1: Σ |P−Q| / Σ (P+Q)
};

inline constexpr std::array<DistanceFunction, 14> kAllDistanceFunctions = {
    DistanceFunction::kEuclidean,
    DistanceFunction::kManhattan,
    DistanceFunction::kChiSquared,
    DistanceFunction::kPearson,
    DistanceFunction::kNeyman,
    DistanceFunction::kCanberra,
    DistanceFunction::kKullbackLeibler,
    DistanceFunction::kJeffreys,
    DistanceFunction::kMotyka,
    DistanceFunction::kCosine,
    DistanceFunction::kDice,
    DistanceFunction::kBhattacharyya,
    DistanceFunction::kGower,
    DistanceFunction::kSorensen,
};

// Names used on the command line and in stored configurations: euclidean,
// manhattan, chi_squared, pearson, neyman, canberra, kl, jeffreys, motyka,
// cosine, dice, bhattacharyya, gower, sorensen.
std::string_view DistanceFunctionName(DistanceFunction function);
absl::StatusOr<DistanceFunction> ParseDistanceFunction(std::string_view name);

// Whether d(P, Q) = d(Q, P) and whether d(P, P) = 0 for every histogram P.
bool IsSymmetric(DistanceFunction function);
bool HasIdentity(DistanceFunction function);

// d(p, q). p and q must have the same size; the result for empty spans is 0.
// Hot path: no allocation; vectorized with runtime CPU dispatch.
float Distance(DistanceFunction function, std::span<const float> p,
               std::span<const float> q);

}  // namespace objmem

#endif  // OBJMEM_RECOGNITION_DISTANCE_FUNCTION_H_
