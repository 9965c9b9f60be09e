// The colour part of a view. kPerPoint is the paper's colour constancy
// (shared/paper, section "Proposed Approach"); kMeanColor and the three
// histograms are objmem's (docs/RESULTS.md, "Beyond the paper").
#include "recognition/color_descriptor.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "recognition/cpu_dispatch.h"

namespace objmem {
namespace {

using Color = std::array<float, 3>;

// The min/max formula's parts of a colour, shared by every HSV conversion:
// its maximum and its spread, and its hue as x = H·δ/60° in [0, 6δ) (0 for
// a grey). Branch-free (selections are arithmetic on 0/1 masks), so that the
// histogram kernels' loops vectorize. For 8-bit channels (int) or a mean
// colour (double).
template <typename T>
struct HsvParts {
  T max, delta, x;
};
template <typename T>
[[gnu::always_inline]] inline HsvParts<T> HsvPartsOf(T r, T g, T b) {
  const T max = std::max(r, std::max(g, b));
  const T min = std::min(r, std::min(g, b));
  const T delta = max - min;
  const int red = max == r;
  const int green = (max == g) & (1 - red);
  const int blue = 1 - red - green;
  const T numerator = red * (g - b) + green * (b - r) + blue * (r - g);
  // The textbook's fmod(·, 6) for a red maximum: |g − b| <= delta.
  T x = (2 * green + 4 * blue) * delta + numerator;
  x += (x < 0) * 6 * delta;
  return {max, delta, x};
}

// Hue (degrees), saturation [0, 1] and value of a colour: 8-bit channels
// (hue and saturation are ratios, so they are taken on the 8-bit values
// directly, in float: one division each, per point of every recognized
// cloud), or a mean colour in double.
template <typename T, typename Real>
Color ToHsv(T r, T g, T b) {
  const HsvParts<T> parts = HsvPartsOf(r, g, b);
  if (!(parts.delta > 0)) return {0.0f, 0.0f, static_cast<float>(parts.max)};
  const Real hue =
      60 * (static_cast<Real>(parts.x) / static_cast<Real>(parts.delta));
  return {static_cast<float>(hue),
          static_cast<float>(static_cast<Real>(parts.delta) /
                             static_cast<Real>(parts.max)),
          static_cast<float>(parts.max)};
}

std::array<double, 3> ToYuv(double r, double g, double b) {
  return {0.299 * r + 0.587 * g + 0.114 * b,
          -0.168 * r - 0.331 * g + 0.500 * b + 128,
          0.500 * r - 0.418 * g - 0.0813 * b + 128};
}

// floor(value·n / 256) in [0, n).
int ChannelBin(double value, int n) {
  return std::clamp(static_cast<int>(std::floor(value * n / 256)), 0, n - 1);
}

// A chroma channel's bin: width 256/n, centred on 128 + k·256/n.
int ChromaBin(double value, int n) {
  return std::clamp(
      static_cast<int>(std::floor((value - 128) * n / 256 + 0.5)) + n / 2, 0,
      n - 1);
}

// How a histogram model bins a colour's channels (see the header).
enum class Binning { kCentred, kUniform, kNoiseFloor };

// A histogram model's binning (the other models bin nothing).
Binning BinningOf(ColorModel model) {
  switch (model) {
    case ColorModel::kUniformHistogram:
      return Binning::kUniform;
    case ColorModel::kNoiseFloorHistogram:
      return Binning::kNoiseFloor;
    case ColorModel::kHistogram:
    case ColorModel::kPerPoint:
    case ColorModel::kMeanColor:
      return Binning::kCentred;
  }
  return Binning::kCentred;
}

// One point's HSV histogram cell (see the header): kUniform's hue bins from
// 0°, every cell its own; kNoiseFloor's the same, but neutral (H and S bin
// 0) at chroma up to kChromaNoiseFloor; kCentred's hue bins centred on 0°
// and the lowest V and S bins black and grey. The quotients are taken in
// float: their numerators and denominators are integers below 2^17, so a
// quotient that is not whole lies at least 1/3060 from the next integer, far
// beyond float's rounding, and the floors are exact.
template <Binning binning>
[[gnu::always_inline]] inline int HsvCell(int r, int g, int b, int nh, int ns,
                                          int nv) {
  const HsvParts<int> parts = HsvPartsOf(r, g, b);
  const int delta = parts.delta;
  const int v = (parts.max * nv) >> 8;
  const int s =
      std::min(static_cast<int>(static_cast<float>(delta * ns) /
                                static_cast<float>(std::max(parts.max, 1))),
               ns - 1);
  if constexpr (binning != Binning::kCentred) {
    const int h = static_cast<int>(static_cast<float>(nh * parts.x) /
                                   static_cast<float>(6 * std::max(delta, 1)));
    if constexpr (binning == Binning::kUniform) {
      return (h * ns + s) * nv + v;
    } else {
      const int chromatic = delta > kChromaNoiseFloor;
      return (h * ns + s) * chromatic * nv + v;
    }
  } else {
    int h = static_cast<int>(static_cast<float>(2 * nh * parts.x + 6 * delta) /
                             static_cast<float>(12 * std::max(delta, 1)));
    h -= (h >= nh) * nh;  // below nh + 1/2: the bin centred on 360°
    // Black (lowest V bin) and grey (lowest S bin) points have no hue; a
    // channel with one bin is not used, so it makes no point black or grey.
    const int lit = (v > 0) | (nv == 1);
    const int colourful = lit & ((s > 0) | (ns == 1));
    return (h * colourful * ns + s * lit) * nv + v;
  }
}

template <Binning binning>
[[gnu::always_inline]] inline void HsvCellsOf(const uint8_t* __restrict rgb,
                                              size_t points,
                                              const std::array<int, 3>& bins,
                                              int* __restrict cells) {
  const int nh = bins[0], ns = bins[1], nv = bins[2];
  for (size_t i = 0; i < points; ++i) {
    cells[i] = HsvCell<binning>(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2], nh,
                                ns, nv);
  }
}

// Each point's cell, in loops that vectorize: one loop per binning, each
// with its binning a constant.
OBJMEM_CPU_DISPATCH void HsvCells(const uint8_t* __restrict rgb, size_t points,
                                  const std::array<int, 3>& bins,
                                  Binning binning, int* __restrict cells) {
  switch (binning) {
    case Binning::kCentred:
      return HsvCellsOf<Binning::kCentred>(rgb, points, bins, cells);
    case Binning::kUniform:
      return HsvCellsOf<Binning::kUniform>(rgb, points, bins, cells);
    case Binning::kNoiseFloor:
      return HsvCellsOf<Binning::kNoiseFloor>(rgb, points, bins, cells);
  }
}

OBJMEM_CPU_DISPATCH void RgbCells(const uint8_t* __restrict rgb, size_t points,
                                  const std::array<int, 3>& bins,
                                  int* __restrict cells) {
  const int n0 = bins[0], n1 = bins[1], n2 = bins[2];
  for (size_t i = 0; i < points; ++i) {
    cells[i] =
        (((rgb[3 * i] * n0) >> 8) * n1 + ((rgb[3 * i + 1] * n1) >> 8)) * n2 +
        ((rgb[3 * i + 2] * n2) >> 8);
  }
}

// kCentred: U and V centred on 128; else binned as Y is, and with
// kNoiseFloor a point of chroma up to kChromaNoiseFloor in the bins of 128.
OBJMEM_CPU_DISPATCH void YuvCells(const uint8_t* __restrict rgb, size_t points,
                                  const std::array<int, 3>& bins,
                                  Binning binning, int* __restrict cells) {
  const int n0 = bins[0], n1 = bins[1], n2 = bins[2];
  const auto chroma = binning == Binning::kCentred ? ChromaBin : ChannelBin;
  const int neutral = ChannelBin(128, n1) * n2 + ChannelBin(128, n2);
  for (size_t i = 0; i < points; ++i) {
    const int r = rgb[3 * i], g = rgb[3 * i + 1], b = rgb[3 * i + 2];
    const std::array<double, 3> yuv = ToYuv(r, g, b);
    const int y = ChannelBin(yuv[0], n0) * n1 * n2;
    if (binning == Binning::kNoiseFloor &&
        std::max({r, g, b}) - std::min({r, g, b}) <= kChromaNoiseFloor) {
      cells[i] = y + neutral;
    } else {
      cells[i] = y + chroma(yuv[1], n1) * n2 + chroma(yuv[2], n2);
    }
  }
}

std::vector<float> ColorHistogram(const PointCloud& cloud,
                                  const ColorOptions& options) {
  const std::array<int, 3>& n = options.bins;
  const size_t points = cloud.size();
  const Binning binning = BinningOf(options.model);
  thread_local std::vector<int> cells;
  cells.resize(points);
  switch (options.space) {
    case ColorSpace::kRgb:
      RgbCells(cloud.rgb.data(), points, n, cells.data());
      break;
    case ColorSpace::kYuv:
      YuvCells(cloud.rgb.data(), points, n, binning, cells.data());
      break;
    case ColorSpace::kHsv:
      HsvCells(cloud.rgb.data(), points, n, binning, cells.data());
      break;
    case ColorSpace::kNone:
      break;
  }
  // Most points of a view share a few cells (its dark ones above all), so
  // one counter array would make every increment wait on the last: eight
  // copies, each counting every eighth point, are summed at the end.
  // Integer counts: exact in any order.
  constexpr size_t kCopies = 8;
  const size_t size = static_cast<size_t>(n[0]) * n[1] * n[2];
  thread_local std::vector<uint32_t> copies;
  copies.assign(kCopies * size, 0);
  const int* cell = cells.data();
  size_t i = 0;
  for (; i + kCopies <= points; i += kCopies) {
    for (size_t k = 0; k < kCopies; ++k) ++copies[k * size + cell[i + k]];
  }
  for (; i < points; ++i) ++copies[cell[i]];
  std::vector<uint32_t> counts(copies.begin(), copies.begin() + size);
  for (size_t k = 1; k < kCopies; ++k) {
    for (size_t c = 0; c < size; ++c) counts[c] += copies[k * size + c];
  }
  std::vector<float> histogram(counts.size());
  const float total = static_cast<float>(points);
  for (size_t c = 0; c < counts.size(); ++c) {
    histogram[c] = static_cast<float>(counts[c]) / total;
  }
  return histogram;
}

inline float HsvDissimilarity(const float* p, const float* q) {
  const float dh = std::fabs(q[0] - p[0]);
  return std::min(dh, 360.0f - dh) / 180.0f + std::fabs(q[1] - p[1]) +
         std::fabs(q[2] - p[2]) / 255.0f;
}

}  // namespace

