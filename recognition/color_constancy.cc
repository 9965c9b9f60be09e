// Colour constancy as in the paper (shared/paper, section "Proposed
// Approach"): the average colour of a view in RGB, YUV or HSV.
#include "recognition/color_constancy.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"

namespace objmem {
namespace {

// Hue (degrees), saturation [0, 1] and value [0, 255] of one 8-bit colour,
// by the min/max formula. Hue and saturation are ratios, so they are taken
// on the 8-bit values directly (no division by 255 first): one division
// each, per point of every recognized cloud.
Color ToHsv(int r, int g, int b) {
  const int max = std::max({r, g, b});
  const int min = std::min({r, g, b});
  const int delta = max - min;
  if (delta == 0) return {0.0f, 0.0f, static_cast<float>(max)};
  // The textbook's fmod(·, 6) for a red maximum is the identity here:
  // |g − b| <= delta.
  const int sextant = max == r ? 0 : max == g ? 2 : 4;
  const int numerator = max == r ? g - b : max == g ? b - r : r - g;
  float hue =
      60.0f * (static_cast<float>(numerator) / static_cast<float>(delta) +
               static_cast<float>(sextant));
  if (hue < 0) hue += 360.0f;
  return {hue, static_cast<float>(delta) / static_cast<float>(max),
          static_cast<float>(max)};
}

}  // namespace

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

absl::StatusOr<Color> ComputeColorConstancy(const PointCloud& cloud,
                                            ColorSpace space) {
  if (space == ColorSpace::kNone) {
    return absl::InvalidArgumentError(
        "color space is none; there is no colour constancy to compute");
  }
  if (!cloud.has_color()) {
    return absl::InvalidArgumentError(
        absl::StrCat("cloud.rgb is empty but color space ",
                     std::string(ColorSpaceName(space)),
                     " is configured; send 3 colour bytes per point"));
  }
  const size_t n = cloud.size();
  const uint8_t* rgb = cloud.rgb.data();
  double sum[3] = {0, 0, 0};
  if (space == ColorSpace::kHsv) {
    for (size_t i = 0; i < n; ++i) {
      const Color hsv = ToHsv(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]);
      for (int c = 0; c < 3; ++c) sum[c] += hsv[c];
    }
    return Color{static_cast<float>(sum[0] / n), static_cast<float>(sum[1] / n),
                 static_cast<float>(sum[2] / n)};
  }
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) sum[c] += rgb[3 * i + c];
  }
  const double r = sum[0] / n, g = sum[1] / n, b = sum[2] / n;
  if (space == ColorSpace::kRgb) {
    return Color{static_cast<float>(r / 255), static_cast<float>(g / 255),
                 static_cast<float>(b / 255)};
  }
  // The paper's YUV matrix; the transform is linear, so converting the mean
  // equals averaging the converted points.
  const double y = 0.299 * r + 0.587 * g + 0.114 * b;
  const double u = -0.168 * r - 0.331 * g + 0.500 * b + 128;
  const double v = 0.500 * r - 0.418 * g - 0.0813 * b + 128;
  return Color{static_cast<float>(y / 255), static_cast<float>(u / 255),
               static_cast<float>(v / 255)};
}

namespace {

inline float HsvDissimilarity(const Color& p, const Color& q) {
  const float dh = std::fabs(q[0] - p[0]);
  return std::min(dh, 360.0f - dh) / 180.0f + std::fabs(q[1] - p[1]) +
         std::fabs(q[2] - p[2]) / 255.0f;
}

}  // namespace

float ColorDissimilarity(const Color& p, const Color& q, ColorSpace space,
                         DistanceFunction function) {
  if (space == ColorSpace::kHsv) return HsvDissimilarity(p, q);
  return Distance(function, p, q);
}

void ColorDissimilarities(const Color& p, std::span<const Color> qs,
                          ColorSpace space, DistanceFunction function,
                          float* out) {
  if (space == ColorSpace::kHsv) {
    for (size_t i = 0; i < qs.size(); ++i) out[i] = HsvDissimilarity(p, qs[i]);
    return;
  }
  for (size_t i = 0; i < qs.size(); ++i) out[i] = Distance(function, p, qs[i]);
}

}  // namespace objmem
