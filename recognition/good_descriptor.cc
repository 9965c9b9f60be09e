// GOOD: S. H. Kasaei, A. M. Tomé, L. Seabra Lopes, M. Oliveira, "GOOD: A
// global orthographic object descriptor for 3D object recognition and
// manipulation", Pattern Recognition Letters 83 (2016) 312–320, and the
// colour-constancy paper in shared/paper (section "Proposed Approach").
//
// The `reference` sign mode reproduces the authors' public implementation bit
// for bit. Every float/double conversion below mirrors theirs (PCL's float
// centroid and covariance, PCL's SSE transform order, bin edges in double):
// change one and points on bin edges move.
#include "recognition/good_descriptor.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "recognition/cloud_validation.h"

namespace objmem {
namespace {

struct Scratch {
  std::vector<float> x, y, z;
  std::vector<uint32_t> counts;
  std::vector<float> normalized;
};

Scratch& ThreadScratch() {
  thread_local Scratch scratch;
  return scratch;
}

// The authors' sign rule on one axis: -1 only when clearly more points lie
// on the negative side.
int AxisSign(int positive, int negative, int margin) {
  return (positive < negative && negative - positive >= margin) ? -1 : 1;
}

// Bin of one coordinate, or -1 when it falls outside [0, n). Mirrors the
// reference: the shifted coordinate is stored as float, divided in double,
// and truncated (trunc(q) >= 0 holds for q > -1, trunc(q) < n for q < n).
int BinIndex(float coordinate, double half_side, double bin_size, int bins) {
  const float shifted = static_cast<float>(coordinate + half_side);
  const double q = shifted / bin_size;
  return (q > -1.0 && q < bins) ? static_cast<int>(q) : -1;
}

float Entropy(const float* p, int size) {
  float entropy = 0;
  for (int i = 0; i < size; ++i) {
    if (p[i] != 0) entropy += p[i] * std::log2(p[i]);
  }
  return -entropy;
}

// The variance of a flattened projection read as a distribution over bin
// indices 1..n², with the reference's mixed float/double arithmetic.
float Variance(const float* p, int size) {
  float mean = 0;
  for (int i = 0; i < size; ++i) mean += static_cast<float>(i + 1) * p[i];
  float variance = 0;
  for (int i = 0; i < size; ++i) {
    const float d = static_cast<float>(i + 1) - mean;
    variance = static_cast<float>(variance +
                                  static_cast<double>(d) * d * p[i]);
  }
  return variance;
}

}  // namespace

std::string_view SignModeName(SignMode mode) {
  return mode == SignMode::kReference ? "reference" : "per_axis";
}

absl::StatusOr<SignMode> ParseSignMode(std::string_view name) {
  if (name == "reference") return SignMode::kReference;
  if (name == "per_axis") return SignMode::kPerAxis;
  return absl::InvalidArgumentError(absl::StrCat(
      "sign mode '", std::string(name), "' is unknown; expected reference or per_axis"));
}

std::string_view ProjectionName(Projection projection) {
  switch (projection) {
    case Projection::kYoZ:
      return "YoZ";
    case Projection::kXoZ:
      return "XoZ";
    case Projection::kXoY:
      return "XoY";
  }
  return "?";
}

absl::Status ValidateGoodOptions(const GoodOptions& options) {
  if (options.bins < 1 || options.bins > kMaxGoodBins) {
    return absl::InvalidArgumentError(
        absl::StrCat("good.bins is ", options.bins, "; it must be in [1, ",
                     kMaxGoodBins, "]"));
  }
  if (!(options.sign_threshold >= 0) || !std::isfinite(options.sign_threshold)) {
    return absl::InvalidArgumentError(
        absl::StrCat("good.sign_threshold is ", options.sign_threshold,
                     "; it must be a finite value >= 0 (metres)"));
  }
  if (!(options.padding > 0) || !std::isfinite(options.padding)) {
    return absl::InvalidArgumentError(
        absl::StrCat("good.padding is ", options.padding,
                     "; it must be a finite value > 0 (metres)"));
  }
  return absl::OkStatus();
}

absl::StatusOr<PrincipalAxes> ComputePrincipalAxes(const PointCloud& cloud) {
  const size_t n = cloud.size();
  if (n < kMinPoints) {
    return absl::InvalidArgumentError(absl::StrCat(
        "cloud has ", n, " points; at least ", kMinPoints, " are required"));
  }
  const float* p = cloud.xyz.data();
  // pcl::compute3DCentroid, dense branch.
  float cx = 0, cy = 0, cz = 0;
  for (size_t i = 0; i < n; ++i) {
    cx += p[3 * i];
    cy += p[3 * i + 1];
    cz += p[3 * i + 2];
  }
  const float count = static_cast<float>(n);
  cx /= count;
  cy /= count;
  cz /= count;
  // pcl::computeCovarianceMatrixNormalized, dense branch.
  float c00 = 0, c01 = 0, c02 = 0, c11 = 0, c12 = 0, c22 = 0;
  for (size_t i = 0; i < n; ++i) {
    const float dx = p[3 * i] - cx;
    const float dy = p[3 * i + 1] - cy;
    const float dz = p[3 * i + 2] - cz;
    c11 += dy * dy;
    c12 += dy * dz;
    c22 += dz * dz;
    c00 += dx * dx;
    c01 += dy * dx;
    c02 += dz * dx;
  }
  Eigen::Matrix3f covariance;
  covariance << c00, c01, c02, c01, c11, c12, c02, c12, c22;
  covariance /= count;

  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> solver(
      covariance, Eigen::ComputeEigenvectors);
  const Eigen::Vector3f& values = solver.eigenvalues();
  if (absl::Status spread = CheckReferenceFrameSpread(values(1), values(2));
      !spread.ok()) {
    return spread;
  }
  const Eigen::Matrix3f& vectors = solver.eigenvectors();
  PrincipalAxes axes;
  axes.centroid = {cx, cy, cz};
  for (int r = 0; r < 3; ++r) {
    axes.eigenvalues[r] = values(r);
    axes.smallest[r] = vectors(r, 0);
    axes.middle[r] = vectors(r, 1);
  }
  return axes;
}

absl::StatusOr<GoodDescriptor> ComputeGoodDescriptor(
    const PointCloud& cloud, const PrincipalAxes& axes,
    const GoodOptions& options) {
  if (absl::Status valid = ValidateGoodOptions(options); !valid.ok()) {
    return valid;
  }
  const size_t n = cloud.size();
  const int bins = options.bins;
  const int cells = bins * bins;

  // Reference frame exactly as the reference builds it: X = v_small × v_mid
  // (± the largest eigenvector), Y = v_mid, Z = X × Y.
  Eigen::Matrix3f frame;
  frame.col(0) = Eigen::Map<const Eigen::Vector3f>(axes.smallest.data());
  frame.col(1) = Eigen::Map<const Eigen::Vector3f>(axes.middle.data());
  frame.col(2) = frame.col(0).cross(frame.col(1));
  frame.col(0) = frame.col(2);
  frame.col(2) = frame.col(0).cross(frame.col(1));
  Eigen::Vector4f centroid(axes.centroid[0], axes.centroid[1],
                           axes.centroid[2], 1.0f);
  Eigen::Matrix4f p2w(Eigen::Matrix4f::Identity());
  p2w.block<3, 3>(0, 0) = frame.transpose();
  p2w.block<3, 1>(0, 3) = -1.f * (p2w.block<3, 3>(0, 0) * centroid.head<3>());

  // Pass 1: transform (PCL's SSE order: m0·x + (m1·y + (m2·z + t))), bounding
  // box and sign votes.
  Scratch& s = ThreadScratch();
  s.x.resize(n);
  s.y.resize(n);
  s.z.resize(n);
  float min[3], max[3];
  std::fill(min, min + 3, std::numeric_limits<float>::max());
  std::fill(max, max + 3, std::numeric_limits<float>::lowest());
  int x_positive = 0, x_negative = 0, y_positive = 0, y_negative = 0;
  const float t = options.sign_threshold;
  const float* p = cloud.xyz.data();
  float* out[3] = {s.x.data(), s.y.data(), s.z.data()};
  for (size_t i = 0; i < n; ++i) {
    const float px = p[3 * i], py = p[3 * i + 1], pz = p[3 * i + 2];
    for (int r = 0; r < 3; ++r) {
      const float v =
          p2w(r, 0) * px + (p2w(r, 1) * py + (p2w(r, 2) * pz + p2w(r, 3)));
      out[r][i] = v;
      min[r] = std::min(min[r], v);
      max[r] = std::max(max[r], v);
    }
    x_positive += out[0][i] > t;
    x_negative += out[0][i] < -t;
    y_positive += out[1][i] > t;
    y_negative += out[1][i] < -t;
  }

  float flip[3];
  if (options.sign_mode == SignMode::kReference) {
    const int margin = static_cast<int>(n / 10);
    const int sign = AxisSign(x_positive, x_negative, margin) *
                     AxisSign(y_positive, y_negative, margin);
    flip[0] = flip[1] = static_cast<float>(sign);
    flip[2] = 1;
  } else {
    flip[0] = static_cast<float>(AxisSign(x_positive, x_negative, 1));
    flip[1] = static_cast<float>(AxisSign(y_positive, y_negative, 1));
    flip[2] = flip[0] * flip[1];
  }

  GoodDescriptor result;
  float largest = 0;
  for (int r = 0; r < 3; ++r) {
    result.bbox_dimensions[r] = max[r] - min[r];
    largest = std::max(largest, result.bbox_dimensions[r]);
  }
  const double side = static_cast<double>(largest) + options.padding;
  const double half_side = side / 2;
  const double bin_size = side / bins;

  // Pass 2: one bin index per coordinate, shared by the two projections
  // that contain it.
  s.counts.assign(3 * cells, 0);
  uint32_t* yoz = s.counts.data();
  uint32_t* xoz = yoz + cells;
  uint32_t* xoy = xoz + cells;
  uint32_t totals[3] = {0, 0, 0};
  for (size_t i = 0; i < n; ++i) {
    const int bx = BinIndex(flip[0] * s.x[i], half_side, bin_size, bins);
    const int by = BinIndex(flip[1] * s.y[i], half_side, bin_size, bins);
    const int bz = BinIndex(flip[2] * s.z[i], half_side, bin_size, bins);
    if (by >= 0 && bz >= 0) ++yoz[by * bins + bz], ++totals[0];
    if (bx >= 0 && bz >= 0) ++xoz[bx * bins + bz], ++totals[1];
    if (bx >= 0 && by >= 0) ++xoy[bx * bins + by], ++totals[2];
  }

  // Normalize each projection, then order by entropy and variance.
  std::vector<float>& normalized = s.normalized;
  normalized.assign(3 * cells, 0.0f);
  float entropy[3];
  for (int k = 0; k < 3; ++k) {
    const uint32_t* c = s.counts.data() + k * cells;
    float* h = normalized.data() + k * cells;
    if (totals[k] != 0) {
      const float total = static_cast<float>(totals[k]);
      for (int i = 0; i < cells; ++i) h[i] = c[i] / total;
    }
    entropy[k] = Entropy(h, cells);
  }
  const int first = static_cast<int>(std::max_element(entropy, entropy + 3) -
                                      entropy);
  int second = first == 0 ? 1 : 0;
  int third = first == 2 ? 1 : 2;
  if (Variance(normalized.data() + second * cells, cells) >
      Variance(normalized.data() + third * cells, cells)) {
    std::swap(second, third);
  }
  result.order = {static_cast<Projection>(first),
                  static_cast<Projection>(second),
                  static_cast<Projection>(third)};
  result.histogram.resize(3 * cells);
  for (int k = 0; k < 3; ++k) {
    const int from = static_cast<int>(result.order[k]);
    std::copy_n(normalized.data() + from * cells, cells,
                result.histogram.data() + k * cells);
  }

  // The disambiguated frame (flips folded in) and the bounding box.
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) result.transform[4 * r + c] = flip[r] * p2w(r, c);
  }
  result.transform[12] = result.transform[13] = result.transform[14] = 0;
  result.transform[15] = 1;
  const Eigen::Vector3f mean_diag(0.5f * (max[0] + min[0]),
                                  0.5f * (max[1] + min[1]),
                                  0.5f * (max[2] + min[2]));
  const Eigen::Vector3f center = frame * mean_diag + centroid.head<3>();
  result.bbox_center = {center(0), center(1), center(2)};
  return result;
}

absl::StatusOr<GoodDescriptor> ComputeGoodDescriptor(
    const PointCloud& cloud, const GoodOptions& options) {
  if (absl::Status valid = ValidateGoodOptions(options); !valid.ok()) {
    return valid;
  }
  absl::StatusOr<PrincipalAxes> axes = ComputePrincipalAxes(cloud);
  if (!axes.ok()) return axes.status();
  return ComputeGoodDescriptor(cloud, *axes, options);
}

}  // namespace objmem
