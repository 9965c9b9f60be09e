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
#include <array>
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
  std::vector<int> cells;  // each point's flat index in each projection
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

struct AxisSummary {
  float min, max;
  int positive, negative;  // points beyond +threshold / below -threshold
};

// Pass 1, per point: p' = A·p + t in PCL's SSE order (m0·x + (m1·y + (m2·z +
// t))), written as three coordinate arrays, with each axis' bounds and sign
// votes. Sixteen points at a time: min and max are exact in any order, and
// the votes are integers.
OBJMEM_CPU_DISPATCH void TransformPoints(const float* __restrict p, size_t n,
                                         const float* __restrict m,
                                         float threshold, float* __restrict x,
                                         float* __restrict y,
                                         float* __restrict z,
                                         AxisSummary* summary) {
  typedef float Lanes __attribute__((vector_size(64)));
  typedef int32_t Votes __attribute__((vector_size(64)));
  constexpr size_t kLanes = 16;
  Lanes lo[3], hi[3];
  Votes above[3] = {}, below[3] = {};  // -1 per vote
  for (int axis = 0; axis < 3; ++axis) {
    for (size_t k = 0; k < kLanes; ++k) {
      lo[axis][k] = std::numeric_limits<float>::max();
      hi[axis][k] = std::numeric_limits<float>::lowest();
    }
  }
  float* const out[3] = {x, y, z};
  size_t i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    Lanes a, b, c;
    std::memcpy(&a, p + 3 * i, sizeof(a));
    std::memcpy(&b, p + 3 * i + kLanes, sizeof(b));
    std::memcpy(&c, p + 3 * i + 2 * kLanes, sizeof(c));
    // De-interleave x y z x y z ... into three vectors.
    const Lanes ab_x = __builtin_shufflevector(a, b, 0, 3, 6, 9, 12, 15, 18, 21,
                                               24, 27, 30, 0, 0, 0, 0, 0);
    const Lanes ab_y = __builtin_shufflevector(a, b, 1, 4, 7, 10, 13, 16, 19,
                                               22, 25, 28, 31, 0, 0, 0, 0, 0);
    const Lanes ab_z = __builtin_shufflevector(a, b, 2, 5, 8, 11, 14, 17, 20,
                                               23, 26, 29, 0, 0, 0, 0, 0, 0);
    const Lanes px = __builtin_shufflevector(ab_x, c, 0, 1, 2, 3, 4, 5, 6, 7, 8,
                                             9, 10, 17, 20, 23, 26, 29);
    const Lanes py = __builtin_shufflevector(ab_y, c, 0, 1, 2, 3, 4, 5, 6, 7, 8,
                                             9, 10, 18, 21, 24, 27, 30);
    const Lanes pz = __builtin_shufflevector(ab_z, c, 0, 1, 2, 3, 4, 5, 6, 7, 8,
                                             9, 16, 19, 22, 25, 28, 31);
    for (int axis = 0; axis < 3; ++axis) {
      const float* r = m + 4 * axis;
      const Lanes v = r[0] * px + (r[1] * py + (r[2] * pz + r[3]));
      std::memcpy(out[axis] + i, &v, sizeof(v));
      lo[axis] = v < lo[axis] ? v : lo[axis];
      hi[axis] = v > hi[axis] ? v : hi[axis];
      above[axis] += v > threshold;
      below[axis] += v < -threshold;
    }
  }
  for (int axis = 0; axis < 3; ++axis) {
    AxisSummary& s = summary[axis];
    s = {lo[axis][0], hi[axis][0], 0, 0};
    for (size_t k = 0; k < kLanes; ++k) {
      s.min = std::min(s.min, lo[axis][k]);
      s.max = std::max(s.max, hi[axis][k]);
      s.positive -= above[axis][k];
      s.negative -= below[axis][k];
    }
  }
  for (; i < n; ++i) {
    const float px = p[3 * i], py = p[3 * i + 1], pz = p[3 * i + 2];
    for (int axis = 0; axis < 3; ++axis) {
      const float* r = m + 4 * axis;
      const float v = r[0] * px + (r[1] * py + (r[2] * pz + r[3]));
      out[axis][i] = v;
      AxisSummary& s = summary[axis];
      s.min = std::min(s.min, v);
      s.max = std::max(s.max, v);
      s.positive += v > threshold;
      s.negative += v < -threshold;
    }
  }
}

