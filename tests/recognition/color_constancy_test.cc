#include "recognition/color_constancy.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "recognition/recognition_options.h"
#include "recognition/weighted_distance.h"

namespace objmem {
namespace {

PointCloud CloudOfColors(std::vector<uint8_t> rgb) {
  PointCloud cloud;
  cloud.rgb = std::move(rgb);
  cloud.xyz.assign(cloud.rgb.size(), 0.0f);
  return cloud;
}

TEST(ColorConstancyTest, RgbIsTheNormalizedMean) {
  const PointCloud cloud = CloudOfColors({255, 0, 0, 0, 0, 255});
  absl::StatusOr<Color> rgb = ComputeColorConstancy(cloud, ColorSpace::kRgb);
  ASSERT_TRUE(rgb.ok());
  EXPECT_FLOAT_EQ((*rgb)[0], 0.5f);
  EXPECT_FLOAT_EQ((*rgb)[1], 0.0f);
  EXPECT_FLOAT_EQ((*rgb)[2], 0.5f);
}

TEST(ColorConstancyTest, YuvUsesThePapersMatrixAndOffsets) {
  const PointCloud cloud = CloudOfColors({100, 100, 100});
  absl::StatusOr<Color> yuv = ComputeColorConstancy(cloud, ColorSpace::kYuv);
  ASSERT_TRUE(yuv.ok());
  // Y = (0.299 + 0.587 + 0.114)·100; U = (−0.168 − 0.331 + 0.5)·100 + 128;
  // V = (0.5 − 0.418 − 0.0813)·100 + 128.
  EXPECT_NEAR((*yuv)[0], 100.0 / 255, 1e-6);
  EXPECT_NEAR((*yuv)[1], 128.1 / 255, 1e-6);
  EXPECT_NEAR((*yuv)[2], 128.07 / 255, 1e-6);
}

TEST(ColorConstancyTest, HsvAveragesPerPointConversions) {
  // Red (H 0, S 1, V 255) and blue (H 240, S 1, V 255).
  const PointCloud cloud = CloudOfColors({255, 0, 0, 0, 0, 255});
  absl::StatusOr<Color> hsv = ComputeColorConstancy(cloud, ColorSpace::kHsv);
  ASSERT_TRUE(hsv.ok());
  EXPECT_FLOAT_EQ((*hsv)[0], 120.0f);
  EXPECT_FLOAT_EQ((*hsv)[1], 1.0f);
  EXPECT_FLOAT_EQ((*hsv)[2], 255.0f);
  // Grey has no hue and no saturation; V = 128.
  absl::StatusOr<Color> grey =
      ComputeColorConstancy(CloudOfColors({128, 128, 128}), ColorSpace::kHsv);
  ASSERT_TRUE(grey.ok());
  EXPECT_FLOAT_EQ((*grey)[0], 0.0f);
  EXPECT_FLOAT_EQ((*grey)[1], 0.0f);
  EXPECT_FLOAT_EQ((*grey)[2], 128.0f);
  // Green, then a magenta-ish red whose raw hue is negative.
  absl::StatusOr<Color> green =
      ComputeColorConstancy(CloudOfColors({0, 255, 0}), ColorSpace::kHsv);
  EXPECT_FLOAT_EQ((*green)[0], 120.0f);
  absl::StatusOr<Color> rose =
      ComputeColorConstancy(CloudOfColors({255, 0, 255}), ColorSpace::kHsv);
  EXPECT_FLOAT_EQ((*rose)[0], 300.0f);
}

// The per-point conversion agrees with the textbook formula (normalized
// RGB, fmod for a red maximum), computed in double, across the colour cube.
TEST(ColorConstancyTest, HsvMatchesTheTextbookAcrossTheCube) {
  for (int r = 0; r < 256; r += 5) {
    for (int g = 0; g < 256; g += 3) {
      for (int b = 0; b < 256; b += 7) {
        const double R = r / 255.0, G = g / 255.0, B = b / 255.0;
        const double max = std::max({R, G, B}), min = std::min({R, G, B});
        const double delta = max - min;
        double hue = 0;
        if (delta > 0) {
          hue = max == R   ? 60 * std::fmod((G - B) / delta, 6.0)
                : max == G ? 60 * ((B - R) / delta + 2)
                           : 60 * ((R - G) / delta + 4);
          if (hue < 0) hue += 360;
        }
        const Color hsv = *ComputeColorConstancy(
            CloudOfColors({static_cast<uint8_t>(r), static_cast<uint8_t>(g),
                           static_cast<uint8_t>(b)}),
            ColorSpace::kHsv);
        ASSERT_NEAR(hsv[0], hue, 1e-3) << r << " " << g << " " << b;
        ASSERT_NEAR(hsv[1], max > 0 ? delta / max : 0, 1e-6);
        ASSERT_NEAR(hsv[2], max * 255, 1e-4);
      }
    }
  }
}

TEST(ColorConstancyTest, MissingColourIsAnError) {
  PointCloud cloud;
  cloud.xyz.assign(30, 0.0f);
  absl::StatusOr<Color> color = ComputeColorConstancy(cloud, ColorSpace::kHsv);
  EXPECT_EQ(color.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(color.status().message().find("rgb is empty"), std::string::npos);
  EXPECT_FALSE(
      ComputeColorConstancy(CloudOfColors({1, 2, 3}), ColorSpace::kNone).ok());
}

TEST(ColorConstancyTest, HsvDissimilarityIsThePapersEquation) {
  // Hue wraps: 350° and 10° are 20° apart.
  const Color a = {350.0f, 0.5f, 100.0f};
  const Color b = {10.0f, 0.25f, 151.0f};
  EXPECT_NEAR(
      ColorDissimilarity(a, b, ColorSpace::kHsv, DistanceFunction::kEuclidean),
      20.0 / 180 + 0.25 + 51.0 / 255, 1e-6);
  EXPECT_FLOAT_EQ(
      ColorDissimilarity(a, a, ColorSpace::kHsv, DistanceFunction::kManhattan),
      0.0f);
  // The largest possible: opposite hues, full saturation and value apart.
  EXPECT_NEAR(ColorDissimilarity({0, 0, 0}, {180, 1, 255}, ColorSpace::kHsv,
                                 DistanceFunction::kManhattan),
              3.0, 1e-6);
}

TEST(ColorConstancyTest, RgbAndYuvUseTheSelectedDistance) {
  const Color a = {0.1f, 0.2f, 0.3f};
  const Color b = {0.4f, 0.2f, 0.7f};
  EXPECT_NEAR(
      ColorDissimilarity(a, b, ColorSpace::kRgb, DistanceFunction::kManhattan),
      0.7, 1e-6);
  EXPECT_NEAR(
      ColorDissimilarity(a, b, ColorSpace::kYuv, DistanceFunction::kEuclidean),
      0.5, 1e-6);
}

TEST(WeightedDistanceTest, MixesShapeAndColourByWeight) {
  const std::vector<float> p = {1.0f, 0.0f};
  const std::vector<float> q = {0.0f, 1.0f};  // Manhattan 2
  const Color cp = {0.0f, 0.0f, 0.0f};
  const Color cq = {0.5f, 0.0f, 0.0f};  // Manhattan 0.5
  RecognitionOptions options;
  options.color_space = ColorSpace::kRgb;
  options.color_weight = 0.0f;
  EXPECT_FLOAT_EQ(WeightedDistance(p, cp, q, cq, options), 2.0f);
  options.color_weight = 1.0f;
  EXPECT_FLOAT_EQ(WeightedDistance(p, cp, q, cq, options), 0.5f);
  options.color_weight = 0.9f;
  EXPECT_NEAR(WeightedDistance(p, cp, q, cq, options), 0.1 * 2 + 0.9 * 0.5,
              1e-6);
  // w = 1 ignores an infinite shape distance.
  options.distance = DistanceFunction::kBhattacharyya;
  options.color_space = ColorSpace::kHsv;
  options.color_weight = 1.0f;
  EXPECT_TRUE(std::isfinite(WeightedDistance(p, cp, q, cq, options)));
}

TEST(WeightedDistanceTest, WeightOutsideUnitIntervalIsRejected) {
  RecognitionOptions options;
  options.color_space = ColorSpace::kHsv;
  for (float w : {-0.1f, 1.01f, std::nanf("")}) {
    options.color_weight = w;
    absl::Status status = ValidateRecognitionOptions(options);
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << w;
    EXPECT_NE(status.message().find("color_weight"), std::string::npos);
  }
  options.color_weight = 0.5f;
  EXPECT_TRUE(ValidateRecognitionOptions(options).ok());
  options.color_space = ColorSpace::kNone;
  EXPECT_FALSE(ValidateRecognitionOptions(options).ok());
}

}  // namespace
}  // namespace objmem
