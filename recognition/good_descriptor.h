#ifndef OBJMEM_RECOGNITION_GOOD_DESCRIPTOR_H_
#define OBJMEM_RECOGNITION_GOOD_DESCRIPTOR_H_

#include <array>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "cloud/point_cloud.h"

namespace objmem {

// How the 180° ambiguity of the principal axes is resolved.
enum class SignMode {
  // Bit-for-bit the authors' implementation: one product sign s = sx·sy with
  // a floor(N/10) margin multiplies x' and y'; z' is never disambiguated.
  kReference,
  // X flipped by sx and Y by sy independently (margin of one point), then
  // Z = X × Y. Stable under negation of the solver's eigenvectors.
  kPerAxis,
};

std::string_view SignModeName(SignMode mode);
absl::StatusOr<SignMode> ParseSignMode(std::string_view name);

// The three orthographic projections of GOOD.
enum class Projection { kYoZ, kXoZ, kXoY };
std::string_view ProjectionName(Projection projection);

inline constexpr int kMaxGoodBins = 100;

struct GoodOptions {
  // n: each projection is an n×n grid; the descriptor has 3·n² values.
  // 1 <= bins <= kMaxGoodBins. The paper's best offline value is 15.
  int bins = 15;
  SignMode sign_mode = SignMode::kReference;
  // Points within this distance (m) of a principal plane do not vote in sign
  // disambiguation. Must be >= 0.
  float sign_threshold = 0.0015f;
  // Added to the largest bounding-box side (m) to get the projection plane's
  // side L. Must be > 0.
  double padding = 0.02;

  bool operator==(const GoodOptions&) const = default;
};

// InvalidArgument naming the field when an option is out of range.
absl::Status ValidateGoodOptions(const GoodOptions& options);

// The principal axes as Eigen's float self-adjoint solver returns them for
// the cloud's normalized covariance (PCL's compute3DCentroid and
// computeCovarianceMatrixNormalized arithmetic, in float).
struct PrincipalAxes {
  std::array<float, 3> centroid;
  std::array<float, 3> eigenvalues;  // ascending
  // Columns 0 and 1 of the solver's eigenvector matrix: the eigenvectors of
  // the smallest and the middle eigenvalue, with the solver's signs.
  std::array<float, 3> smallest;
  std::array<float, 3> middle;
};

// GOOD and the by-products robots use for manipulation.
struct GoodDescriptor {
  // 3·bins² values: the highest-entropy projection first, then the remaining
  // two in order of increasing variance; each block sums to 1 on its own
  // (or is all zero when no point falls inside it).
  std::vector<float> histogram;
  // Row-major 4×4 rigid transform from the sensor frame to the object's
  // disambiguated reference frame: p' = A·p + t.
  std::array<float, 16> transform;
  // Centre (sensor frame) and side lengths (object frame) of the bounding box.
  std::array<float, 3> bbox_center;
  std::array<float, 3> bbox_dimensions;
  std::array<Projection, 3> order;
};

// Computes the principal axes. InvalidArgument for a degenerate cloud (all
// points identical or collinear). The cloud must come from PrepareCloud.
absl::StatusOr<PrincipalAxes> ComputePrincipalAxes(const PointCloud& cloud);

// The paper's constraint for an object found on a table: the axes GOOD's
// frame is built from, with its third axis (Z) along `table_normal` (the
// table's up, any length > 0) instead of the least principal axis, and its
// first (X) along the principal axis of the points projected onto the
// table. eigenvalues are the variances along Z, Y and X. InvalidArgument
// for a zero or non-finite normal, or when the projected points leave no
// direction (all on one vertical line).
absl::StatusOr<PrincipalAxes> ComputeTableAlignedAxes(
    const PointCloud& cloud, const std::array<float, 3>& table_normal);

// Builds the reference frame from `axes`, disambiguates it and computes the
// projections. Kept separate from ComputePrincipalAxes so that tests can feed
// negated eigenvectors.
absl::StatusOr<GoodDescriptor> ComputeGoodDescriptor(
    const PointCloud& cloud, const PrincipalAxes& axes,
    const GoodOptions& options);

// Both steps. Thread-safe; allocates only the result.
absl::StatusOr<GoodDescriptor> ComputeGoodDescriptor(
    const PointCloud& cloud, const GoodOptions& options);

}  // namespace objmem

#endif  // OBJMEM_RECOGNITION_GOOD_DESCRIPTOR_H_