bool UsesHsvEquation(const ColorOptions& options) {
  return options.space == ColorSpace::kHsv && !IsColorHistogram(options.model);
}

bool IsColorHistogram(ColorModel model) {
  return model == ColorModel::kHistogram ||
         model == ColorModel::kUniformHistogram ||
         model == ColorModel::kNoiseFloorHistogram;
}

std::string_view ColorSpaceName(ColorSpace space) {
  switch (space) {
    case ColorSpace::kNone:
      return "none";
    case ColorSpace::kRgb:
      return "rgb";
    case ColorSpace::kYuv:
      return "yuv";
    case ColorSpace::kHsv:
      return "hsv";
  }
  return "?";
}

absl::StatusOr<ColorSpace> ParseColorSpace(std::string_view name) {
  for (ColorSpace space : {ColorSpace::kNone, ColorSpace::kRgb,
                           ColorSpace::kYuv, ColorSpace::kHsv}) {
    if (ColorSpaceName(space) == name) return space;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("color space '", std::string(name),
                   "' is unknown; expected none, rgb, yuv or hsv"));
}

std::string_view ColorModelName(ColorModel model) {
  switch (model) {
    case ColorModel::kPerPoint:
      return "per_point";
    case ColorModel::kMeanColor:
      return "mean_color";
    case ColorModel::kHistogram:
      return "histogram";
    case ColorModel::kUniformHistogram:
      return "uniform_histogram";
    case ColorModel::kNoiseFloorHistogram:
      return "noise_floor_histogram";
  }
  return "?";
}

