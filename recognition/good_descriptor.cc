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
#include <cstring>
#include <limits>

#include "absl/strings/str_cat.h"
#include "recognition/cloud_validation.h"
#include "recognition/cpu_dispatch.h"

namespace objmem {
namespace {

struct Scratch {
  std::vector<float> x, y, z;
  std::vector<int> bx, by, bz;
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

// Pass 1, per point: p' = A·p + t in PCL's SSE order (m0·x + (m1·y + (m2·z +
// t))), written as three coordinate arrays.
OBJMEM_CPU_DISPATCH void TransformPoints(const float* __restrict p, size_t n,
                                         const float* __restrict m,
                                         float* __restrict x,
                                         float* __restrict y,
                                         float* __restrict z) {
  for (size_t i = 0; i < n; ++i) {
    const float px = p[3 * i], py = p[3 * i + 1], pz = p[3 * i + 2];
    x[i] = m[0] * px + (m[1] * py + (m[2] * pz + m[3]));
    y[i] = m[4] * px + (m[5] * py + (m[6] * pz + m[7]));
    z[i] = m[8] * px + (m[9] * py + (m[10] * pz + m[11]));
  }
}

struct AxisSummary {
  float min, max;
  int positive, negative;  // points beyond +threshold / below -threshold
};

// Min and max are exact in any order, so eight lanes run independently.
OBJMEM_CPU_DISPATCH AxisSummary SummarizeAxis(const float* v, size_t n,
                                              float threshold) {
  typedef float Lanes __attribute__((vector_size(32)));
  constexpr size_t kLanes = 8;
  Lanes lo, hi;
  for (size_t k = 0; k < kLanes; ++k) {
    lo[k] = std::numeric_limits<float>::max();
    hi[k] = std::numeric_limits<float>::lowest();
  }
  size_t i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    Lanes x;
    std::memcpy(&x, v + i, sizeof(x));
    lo = x < lo ? x : lo;
    hi = x > hi ? x : hi;
  }
  float min = lo[0], max = hi[0];
  for (size_t k = 1; k < kLanes; ++k) {
    min = std::min(min, lo[k]);
    max = std::max(max, hi[k]);
  }
  for (; i < n; ++i) {
    min = std::min(min, v[i]);
    max = std::max(max, v[i]);
  }
  int positive = 0, negative = 0;
  for (size_t j = 0; j < n; ++j) {
    positive += v[j] > threshold;
    negative += v[j] < -threshold;
  }
  return {min, max, positive, negative};
}

// Pass 2, per coordinate: its bin, or -1 outside [0, n). Mirrors the
// reference: the shifted coordinate is stored as float, divided in double
// and truncated (trunc(q) >= 0 holds for q > -1, trunc(q) < n for q < n).
OBJMEM_CPU_DISPATCH void BinCoordinates(const float* v, size_t n, float flip,
                                        double half_side, double bin_size,
                                        int bins, int* out) {
  const double upper = bins;
  for (size_t i = 0; i < n; ++i) {
    const double shifted = static_cast<float>(flip * v[i] + half_side);
    const double q = shifted / bin_size;
    out[i] = (q > -1.0 && q < upper) ? static_cast<int>(q) : -1;
  }
}

// The flat index of each point in each projection (YoZ (y, z), XoZ (x, z),
// XoY (x, y), each n×n row-major with the first coordinate as row, stacked),
// or `discard` when it falls outside.
OBJMEM_CPU_DISPATCH void FlattenBins(const int* __restrict bx,
                                     const int* __restrict by,
                                     const int* __restrict bz, size_t n,
                                     int bins, int discard, int* __restrict yoz,
                                     int* __restrict xoz, int* __restrict xoy) {
  const int cells = bins * bins;
  // Branch-free (bins are -1 when outside): the masks are all ones when
  // either coordinate is outside, so the loop vectorizes.
  for (size_t i = 0; i < n; ++i) {
    const int x = bx[i], y = by[i], z = bz[i];
    const int yz = (y | z) >> 31, xz = (x | z) >> 31, xy = (x | y) >> 31;
    yoz[i] = ((y * bins + z) & ~yz) | (discard & yz);
    xoz[i] = ((cells + x * bins + z) & ~xz) | (discard & xz);
    xoy[i] = ((2 * cells + x * bins + y) & ~xy) | (discard & xy);
  }
}

// The three projections' counts: YoZ (y, z), XoZ (x, z), XoY (x, y), each
// n×n row-major with the first coordinate as row. Consecutive points often
// fall into the same bin, so four interleaved copies of the counters break
// the store-to-load chain; integer counts sum exactly in any order.
void AccumulateProjections(const int* bx, const int* by, const int* bz,
                           size_t n, int bins, std::vector<uint32_t>& counts) {
  constexpr int kCopies = 4;
  const int cells = bins * bins;
  const int stride = 3 * cells + 1;  // the last slot collects discarded points
  thread_local std::vector<int> flat;
  flat.resize(3 * n);
  int* yoz = flat.data();
  int* xoz = yoz + n;
  int* xoy = xoz + n;
  FlattenBins(bx, by, bz, n, bins, 3 * cells, yoz, xoz, xoy);
  thread_local std::vector<uint32_t> copies;
  copies.assign(static_cast<size_t>(kCopies) * stride, 0);
  for (size_t i = 0; i < n; ++i) {
    uint32_t* c = copies.data() + (i % kCopies) * stride;
    ++c[yoz[i]];
    ++c[xoz[i]];
    ++c[xoy[i]];
  }
  counts.assign(3 * cells, 0);
  for (int k = 0; k < kCopies; ++k) {
    const uint32_t* c = copies.data() + k * stride;
    for (int i = 0; i < 3 * cells; ++i) counts[i] += c[i];
  }
}

// h = counts / their sum, in float as the reference divides; all zero when
// no point fell into the projection.
OBJMEM_CPU_DISPATCH void Normalize(const uint32_t* counts, int cells,
                                   float* h) {
  uint32_t total = 0;
  for (int i = 0; i < cells; ++i) total += counts[i];
  if (total == 0) return;
  const float divisor = static_cast<float>(total);
  for (int i = 0; i < cells; ++i)
    h[i] = static_cast<float>(counts[i]) / divisor;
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
// Empty bins add exactly +0 to either sum, so only the others are visited.
float Variance(const float* p, int size) {
  thread_local std::vector<int> occupied;
  occupied.clear();
  for (int i = 0; i < size; ++i) {
    if (p[i] != 0) occupied.push_back(i);
  }
  float mean = 0;
  for (int i : occupied) mean += static_cast<float>(i + 1) * p[i];
  float variance = 0;
  for (int i : occupied) {
    const float d = static_cast<float>(i + 1) - mean;
    variance = static_cast<float>(variance + static_cast<double>(d) * d * p[i]);
  }
  return variance;
}

// The six sums of PCL's covariance loop, one vector lane each: every lane
// runs the same sequence of float operations as PCL's scalar code, so the
// sums are bit-identical, but the six dependency chains advance together.
// Lanes: c00 += dx·dx, c01 += dy·dx, c02 += dz·dx, c11 += dy·dy,
// c12 += dy·dz, c22 += dz·dz.
OBJMEM_CPU_DISPATCH void AccumulateCovariance(const float* p, size_t n,
                                              float cx, float cy, float cz,
                                              float* out) {
  typedef float Lanes __attribute__((vector_size(32)));
  const Lanes center = {cx, cy, cz, 0, 0, 0, 0, 0};
  Lanes sum = {0, 0, 0, 0, 0, 0, 0, 0};
  for (size_t i = 0; i < n; ++i) {
    const Lanes point = {p[3 * i], p[3 * i + 1], p[3 * i + 2], 0, 0, 0, 0, 0};
    const Lanes d = point - center;
    sum += __builtin_shufflevector(d, d, 0, 1, 2, 1, 1, 2, 3, 3) *
           __builtin_shufflevector(d, d, 0, 0, 0, 1, 2, 2, 3, 3);
  }
  for (int k = 0; k < 6; ++k) out[k] = sum[k];
}

}  // namespace

std::string_view SignModeName(SignMode mode) {
  return mode == SignMode::kReference ? "reference" : "per_axis";
}

absl::StatusOr<SignMode> ParseSignMode(std::string_view name) {
  if (name == "reference") return SignMode::kReference;
  if (name == "per_axis") return SignMode::kPerAxis;
  return absl::InvalidArgumentError(
      absl::StrCat("sign mode '", std::string(name),
                   "' is unknown; expected reference or per_axis"));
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
  if (!(options.sign_threshold >= 0) ||
      !std::isfinite(options.sign_threshold)) {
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
  float c[6];
  AccumulateCovariance(p, n, cx, cy, cz, c);
  const float c00 = c[0], c01 = c[1], c02 = c[2], c11 = c[3], c12 = c[4],
              c22 = c[5];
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
  Eigen::Vector4f centroid(axes.centroid[0], axes.centroid[1], axes.centroid[2],
                           1.0f);
  Eigen::Matrix4f p2w(Eigen::Matrix4f::Identity());
  p2w.block<3, 3>(0, 0) = frame.transpose();
  p2w.block<3, 1>(0, 3) = -1.f * (p2w.block<3, 3>(0, 0) * centroid.head<3>());

  // Pass 1: transform, bounding box and sign votes.
  Scratch& s = ThreadScratch();
  s.x.resize(n);
  s.y.resize(n);
  s.z.resize(n);
  float m[12];
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) m[4 * r + c] = p2w(r, c);
  }
  TransformPoints(cloud.xyz.data(), n, m, s.x.data(), s.y.data(), s.z.data());
  const float t = options.sign_threshold;
  const AxisSummary axis[3] = {SummarizeAxis(s.x.data(), n, t),
                               SummarizeAxis(s.y.data(), n, t),
                               SummarizeAxis(s.z.data(), n, t)};
  const float min[3] = {axis[0].min, axis[1].min, axis[2].min};
  const float max[3] = {axis[0].max, axis[1].max, axis[2].max};
  const int x_positive = axis[0].positive, x_negative = axis[0].negative;
  const int y_positive = axis[1].positive, y_negative = axis[1].negative;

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

