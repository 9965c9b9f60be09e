#ifndef OBJMEM_RECOGNITION_COLOR_DESCRIPTOR_H_
#define OBJMEM_RECOGNITION_COLOR_DESCRIPTOR_H_

// The colour part of a view: the paper's colour constancy (per_point) and
// four models beyond it (mean_color, histogram, uniform_histogram,
// noise_floor_histogram), each in RGB, YUV or HSV.

#include <array>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "cloud/point_cloud.h"
#include "recognition/distance_function.h"

namespace objmem {

// The colour spaces of the paper; kNone means shape only.
enum class ColorSpace { kNone, kRgb, kYuv, kHsv };

std::string_view ColorSpaceName(ColorSpace space);
absl::StatusOr<ColorSpace> ParseColorSpace(std::string_view name);

// How a view's points become its colour descriptor. R, G, B are the points'
// 8-bit values; YUV is the paper's matrix on them,
//   Y = 0.299 R + 0.587 G + 0.114 B,
//   U = −0.168 R − 0.331 G + 0.500 B + 128,
//   V = 0.500 R − 0.418 G − 0.0813 B + 128;
// HSV of one colour is the min/max formula: V = max, S = (max − min) / max
// (0 for black), H in degrees [0, 360) (0 for grey, where max = min).
enum class ColorModel {
  // The paper's text, three values averaged over the points:
  //  - rgb: mean R, G, B, each / 255, in [0, 1];
  //  - yuv: mean Y, U, V, each / 255, in [0, 1];
  //  - hsv: H, S, V of every point, averaged as numbers: H in [0, 360),
  //    S in [0, 1], V in [0, 255]. Hue is an angle, so a red object whose
  //    points sit around 0° and 360° averages to cyan, and near-black
  //    points add hue that is mostly noise.
  kPerPoint,
  // The mean R, G, B of the view, converted once: for rgb and yuv the same
  // values as kPerPoint (both conversions are linear); for hsv the H, S, V
  // of the mean colour (units as above), so hue is weighted by how colourful
  // each point is and red stays red.
  kMeanColor,
  // A joint histogram of the points' colours, bins[0]·bins[1]·bins[2]
  // values, each the fraction of the view's points in that cell (they sum
  // to 1); channel c's bin index is b_c, the cell (b0·bins[1] + b1)·bins[2]
  // + b2. Channels:
  //  - rgb: R, G, B; b = floor(value·n / 256), n bins of width 256/n;
  //  - yuv: Y, U, V as above; Y's b = floor(Y·n / 256), U's and V's bins of
  //    width 256/n centred on 128 + k·256/n (b = floor((value − 128)·n/256
  //    + 1/2) + floor(n/2), clamped to [0, n)), so that neutral colours
  //    (U = V = 128), the dark points of most views among them, share the
  //    middle bin rather than straddle an edge;
  //  - hsv: H, S, V with V's bin floor(V·n / 256), S's min(floor(S·n),
  //    n − 1), and H's bins n of width 360°/n centred on 0°, 360°/n, ...
  //    (b = floor((H + 180°/n) / (360°/n)) mod n), so a red object whose
  //    hues straddle 0°/360° fills one bin. A point in the lowest V bin is
  //    black whatever its hue and saturation (H and S bin 0), a point in the
  //    lowest S bin grey (H bin 0): near-black and grey points, whose hue is
  //    noise, do not spread over the hue bins. A channel given one bin is
  //    not used and makes no point black or grey (8x1x1 is hue alone).
  kHistogram,
  // The plain joint histogram of Swain and Ballard's colour indexing: the
  // same cells and values as kHistogram, but every channel's bins uniform
  // over its whole range and every cell its own (no black or grey cells,
  // nothing centred):
  //  - rgb: as kHistogram;
  //  - yuv: b = floor(value·n / 256) for Y, U and V, clamped to [0, n);
  //  - hsv: H's b = floor(H·n / 360°), S's min(floor(S·n), n − 1), V's
  //    floor(V·n / 256).
  // Dark and unsaturated points keep the cells their values fall in, which
  // is what tells black, grey and white objects apart.
  kUniformHistogram,
  // kUniformHistogram's cells, except for a point whose chroma, max − min of
  // its R, G, B, is at most kChromaNoiseFloor: its hue (and its chroma) is
  // the camera's noise, so it is neutral whatever its brightness:
  //  - hsv: H and S bin 0 (its V bin kept: black, greys and white stay
  //    apart);
  //  - yuv: U's and V's bins those of the neutral 128;
  //  - rgb: as the other histograms (RGB has no hue to drop).
  // Where kHistogram makes every dark point black and every point of S below
  // 1/n grey, this drops the hue only where noise could have made it: a
  // bright point keeps the uniform model's resolution, and a near-black one
  // (max ≤ kChromaNoiseFloor) is always neutral.
  kNoiseFloorHistogram,
};

// The chroma (max − min of a point's 8-bit R, G, B) below which
// kNoiseFloorHistogram takes a point's hue for noise: about 4σ of a camera
// with σ = 4 of 255 per channel, since the chroma of a truly neutral point
// seen with Gaussian noise σ is the range of three samples, below 4.1σ with
// probability 0.99. docs/RESULTS.md ("A colour model with the camera's
// noise floor") measures it against 8 to 32.
inline constexpr int kChromaNoiseFloor = 16;

// The models whose size is their bins': kHistogram, kUniformHistogram and
// kNoiseFloorHistogram.
bool IsColorHistogram(ColorModel model);

std::string_view ColorModelName(ColorModel model);
absl::StatusOr<ColorModel> ParseColorModel(std::string_view name);

inline constexpr int kMaxColorBins = 32;             // per channel
inline constexpr int kMaxColorHistogramSize = 4096;  // all channels

struct ColorOptions {
  ColorSpace space = ColorSpace::kNone;
  ColorModel model = ColorModel::kPerPoint;
  // A histogram model's bins per channel, in the space's channel order.
  std::array<int, 3> bins = {8, 8, 8};