absl::StatusOr<ColorModel> ParseColorModel(std::string_view name) {
  for (ColorModel model :
       {ColorModel::kPerPoint, ColorModel::kMeanColor, ColorModel::kHistogram,
        ColorModel::kUniformHistogram, ColorModel::kNoiseFloorHistogram}) {
    if (ColorModelName(model) == name) return model;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("color model '", std::string(name),
                   "' is unknown; expected per_point, mean_color, histogram, "
                   "uniform_histogram or noise_floor_histogram"));
}

std::string ColorBinsName(const std::array<int, 3>& bins) {
  if (bins[0] == bins[1] && bins[1] == bins[2]) return absl::StrCat(bins[0]);
  return absl::StrCat(bins[0], "x", bins[1], "x", bins[2]);
}

absl::StatusOr<std::array<int, 3>> ParseColorBins(std::string_view text) {
  const std::vector<std::string> parts =
      absl::StrSplit(absl::string_view(text.data(), text.size()), 'x');
  std::array<int, 3> bins;
  const auto bad = [&] {
    return absl::InvalidArgumentError(
        absl::StrCat("color bins '", std::string(text),
                     "' are malformed; expected N or NxNxN, e.g. 8 or 8x4x4"));
  };
  if (parts.size() != 1 && parts.size() != 3) return bad();
  for (size_t c = 0; c < 3; ++c) {
    if (!absl::SimpleAtoi(parts[parts.size() == 1 ? 0 : c], &bins[c])) {
      return bad();
    }
  }
  return bins;
}

