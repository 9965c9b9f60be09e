#include "recognition/cloud_validation.h"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "absl/strings/str_cat.h"

namespace objmem {
namespace {

// Eigenvalues are variances in m²: 1e-12 m² is a spread of a micrometre,
// below any sensor's resolution.
constexpr double kMinLargestEigenvalue = 1e-12;
// A second axis this much thinner than the first is a line in float
// precision: its eigenvector is rounding noise.
constexpr double kMinMiddleToLargestRatio = 1e-7;

}  // namespace

absl::StatusOr<PointCloud> PrepareCloud(PointCloud cloud) {
  if (cloud.xyz.size() % 3 != 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("cloud.xyz has ", cloud.xyz.size(),
                     " values; it must hold 3 per point (a multiple of 3)"));
  }
  const size_t n = cloud.size();
  if (!cloud.rgb.empty() && cloud.rgb.size() != 3 * n) {
    return absl::InvalidArgumentError(absl::StrCat(
        "cloud.rgb has ", cloud.rgb.size(), " values for ", n,
        " points; it must be empty or hold exactly 3 per point (", 3 * n, ")"));
  }
  size_t kept = 0;
  for (size_t i = 0; i < n; ++i) {
    const float* p = &cloud.xyz[3 * i];
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
      continue;
    }
    if (kept != i) {
      for (int c = 0; c < 3; ++c) {
        cloud.xyz[3 * kept + c] = p[c];
        if (cloud.has_color()) cloud.rgb[3 * kept + c] = cloud.rgb[3 * i + c];
      }
    }
    ++kept;
  }
  if (kept < kMinPoints) {
    return absl::InvalidArgumentError(
        absl::StrCat("cloud has ", kept, " finite points (of ", n,
                     "); at least ", kMinPoints, " are required"));
  }
  cloud.xyz.resize(3 * kept);
  if (cloud.has_color()) cloud.rgb.resize(3 * kept);
  return cloud;
}

absl::Status CheckReferenceFrameSpread(float middle, float largest) {
  if (!(largest > kMinLargestEigenvalue)) {
    return absl::InvalidArgumentError(
        "cloud points are all identical (largest covariance eigenvalue "
        "below 1e-12 m²); no reference frame can be built");
  }
  if (!(middle > kMinMiddleToLargestRatio * largest)) {
    return absl::InvalidArgumentError(
        "cloud points are collinear (second covariance eigenvalue below 1e-7 "
        "of the largest); no reference frame can be built");
  }
  return absl::OkStatus();
}

absl::Status CheckReferenceFrameSpread(const PointCloud& cloud) {
  const size_t n = cloud.size();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    mean += Eigen::Map<const Eigen::Vector3f>(&cloud.xyz[3 * i]).cast<double>();
  }
  mean /= static_cast<double>(n);
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d d =
        Eigen::Map<const Eigen::Vector3f>(&cloud.xyz[3 * i]).cast<double>() -
        mean;
    covariance += d * d.transpose();
  }
  covariance /= static_cast<double>(n);
  const Eigen::Vector3d values = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(
                                     covariance, Eigen::EigenvaluesOnly)
                                     .eigenvalues();
  return CheckReferenceFrameSpread(static_cast<float>(values(1)),
                                   static_cast<float>(values(2)));
}

}  // namespace objmem