  // Pass 2: one bin index per coordinate, shared by the two projections
  // that contain it.
  s.bx.resize(n);
  s.by.resize(n);
  s.bz.resize(n);
  BinCoordinates(s.x.data(), n, flip[0], side / 2, side / bins, bins,
                 s.bx.data());
  BinCoordinates(s.y.data(), n, flip[1], side / 2, side / bins, bins,
                 s.by.data());
  BinCoordinates(s.z.data(), n, flip[2], side / 2, side / bins, bins,
                 s.bz.data());
  AccumulateProjections(s.bx.data(), s.by.data(), s.bz.data(), n, bins,
                        s.counts);
  const uint32_t* const yoz = s.counts.data();

  // Normalize each projection, then order by entropy and variance.
  std::vector<float>& normalized = s.normalized;
  normalized.assign(3 * cells, 0.0f);
  float entropy[3];
  for (int k = 0; k < 3; ++k) {
    float* h = normalized.data() + k * cells;
    Normalize(yoz + k * cells, cells, h);
    entropy[k] = Entropy(h, cells);
  }
  const int first =
      static_cast<int>(std::max_element(entropy, entropy + 3) - entropy);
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
    for (int c = 0; c < 4; ++c)
      result.transform[4 * r + c] = flip[r] * p2w(r, c);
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