// Pass 2, per point: the bin of each coordinate, mirroring the reference
// (the shifted coordinate stored as float, divided in double, truncated;
// trunc(q) >= 0 holds for q > -1, trunc(q) < n for q < n), and from them the
// point's flat index in each projection (YoZ (y, z), XoZ (x, z), XoY (x, y),
// each n×n row-major with the first coordinate as row, stacked), or 3·n²
// when it falls outside that projection.
OBJMEM_CPU_DISPATCH void ProjectionCells(
    const float* __restrict x, const float* __restrict y,
    const float* __restrict z, size_t n, const float* flip, double half_side,
    double bin_size, int bins, int* __restrict yoz, int* __restrict xoz,
    int* __restrict xoy) {
  const double upper = bins;
  const int cells = bins * bins, discard = 3 * cells;
  const float fx = flip[0], fy = flip[1], fz = flip[2];
  const auto bin = [&](float v, float f) {
    const double shifted = static_cast<float>(f * v + half_side);
    const double q = shifted / bin_size;
    return (q > -1.0 && q < upper) ? static_cast<int>(q) : -1;
  };
  // Branch-free (bins are -1 outside): the masks are all ones when either
  // coordinate is outside, so the loop vectorizes.
  for (size_t i = 0; i < n; ++i) {
    const int bx = bin(x[i], fx), by = bin(y[i], fy), bz = bin(z[i], fz);
    const int yz = (by | bz) >> 31, xz = (bx | bz) >> 31, xy = (bx | by) >> 31;
    yoz[i] = ((by * bins + bz) & ~yz) | (discard & yz);
    xoz[i] = ((cells + bx * bins + bz) & ~xz) | (discard & xz);
    xoy[i] = ((2 * cells + bx * bins + by) & ~xy) | (discard & xy);
  }
}

// Zeros after the counts, for ProjectionMoments' blocks of sixteen.
constexpr int kCountsPadding = 15;