std::string ColorOptionsName(const ColorOptions& options) {
  std::string name(ColorSpaceName(options.space));
  if (options.space == ColorSpace::kNone) return name;
  absl::StrAppend(&name, " ", std::string(ColorModelName(options.model)));
  if (IsColorHistogram(options.model)) {
    absl::StrAppend(&name, " ", ColorBinsName(options.bins));
  }
  return name;
}

absl::Status ValidateColorOptions(const ColorOptions& options) {
  if (!IsColorHistogram(options.model)) return absl::OkStatus();
  for (int bins : options.bins) {
    if (bins < 1 || bins > kMaxColorBins) {
      return absl::InvalidArgumentError(absl::StrCat(
          "color_bins is ", ColorBinsName(options.bins),
          "; each channel's bins must be in [1, ", kMaxColorBins, "]"));
    }
  }
  if (options.bins[0] * options.bins[1] * options.bins[2] >
      kMaxColorHistogramSize) {
    return absl::InvalidArgumentError(absl::StrCat(
        "color_bins is ", ColorBinsName(options.bins), "; the histogram has ",
        options.bins[0] * options.bins[1] * options.bins[2],
        " values, at most ", kMaxColorHistogramSize, " are allowed"));
  }
  return absl::OkStatus();
}

int ColorDescriptorSize(const ColorOptions& options) {
  if (options.space == ColorSpace::kNone) return 0;
  if (!IsColorHistogram(options.model)) return 3;
  return options.bins[0] * options.bins[1] * options.bins[2];
}

absl::StatusOr<std::vector<float>> ComputeColorDescriptor(
    const PointCloud& cloud, const ColorOptions& options) {
  if (options.space == ColorSpace::kNone) {
    return absl::InvalidArgumentError(
        "color space is none; there is no colour descriptor to compute");
  }
  if (absl::Status valid = ValidateColorOptions(options); !valid.ok()) {
    return valid;
  }
  if (!cloud.has_color()) {
    return absl::InvalidArgumentError(
        absl::StrCat("cloud.rgb is empty but color space ",
                     std::string(ColorSpaceName(options.space)),
                     " is configured; send 3 colour bytes per point"));
  }
  if (IsColorHistogram(options.model)) {
    return ColorHistogram(cloud, options);
  }
  const size_t n = cloud.size();
  const uint8_t* rgb = cloud.rgb.data();
  double sum[3] = {0, 0, 0};
  if (options.space == ColorSpace::kHsv &&
      options.model == ColorModel::kPerPoint) {
    for (size_t i = 0; i < n; ++i) {
      const Color hsv =
          ToHsv<int, float>(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]);
      for (int c = 0; c < 3; ++c) sum[c] += hsv[c];
    }
    return std::vector<float>{static_cast<float>(sum[0] / n),
                              static_cast<float>(sum[1] / n),
                              static_cast<float>(sum[2] / n)};
  }
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) sum[c] += rgb[3 * i + c];
  }
  const double r = sum[0] / n, g = sum[1] / n, b = sum[2] / n;
  if (options.space == ColorSpace::kHsv) {  // kMeanColor
    const Color hsv = ToHsv<double, double>(r, g, b);
    return std::vector<float>(hsv.begin(), hsv.end());
  }
  // YUV is linear: converting the mean equals averaging the converted points.
  const std::array<double, 3> mean = options.space == ColorSpace::kRgb
                                         ? std::array<double, 3>{r, g, b}
                                         : ToYuv(r, g, b);
  return std::vector<float>{static_cast<float>(mean[0] / 255),
                            static_cast<float>(mean[1] / 255),
                            static_cast<float>(mean[2] / 255)};
}

float ColorDissimilarity(std::span<const float> p, std::span<const float> q,
                         const ColorOptions& options,
                         DistanceFunction function) {
  if (UsesHsvEquation(options)) return HsvDissimilarity(p.data(), q.data());
  return Distance(function, p, q);
}

}  // namespace objmem