  bool operator==(const ColorOptions&) const = default;
};

// "8" when the three are equal, else "8x4x4"; ParseColorBins reads both.
std::string ColorBinsName(const std::array<int, 3>& bins);
absl::StatusOr<std::array<int, 3>> ParseColorBins(std::string_view text);

// A short label: "none", "hsv per_point", "rgb histogram 8x4x4".
std::string ColorOptionsName(const ColorOptions& options);

// InvalidArgument naming the field and its limit: each histogram bin count
// in [1, kMaxColorBins], their product at most kMaxColorHistogramSize.
absl::Status ValidateColorOptions(const ColorOptions& options);

// Values in a view's colour descriptor: 0 for kNone, 3 for kPerPoint and
// kMeanColor, the product of the bins for the histograms.
int ColorDescriptorSize(const ColorOptions& options);

// InvalidArgument when the space is kNone, the options are invalid or the
// cloud has no colour (cloud.rgb empty: a colour model needs 3 colour bytes
// per point). The cloud must come from PrepareCloud.
absl::StatusOr<std::vector<float>> ComputeColorDescriptor(
    const PointCloud& cloud, const ColorOptions& options);

// The colour dissimilarity d_c of two descriptors of the same options:
//  - kPerPoint and kMeanColor in hsv: the paper's equation,
//    min(|ΔH|, 360 − |ΔH|) / 180 + |ΔS| + |ΔV| / 255  (in [0, 3]);
//  - kPerPoint and kMeanColor in rgb and yuv, and every histogram: the
//    given distance function on the values.
float ColorDissimilarity(std::span<const float> p, std::span<const float> q,
                         const ColorOptions& options,
                         DistanceFunction function);

// Whether ColorDissimilarity uses the paper's HSV equation: a mean colour
// in hsv, whose hue (the first value) is in degrees, [0, 360].
bool UsesHsvEquation(const ColorOptions& options);

}  // namespace objmem

#endif  // OBJMEM_RECOGNITION_COLOR_DESCRIPTOR_H_