// The three projections' counts from the points' cells, followed by
// kCountsPadding zeros; the slot at 3·n² collects the discarded points and
// is cleared. Neighbouring points often share a cell, so the points are
// counted in four interleaved streams a quarter of the cloud apart: the
// increments that follow each other rarely wait on each other.
void AccumulateProjections(const int* yoz, const int* xoz, const int* xoy,
                           size_t n, int bins, std::vector<uint32_t>& counts) {
  const int cells = bins * bins;
  counts.assign(3 * cells + kCountsPadding, 0);
  uint32_t* c = counts.data();
  const size_t quarter = n / 4;
  for (size_t i = 0; i < quarter; ++i) {
    for (const int* cell : {yoz, xoz, xoy}) {
      ++c[cell[i]];
      ++c[cell[i + quarter]];
      ++c[cell[i + 2 * quarter]];
      ++c[cell[i + 3 * quarter]];
    }
  }
  for (size_t i = 4 * quarter; i < n; ++i) {
    ++c[yoz[i]];
    ++c[xoz[i]];
    ++c[xoy[i]];
  }
  c[3 * cells] = 0;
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

// The reference orders the projections by the float sums above (Entropy,
// Variance). The same quantities in double from the integer counts
// (ProjectionMoments) differ from those sums by their rounding only: at most
// about n·2^-24 relative for n occupied cells, plus the square of the float
// mean's error for the variance. So they decide the order unless two values
// lie within four times that bound of each other (0.25% of the restaurant
// views); only then are the float sums taken.
struct Moments {
  double entropy, mean, variance;
};

// Entropy (bits), mean and variance over bin indices 1..cells of one
// projection's distribution, from its counts, sixteen at a time: the moments
// as sums of integers in double (exact below 2^53), the entropy as
// log2 N − Σ c·log2 c / N, where log2 c < 32 is taken in float, within
// kLog2Error (twice the rounding of a float below 32): c = m·2^e with m in
// [√½, √2), and
// ln m = 2·atanh(s), s = (m − 1)/(m + 1) <= 0.172, by its series to s⁹ (the
// rest is below 1e-9; float rounding dominates). `counts` is read in blocks of
// sixteen, so up to fifteen values past the last cell must be readable (they
// are ignored).
constexpr double kLog2Error = 4e-6;

OBJMEM_CPU_DISPATCH Moments ProjectionMoments(const uint32_t* counts,
                                              int cells) {
  typedef float Floats __attribute__((vector_size(64)));
  typedef double Doubles __attribute__((vector_size(64)));
  typedef int32_t Integers __attribute__((vector_size(64)));
  typedef uint32_t Words __attribute__((vector_size(64)));
  const Integers lane = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15};
  Doubles total = {}, first = {}, second = {}, log_sum = {};
  for (int i = 0; i < cells; i += 16) {
    Words block;
    std::memcpy(&block, counts + i, sizeof(block));
    const Integers index = lane + i;
    block = index < cells ? block : 0;
    const Floats c = __builtin_convertvector(block, Floats);
    const Floats x = c > 0 ? c : c * 0 + 1;
    Words bits;
    std::memcpy(&bits, &x, sizeof(bits));
    Integers exponent = (Integers)(bits >> 23) - 127;
    bits = (bits & ((1u << 23) - 1)) | (127u << 23);
    Floats m;
    std::memcpy(&m, &bits, sizeof(m));
    const Integers high = m > 1.41421356f;  // -1 where true
    m = high ? 0.5f * m : m;
    exponent -= high;
    const Floats t = (m - 1) / (m + 1);
    const Floats t2 = t * t;
    const Floats ln =
        2 * t *
        (1 + t2 * (1.0f / 3 + t2 * (1.0f / 5 + t2 * (1.0f / 7 + t2 / 9))));
    const Floats term =
        c * (__builtin_convertvector(exponent, Floats) + ln * 1.44269504f);
    const Floats j = __builtin_convertvector(index + 1, Floats);
    const Doubles c_lo = __builtin_convertvector(
        __builtin_shufflevector(c, c, 0, 1, 2, 3, 4, 5, 6, 7), Doubles);
    const Doubles c_hi = __builtin_convertvector(
        __builtin_shufflevector(c, c, 8, 9, 10, 11, 12, 13, 14, 15), Doubles);
    const Doubles j_lo = __builtin_convertvector(
        __builtin_shufflevector(j, j, 0, 1, 2, 3, 4, 5, 6, 7), Doubles);
    const Doubles j_hi = __builtin_convertvector(
        __builtin_shufflevector(j, j, 8, 9, 10, 11, 12, 13, 14, 15), Doubles);
    total += c_lo + c_hi;
    first += j_lo * c_lo + j_hi * c_hi;
    second += j_lo * j_lo * c_lo + j_hi * j_hi * c_hi;
    log_sum +=
        __builtin_convertvector(
            __builtin_shufflevector(term, term, 0, 1, 2, 3, 4, 5, 6, 7),
            Doubles) +
        __builtin_convertvector(
            __builtin_shufflevector(term, term, 8, 9, 10, 11, 12, 13, 14, 15),
            Doubles);
  }
  double n = 0, sum_j = 0, sum_jj = 0, sum_log = 0;
  for (int k = 0; k < 8; ++k) {
    n += total[k];
    sum_j += first[k];
    sum_jj += second[k];
    sum_log += log_sum[k];
  }
  if (n == 0) return {0, 0, 0};
  const double mean = sum_j / n;
  return {std::log2(n) - sum_log / n, mean, sum_jj / n - mean * mean};
}

bool Decisive(double larger, double smaller, double tolerance, double slack) {
  return larger - smaller > tolerance * (larger + smaller) + slack;
}

// first: the highest-entropy projection (the first of equals); then the
// other two, the lower variance first (the second on equals), exactly as the
// reference's float sums order them.
std::array<int, 3> OrderProjections(const uint32_t* counts,
                                    const float* normalized, int cells) {
  Moments m[3];
  for (int k = 0; k < 3; ++k) {
    m[k] = ProjectionMoments(counts + k * cells, cells);
  }
  const double u = std::ldexp(1.0, -24);
  const double tolerance = 4 * (cells + 4) * u;
  int first = 0;
  for (int k = 1; k < 3; ++k) {
    if (m[k].entropy > m[first].entropy) first = k;
  }
  bool decided = true;
  for (int k = 0; k < 3; ++k) {
    if (k != first && !Decisive(m[first].entropy, m[k].entropy, tolerance,
                                1e-5 + 4 * kLog2Error)) {
      decided = false;
    }
  }
  if (!decided) {
    float entropy[3];
    for (int k = 0; k < 3; ++k) {
      entropy[k] = Entropy(normalized + k * cells, cells);
    }
    first = static_cast<int>(std::max_element(entropy, entropy + 3) - entropy);
  }
  int second = first == 0 ? 1 : 0;
  int third = first == 2 ? 1 : 2;
  const Moments& a = m[second];
  const Moments& b = m[third];
  const double mean_error = 2 * (cells + 1) * u * std::max(a.mean, b.mean);
  const double slack = 4 * mean_error * mean_error + 1e-12;
  bool swap;
  if (Decisive(a.variance, b.variance, tolerance, slack)) {
    swap = true;
  } else if (Decisive(b.variance, a.variance, tolerance, slack)) {
    swap = false;
  } else {
    swap = Variance(normalized + second * cells, cells) >
           Variance(normalized + third * cells, cells);
  }
  if (swap) std::swap(second, third);
  return {first, second, third};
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
    __builtin_prefetch(p + 3 * i + 768);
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

absl::StatusOr<PrincipalAxes> ComputeTableAlignedAxes(
    const PointCloud& cloud, const std::array<float, 3>& table_normal) {
  const Eigen::Vector3d up(table_normal[0], table_normal[1], table_normal[2]);
  const double length = up.norm();
  if (!std::isfinite(length) || length < 1e-9) {
    return absl::InvalidArgumentError(
        "table_normal must be a finite vector of length > 0");
  }
  const size_t n = cloud.size();
  if (n < kMinPoints) {
    return absl::InvalidArgumentError(absl::StrCat(
        "cloud has ", n, " points; at least ", kMinPoints, " are required"));
  }
  const Eigen::Vector3d z = up / length;
  // A basis (u, v) of the table's plane.
  const Eigen::Vector3d helper = std::abs(z.x()) < 0.9
                                     ? Eigen::Vector3d::UnitX()
                                     : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d u = z.cross(helper).normalized();
  const Eigen::Vector3d v = z.cross(u);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    centroid += Eigen::Vector3f(cloud.xyz.data() + 3 * i).cast<double>();
  }
  centroid /= static_cast<double>(n);
  Eigen::Matrix2d plane_covariance = Eigen::Matrix2d::Zero();
  double z_variance = 0;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d d =
        Eigen::Vector3f(cloud.xyz.data() + 3 * i).cast<double>() - centroid;
    const Eigen::Vector2d q(d.dot(u), d.dot(v));
    plane_covariance += q * q.transpose();
    z_variance += d.dot(z) * d.dot(z);
  }
  plane_covariance /= static_cast<double>(n);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(plane_covariance);
  const Eigen::Vector2d values = solver.eigenvalues();
  if (!(values(1) > 1e-12)) {
    return absl::InvalidArgumentError(
        "cloud leaves no direction on the table: its points are on one line "
        "along the table's normal");
  }
  const Eigen::Vector2d major = solver.eigenvectors().col(1);
  const Eigen::Vector3d x = (major(0) * u + major(1) * v).normalized();
  // ComputeGoodDescriptor builds X = smallest × middle and Z = X × middle
  // = -smallest: smallest = -z and middle = z × x give exactly (x, z × x, z).
  const Eigen::Vector3d smallest = -z;
  const Eigen::Vector3d middle = z.cross(x);
  PrincipalAxes axes;
  axes.eigenvalues = {static_cast<float>(z_variance / static_cast<double>(n)),
                      static_cast<float>(values(0)),
                      static_cast<float>(values(1))};
  for (int r = 0; r < 3; ++r) {
    axes.centroid[r] = static_cast<float>(centroid(r));
    axes.smallest[r] = static_cast<float>(smallest(r));
    axes.middle[r] = static_cast<float>(middle(r));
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
  AxisSummary axis[3];
  TransformPoints(cloud.xyz.data(), n, m, options.sign_threshold, s.x.data(),
                  s.y.data(), s.z.data(), axis);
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

  // Pass 2: each point's cell in each projection, then the counts.
  s.cells.resize(3 * n);
  int* const cell_yoz = s.cells.data();
  int* const cell_xoz = cell_yoz + n;
  int* const cell_xoy = cell_xoz + n;
  ProjectionCells(s.x.data(), s.y.data(), s.z.data(), n, flip, side / 2,
                  side / bins, bins, cell_yoz, cell_xoz, cell_xoy);
  AccumulateProjections(cell_yoz, cell_xoz, cell_xoy, n, bins, s.counts);
  const uint32_t* const yoz = s.counts.data();

  // Normalize each projection, then order by entropy and variance.
  std::vector<float>& normalized = s.normalized;
  normalized.assign(3 * cells, 0.0f);
  for (int k = 0; k < 3; ++k) {
    Normalize(yoz + k * cells, cells, normalized.data() + k * cells);
  }
  const auto [first, second, third] =
      OrderProjections(yoz, normalized.data(), cells);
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
