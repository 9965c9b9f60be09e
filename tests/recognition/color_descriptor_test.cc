#include "recognition/color_descriptor.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <random>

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

// `copies` points of each colour in turn.
PointCloud Repeated(const std::vector<std::array<uint8_t, 3>>& colors,
                    int copies) {
  std::vector<uint8_t> rgb;
  for (const std::array<uint8_t, 3>& c : colors) {
    for (int i = 0; i < copies; ++i) rgb.insert(rgb.end(), c.begin(), c.end());
  }
  return CloudOfColors(std::move(rgb));
}

ColorOptions Options(ColorSpace space, ColorModel model = ColorModel::kPerPoint,
                     std::array<int, 3> bins = {8, 8, 8}) {
  ColorOptions options;
  options.space = space;
  options.model = model;
  options.bins = bins;
  return options;
}

using Values = std::vector<float>;

Values Describe(const PointCloud& cloud, const ColorOptions& options) {
  absl::StatusOr<Values> values = ComputeColorDescriptor(cloud, options);
  EXPECT_TRUE(values.ok()) << values.status();
  return values.ok() ? *values : Values{};
}

// The cells of a histogram that are not zero, and their values.
std::map<int, float> Occupied(const Values& histogram) {
  std::map<int, float> cells;
  for (size_t c = 0; c < histogram.size(); ++c) {
    if (histogram[c] != 0) cells[static_cast<int>(c)] = histogram[c];
  }
  return cells;
}

// `count` random colours, seeded.
PointCloud RandomColours(unsigned seed, size_t count) {
  std::mt19937 random(seed);
  std::vector<uint8_t> rgb(3 * count);
  for (uint8_t& c : rgb) c = static_cast<uint8_t>(random() % 256);
  return CloudOfColors(std::move(rgb));
}

// The textbook's hue of a colour in degrees, [0, 360), in double; 0 for a
// grey.
double Hue(int r, int g, int b) {
  const double max = std::max({r, g, b});
  const double delta = max - std::min({r, g, b});
  if (delta == 0) return 0;
  const double hue = max == r   ? 60 * ((g - b) / delta)
                     : max == g ? 60 * ((b - r) / delta + 2)
                                : 60 * ((r - g) / delta + 4);
  return hue < 0 ? hue + 360 : hue;
}

// Every other 8-bit colour of the cube (2,097,152 of them) at once: each
// cell of the model's histogram holds exactly as many as `cell_of` (the
// header's definition, in double) puts there, for each of `bins`.
void ExpectCellsOverTheCube(
    ColorModel model, const std::vector<std::array<int, 3>>& bins,
    const std::function<int(int, int, int, const std::array<int, 3>&)>&
        cell_of) {
  std::vector<uint8_t> rgb;
  for (int r = 0; r < 256; r += 2) {
    for (int g = 1; g < 256; g += 2) {
      for (int b = 0; b < 256; b += 2) {
        rgb.insert(rgb.end(), {static_cast<uint8_t>(r), static_cast<uint8_t>(g),
                               static_cast<uint8_t>(b)});
      }
    }
  }
  const PointCloud cube = CloudOfColors(rgb);
  const size_t points = cube.size();
  for (const std::array<int, 3>& n : bins) {
    std::vector<uint32_t> expected(n[0] * n[1] * n[2], 0);
    for (size_t i = 0; i < points; ++i) {
      ++expected[cell_of(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2], n)];
    }
    const Values histogram =
        Describe(cube, Options(ColorSpace::kHsv, model, n));
    ASSERT_EQ(histogram.size(), expected.size());
    for (size_t c = 0; c < expected.size(); ++c) {
      ASSERT_EQ(histogram[c],
                static_cast<float>(expected[c]) / static_cast<float>(points))
          << ColorModelName(model) << " cell " << c << " bins "
          << ColorBinsName(n);
    }
  }
}

TEST(PerPointTest, RgbIsTheNormalizedMean) {
  const PointCloud cloud = CloudOfColors({255, 0, 0, 0, 0, 255});
  const Values rgb = Describe(cloud, Options(ColorSpace::kRgb));
  EXPECT_EQ(rgb, (Values{0.5f, 0.0f, 0.5f}));
}

TEST(PerPointTest, YuvUsesThePapersMatrixAndOffsets) {
  const PointCloud cloud = CloudOfColors({100, 100, 100});
  const Values yuv = Describe(cloud, Options(ColorSpace::kYuv));
  ASSERT_EQ(yuv.size(), 3u);
  // Y = (0.299 + 0.587 + 0.114)·100; U = (−0.168 − 0.331 + 0.5)·100 + 128;
  // V = (0.5 − 0.418 − 0.0813)·100 + 128.
  EXPECT_NEAR(yuv[0], 100.0 / 255, 1e-6);
  EXPECT_NEAR(yuv[1], 128.1 / 255, 1e-6);
  EXPECT_NEAR(yuv[2], 128.07 / 255, 1e-6);
}

TEST(PerPointTest, HsvAveragesPerPointConversions) {
  // Red (H 0, S 1, V 255) and blue (H 240, S 1, V 255).
  const PointCloud cloud = CloudOfColors({255, 0, 0, 0, 0, 255});
  EXPECT_EQ(Describe(cloud, Options(ColorSpace::kHsv)),
            (Values{120.0f, 1.0f, 255.0f}));
  // Grey has no hue and no saturation; V = 128.
  EXPECT_EQ(Describe(CloudOfColors({128, 128, 128}), Options(ColorSpace::kHsv)),
            (Values{0.0f, 0.0f, 128.0f}));
  // Green, then a magenta-ish red whose raw hue is negative.
  EXPECT_FLOAT_EQ(
      Describe(CloudOfColors({0, 255, 0}), Options(ColorSpace::kHsv))[0],
      120.0f);
  EXPECT_FLOAT_EQ(
      Describe(CloudOfColors({255, 0, 255}), Options(ColorSpace::kHsv))[0],
      300.0f);
}

// The per-point conversion agrees with the textbook formula (normalized
// RGB, fmod for a red maximum), computed in double, across the colour cube.
TEST(PerPointTest, HsvMatchesTheTextbookAcrossTheCube) {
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
        const Values hsv = Describe(
            CloudOfColors({static_cast<uint8_t>(r), static_cast<uint8_t>(g),
                           static_cast<uint8_t>(b)}),
            Options(ColorSpace::kHsv));
        ASSERT_NEAR(hsv[0], hue, 1e-3) << r << " " << g << " " << b;
        ASSERT_NEAR(hsv[1], max > 0 ? delta / max : 0, 1e-6);
        ASSERT_NEAR(hsv[2], max * 255, 1e-4);
      }
    }
  }
}

TEST(PerPointTest, MissingColourIsAnError) {
  PointCloud cloud;
  cloud.xyz.assign(30, 0.0f);
  for (ColorModel model : {ColorModel::kPerPoint, ColorModel::kMeanColor,
                           ColorModel::kHistogram}) {
    absl::StatusOr<Values> color =
        ComputeColorDescriptor(cloud, Options(ColorSpace::kHsv, model));
    EXPECT_EQ(color.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(color.status().message().find("rgb is empty"), std::string::npos);
  }
  EXPECT_FALSE(ComputeColorDescriptor(CloudOfColors({1, 2, 3}),
                                      Options(ColorSpace::kNone))
                   .ok());
}

TEST(PerPointTest, HsvDissimilarityIsThePapersEquation) {
  // Hue wraps: 350° and 10° are 20° apart.
  const Values a = {350.0f, 0.5f, 100.0f};
  const Values b = {10.0f, 0.25f, 151.0f};
  for (ColorModel model : {ColorModel::kPerPoint, ColorModel::kMeanColor}) {
    const ColorOptions hsv = Options(ColorSpace::kHsv, model);
    EXPECT_NEAR(ColorDissimilarity(a, b, hsv, DistanceFunction::kEuclidean),
                20.0 / 180 + 0.25 + 51.0 / 255, 1e-6);
    EXPECT_FLOAT_EQ(ColorDissimilarity(a, a, hsv, DistanceFunction::kManhattan),
                    0.0f);
    // The largest possible: opposite hues, full saturation and value apart.
    EXPECT_NEAR(ColorDissimilarity(Values{0, 0, 0}, Values{180, 1, 255}, hsv,
                                   DistanceFunction::kManhattan),
                3.0, 1e-6);
  }
}

TEST(PerPointTest, RgbAndYuvUseTheSelectedDistance) {
  const Values a = {0.1f, 0.2f, 0.3f};
  const Values b = {0.4f, 0.2f, 0.7f};
  EXPECT_NEAR(ColorDissimilarity(a, b, Options(ColorSpace::kRgb),
                                 DistanceFunction::kManhattan),
              0.7, 1e-6);
  EXPECT_NEAR(ColorDissimilarity(a, b, Options(ColorSpace::kYuv),
                                 DistanceFunction::kEuclidean),
              0.5, 1e-6);
}

TEST(WeightedDistanceTest, MixesShapeAndColourByWeight) {
  const std::vector<float> p = {1.0f, 0.0f};
  const std::vector<float> q = {0.0f, 1.0f};  // Manhattan 2
  const Values cp = {0.0f, 0.0f, 0.0f};
  const Values cq = {0.5f, 0.0f, 0.0f};  // Manhattan 0.5
  RecognitionOptions options;
  options.color.space = ColorSpace::kRgb;
  options.color_weight = 0.0f;
  EXPECT_FLOAT_EQ(WeightedDistance(p, cp, q, cq, options), 2.0f);
  options.color_weight = 1.0f;
  EXPECT_FLOAT_EQ(WeightedDistance(p, cp, q, cq, options), 0.5f);
  options.color_weight = 0.9f;
  EXPECT_NEAR(WeightedDistance(p, cp, q, cq, options), 0.1 * 2 + 0.9 * 0.5,
              1e-6);
  // w = 1 ignores an infinite shape distance.
  options.distance = DistanceFunction::kBhattacharyya;
  options.color.space = ColorSpace::kHsv;
  options.color_weight = 1.0f;
  EXPECT_TRUE(std::isfinite(WeightedDistance(p, cp, q, cq, options)));
}

TEST(WeightedDistanceTest, WeightOutsideUnitIntervalIsRejected) {
  RecognitionOptions options;
  options.color.space = ColorSpace::kHsv;
  for (float w : {-0.1f, 1.01f, std::nanf("")}) {
    options.color_weight = w;
    absl::Status status = ValidateRecognitionOptions(options);
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << w;
    EXPECT_NE(status.message().find("color_weight"), std::string::npos);
  }
  options.color_weight = 0.5f;
  EXPECT_TRUE(ValidateRecognitionOptions(options).ok());
  options.color.space = ColorSpace::kNone;
  EXPECT_FALSE(ValidateRecognitionOptions(options).ok());
}

// Red whose hues straddle 0°/360°: (255, 0, 10) is at 357.6°, (255, 10, 0)
// at 2.4°.
const PointCloud& StraddlingRed() {
  static const PointCloud cloud = Repeated({{255, 0, 10}, {255, 10, 0}}, 50);
  return cloud;
}

TEST(ColorModelTest, PerPointAveragesHueAcrossZeroToCyan) {
  const Values hsv = Describe(StraddlingRed(), Options(ColorSpace::kHsv));
  EXPECT_NEAR(hsv[0], 180.0, 0.01);  // the paper's recipe: red reads as cyan
}

TEST(ColorModelTest, MeanColorKeepsRedRed) {
  const Values hsv = Describe(
      StraddlingRed(), Options(ColorSpace::kHsv, ColorModel::kMeanColor));
  // The mean colour is (255, 5, 5): hue 0, S = 250/255, V = 255.
  EXPECT_EQ(hsv, (Values{0.0f, 250.0f / 255, 255.0f}));
  // And the paper's distance to pure red is small, to cyan large.
  const Values red =
      Describe(CloudOfColors({255, 0, 0}),
               Options(ColorSpace::kHsv, ColorModel::kMeanColor));
  const Values cyan =
      Describe(CloudOfColors({0, 255, 255}),
               Options(ColorSpace::kHsv, ColorModel::kMeanColor));
  const ColorOptions mean = Options(ColorSpace::kHsv, ColorModel::kMeanColor);
  EXPECT_LT(ColorDissimilarity(hsv, red, mean, DistanceFunction::kManhattan),
            0.05);
  EXPECT_GT(ColorDissimilarity(hsv, cyan, mean, DistanceFunction::kManhattan),
            0.9);
}

TEST(ColorModelTest, HistogramPutsStraddlingRedInOneHueBin) {
  const Values histogram = Describe(
      StraddlingRed(), Options(ColorSpace::kHsv, ColorModel::kHistogram));
  ASSERT_EQ(histogram.size(), 512u);
  // H bin 0 (centred on 0°), S = 245/255 -> bin 7, V = 255 -> bin 7.
  EXPECT_EQ(Occupied(histogram),
            (std::map<int, float>{{(0 * 8 + 7) * 8 + 7, 1}}));
}

TEST(ColorModelTest, MeanColorEqualsPerPointInRgbAndYuv) {
  std::mt19937 random(3);
  std::vector<uint8_t> rgb(3 * 500);
  for (uint8_t& c : rgb) c = static_cast<uint8_t>(random() % 256);
  const PointCloud cloud = CloudOfColors(rgb);
  for (ColorSpace space : {ColorSpace::kRgb, ColorSpace::kYuv}) {
    EXPECT_EQ(Describe(cloud, Options(space, ColorModel::kMeanColor)),
              Describe(cloud, Options(space, ColorModel::kPerPoint)));
  }
  EXPECT_NE(Describe(cloud, Options(ColorSpace::kHsv, ColorModel::kMeanColor)),
            Describe(cloud, Options(ColorSpace::kHsv, ColorModel::kPerPoint)));
}

// Near-black points whose hues are all over the circle.
TEST(ColorModelTest, ABlackObjectIsOneCellAndHasLittleMeanColour) {
  const PointCloud black =
      Repeated({{3, 0, 1}, {0, 2, 1}, {1, 1, 4}, {9, 20, 3}}, 25);
  for (ColorSpace space :
       {ColorSpace::kRgb, ColorSpace::kYuv, ColorSpace::kHsv}) {
    const Values histogram =
        Describe(black, Options(space, ColorModel::kHistogram));
    const std::map<int, float> cells = Occupied(histogram);
    ASSERT_EQ(cells.size(), 1u) << ColorSpaceName(space);
    EXPECT_FLOAT_EQ(cells.begin()->second, 1.0f);
  }
  // In HSV it is the black cell, 0.
  EXPECT_EQ(Occupied(Describe(
                black, Options(ColorSpace::kHsv, ColorModel::kHistogram))),
            (std::map<int, float>{{0, 1}}));
  // The per-point hue is the noise of those points; the mean colour is
  // (3.25, 5.75, 2.25): V 5.75 of 255.
  const Values mean =
      Describe(black, Options(ColorSpace::kHsv, ColorModel::kMeanColor));
  EXPECT_FLOAT_EQ(mean[2], 5.75f);
  EXPECT_GT(Describe(black, Options(ColorSpace::kHsv))[0], 60.0f);
}

TEST(ColorModelTest, ATwoColouredObjectSplitsItsHistogram) {
  const PointCloud cloud = Repeated({{255, 0, 0}, {0, 0, 255}}, 30);
  // RGB: red is (7, 0, 0), blue (0, 0, 7).
  EXPECT_EQ(Occupied(Describe(
                cloud, Options(ColorSpace::kRgb, ColorModel::kHistogram))),
            (std::map<int, float>{{7, 0.5f}, {(7 * 8 + 0) * 8 + 0, 0.5f}}));
  // HSV: red is hue bin 0, blue (240°) bin floor((240 + 22.5) / 45) = 5;
  // both saturated and bright.
  EXPECT_EQ(Occupied(Describe(
                cloud, Options(ColorSpace::kHsv, ColorModel::kHistogram))),
            (std::map<int, float>{{(0 * 8 + 7) * 8 + 7, 0.5f},
                                  {(5 * 8 + 7) * 8 + 7, 0.5f}}));
  // Unequal bins: 4 hue, 2 saturation, 2 value bins -> 16 values; blue
  // (240°) is hue bin floor((240 + 45) / 90) = 3.
  const Values coarse = Describe(
      cloud, Options(ColorSpace::kHsv, ColorModel::kHistogram, {4, 2, 2}));
  ASSERT_EQ(coarse.size(), 16u);
  EXPECT_EQ(Occupied(coarse),
            (std::map<int, float>{{(0 * 2 + 1) * 2 + 1, 0.5f},
                                  {(3 * 2 + 1) * 2 + 1, 0.5f}}));
  // The mean colour is magenta, between them.
  EXPECT_EQ(Describe(cloud, Options(ColorSpace::kHsv, ColorModel::kMeanColor)),
            (Values{300.0f, 1.0f, 127.5f}));
  // Compared with the configured function: Manhattan to pure red is
  // |0.5 − 1| + |0.5 − 0|.
  const ColorOptions rgb = Options(ColorSpace::kRgb, ColorModel::kHistogram);
  EXPECT_FLOAT_EQ(ColorDissimilarity(Describe(cloud, rgb),
                                     Describe(CloudOfColors({255, 0, 0}), rgb),
                                     rgb, DistanceFunction::kManhattan),
                  1.0f);
}

TEST(ColorModelTest, GreyAndYuvHistogramCells) {
  const PointCloud grey = CloudOfColors({100, 100, 100});
  const ColorOptions hsv = Options(ColorSpace::kHsv, ColorModel::kHistogram);
  const ColorOptions yuv = Options(ColorSpace::kYuv, ColorModel::kHistogram);
  // HSV: S bin 0 is grey whatever the hue, V = 100 -> bin 3.
  EXPECT_EQ(Occupied(Describe(grey, hsv)), (std::map<int, float>{{3, 1}}));
  // YUV: Y = 100 -> bin 3; U = 128.1 and V = 128.07 (neutral) fall in the
  // chroma bin centred on 128, [112, 144): bin 4.
  EXPECT_EQ(Occupied(Describe(grey, yuv)),
            (std::map<int, float>{{(3 * 8 + 4) * 8 + 4, 1}}));
  // Five chroma bins centre one on 128 too: [102.4, 153.6) is bin 2.
  EXPECT_EQ(
      Occupied(Describe(
          grey, Options(ColorSpace::kYuv, ColorModel::kHistogram, {5, 5, 5}))),
      (std::map<int, float>{{(1 * 5 + 2) * 5 + 2, 1}}));
}

// Every 8-bit colour's HSV cell, against the header's definition in double.
TEST(ColorModelTest, HsvHistogramCellsMatchTheirDefinitionAcrossTheCube) {
  for (const std::array<int, 3>& n :
       {std::array<int, 3>{8, 8, 8}, std::array<int, 3>{12, 5, 3},
        std::array<int, 3>{32, 32, 4}, std::array<int, 3>{8, 1, 1}}) {
    const ColorOptions options =
        Options(ColorSpace::kHsv, ColorModel::kHistogram, n);
    for (int r = 0; r < 256; r += 3) {
      for (int g = 0; g < 256; g += 5) {
        for (int b = 0; b < 256; b += 2) {
          const double max = std::max({r, g, b}), min = std::min({r, g, b});
          const double delta = max - min;
          const int v = static_cast<int>(std::floor(max * n[2] / 256));
          int s = 0, h = 0;
          const bool lit = v > 0 || n[2] == 1;
          if (lit && max > 0) {
            s = std::min(static_cast<int>(std::floor(delta / max * n[1])),
                         n[1] - 1);
          }
          if (lit && (s > 0 || (n[1] == 1 && delta > 0))) {
            const double hue = Hue(r, g, b);
            const double width = 360.0 / n[0];
            h = static_cast<int>(std::floor((hue + width / 2) / width)) % n[0];
          }
          const Values histogram = Describe(
              CloudOfColors({static_cast<uint8_t>(r), static_cast<uint8_t>(g),
                             static_cast<uint8_t>(b)}),
              options);
          ASSERT_EQ(histogram[(h * n[1] + s) * n[2] + v], 1.0f)
              << r << " " << g << " " << b << " bins " << ColorBinsName(n);
        }
      }
    }
  }
}

// Issue 24: the plain joint histogram, every cell its own.
TEST(UniformHistogramTest, RedStraddlingZeroFillsTheFirstAndLastHueBins) {
  const Values histogram =
      Describe(StraddlingRed(),
               Options(ColorSpace::kHsv, ColorModel::kUniformHistogram));
  ASSERT_EQ(histogram.size(), 512u);
  // 357.6° is hue bin 7 of [0°, 360°), 2.4° bin 0; S bin 7, V bin 7.
  EXPECT_EQ(Occupied(histogram),
            (std::map<int, float>{{(0 * 8 + 7) * 8 + 7, 0.5f},
                                  {(7 * 8 + 7) * 8 + 7, 0.5f}}));
}

// What the centred histogram merges, the uniform one keeps apart: a dark
// red and black (the black cell takes every point of the lowest V bin), and
// a pinkish and a bluish white (the grey cells drop the hue of every point
// of the lowest S bin).
TEST(UniformHistogramTest, DarkAndUnsaturatedColoursKeepTheirCells) {
  const PointCloud dark = Repeated({{30, 0, 0}, {0, 0, 0}}, 10);
  const PointCloud whites = Repeated({{200, 190, 190}, {190, 190, 200}}, 10);
  const ColorOptions centred =
      Options(ColorSpace::kHsv, ColorModel::kHistogram);
  const ColorOptions uniform =
      Options(ColorSpace::kHsv, ColorModel::kUniformHistogram);
  EXPECT_EQ(Occupied(Describe(dark, centred)), (std::map<int, float>{{0, 1}}));
  // (30, 0, 0): H 0° bin 0, S 1 bin 7, V 30 bin 0; black is cell 0.
  EXPECT_EQ(Occupied(Describe(dark, uniform)),
            (std::map<int, float>{{0, 0.5f}, {(0 * 8 + 7) * 8 + 0, 0.5f}}));
  // S = 10/200 and 10/200: bin 0; V bin 6. Hue 0° (bin 0) and 240° (bin
  // 5); the centred model gives both hue bin 0.
  EXPECT_EQ(Occupied(Describe(whites, centred)),
            (std::map<int, float>{{6, 1}}));
  EXPECT_EQ(Occupied(Describe(whites, uniform)),
            (std::map<int, float>{{6, 0.5f}, {(5 * 8 + 0) * 8 + 6, 0.5f}}));
  // Black, grey and white: three cells in both.
  const PointCloud neutral =
      Repeated({{0, 0, 0}, {128, 128, 128}, {255, 255, 255}}, 4);
  EXPECT_EQ(
      Occupied(Describe(neutral, uniform)),
      (std::map<int, float>{{0, 1.0f / 3}, {4, 1.0f / 3}, {7, 1.0f / 3}}));
}

TEST(UniformHistogramTest, YuvChromaBinsStartAtZero) {
  // (100, 100, 84): Y = 98.2, U = 120.1, V = 129.4. Uniform: Y bin 3, U
  // floor(120.1·8/256) = 3, V 4; centred on 128, U falls in [112, 144),
  // bin 4.
  const PointCloud cloud = CloudOfColors({100, 100, 84});
  EXPECT_EQ(Occupied(Describe(cloud, Options(ColorSpace::kYuv,
                                             ColorModel::kUniformHistogram))),
            (std::map<int, float>{{(3 * 8 + 3) * 8 + 4, 1}}));
  EXPECT_EQ(Occupied(Describe(
                cloud, Options(ColorSpace::kYuv, ColorModel::kHistogram))),
            (std::map<int, float>{{(3 * 8 + 4) * 8 + 4, 1}}));
}

// RGB's bins are uniform in every histogram model, and it has no hue to
// drop: the three are the same values there.
TEST(ColorModelTest, RgbHistogramsAreOneModel) {
  const PointCloud colours = RandomColours(7, 300);
  const Values centred =
      Describe(colours, Options(ColorSpace::kRgb, ColorModel::kHistogram));
  for (ColorModel model :
       {ColorModel::kUniformHistogram, ColorModel::kNoiseFloorHistogram}) {
    EXPECT_EQ(Describe(colours, Options(ColorSpace::kRgb, model)), centred)
        << ColorModelName(model);
  }
}

TEST(UniformHistogramTest, HsvCellsMatchTheirDefinitionOverTheCube) {
  ExpectCellsOverTheCube(
      ColorModel::kUniformHistogram,
      {{8, 8, 8}, {12, 5, 3}, {32, 32, 4}, {7, 1, 1}},
      [](int r, int g, int b, const std::array<int, 3>& n) {
        const double max = std::max({r, g, b});
        const double delta = max - std::min({r, g, b});
        const double saturation = max > 0 ? delta / max : 0;
        const int h = static_cast<int>(std::floor(Hue(r, g, b) * n[0] / 360));
        const int s =
            std::min(static_cast<int>(std::floor(saturation * n[1])), n[1] - 1);
        const int v = static_cast<int>(std::floor(max * n[2] / 256));
        return (h * n[1] + s) * n[2] + v;
      });
}

TEST(NoiseFloorHistogramTest, OnlyChromaWithinTheNoiseLosesItsHue) {
  const ColorOptions floor =
      Options(ColorSpace::kHsv, ColorModel::kNoiseFloorHistogram);
  // Chroma 30 (a dark red) keeps the uniform model's cell: H bin 0, S bin 7,
  // V bin 0; chroma 10 (a near-black red) is black, cell 0.
  EXPECT_EQ(Occupied(Describe(Repeated({{30, 0, 0}, {10, 0, 0}}, 5), floor)),
            (std::map<int, float>{{0, 0.5f}, {(0 * 8 + 7) * 8 + 0, 0.5f}}));
  // A bluish white of chroma 10 is white (V bin 6, H and S bin 0); one of
  // chroma 40 keeps hue bin 5 (240°) and S bin floor(8·40/230) = 1, where
  // the centred model's grey cell (S below 1/8) would drop it.
  EXPECT_EQ(Occupied(Describe(Repeated({{190, 190, 200}, {190, 190, 230}}, 5),
                              floor)),
            (std::map<int, float>{{6, 0.5f}, {(5 * 8 + 1) * 8 + 7, 0.5f}}));
  EXPECT_EQ(
      Occupied(Describe(Repeated({{190, 190, 230}}, 5),
                        Options(ColorSpace::kHsv, ColorModel::kHistogram))),
      (std::map<int, float>{{(5 * 8 + 1) * 8 + 7, 1}}));
  // The edge: chroma kChromaNoiseFloor is neutral, one more is not.
  const uint8_t lit = 100;
  const auto at = [&](int chroma) {
    return Occupied(Describe(
        Repeated({{lit, lit, static_cast<uint8_t>(lit + chroma)}}, 1), floor));
  };
  EXPECT_EQ(at(kChromaNoiseFloor), (std::map<int, float>{{3, 1}}));
  EXPECT_NE(at(kChromaNoiseFloor + 1), (std::map<int, float>{{3, 1}}));
}

// What the model is for: a grey seen through a camera's noise stays in its
// grey cell, where the uniform model scatters it over every hue.
TEST(NoiseFloorHistogramTest, ANoisyGreyStaysGrey) {
  std::mt19937 random(11);
  std::normal_distribution<double> noise(0, 3);
  std::vector<uint8_t> rgb;
  for (int i = 0; i < 2000; ++i) {
    for (int c = 0; c < 3; ++c) {
      rgb.push_back(static_cast<uint8_t>(
          std::clamp(std::lround(140 + noise(random)), 0L, 255L)));
    }
  }
  const PointCloud grey = CloudOfColors(rgb);
  // V 140 is bin 4: the grey cell (0·8 + 0)·8 + 4.
  const Values floor = Describe(
      grey, Options(ColorSpace::kHsv, ColorModel::kNoiseFloorHistogram));
  EXPECT_EQ(Occupied(floor), (std::map<int, float>{{4, 1}}));
  const Values uniform =
      Describe(grey, Options(ColorSpace::kHsv, ColorModel::kUniformHistogram));
  // S = chroma / 140 is below 1/8: S bin 0, scattered over the hue bins.
  EXPECT_GE(Occupied(uniform).size(), 6u);
  EXPECT_LT(uniform[4], 0.5f);
}

TEST(NoiseFloorHistogramTest, YuvNeutralPointsTakeTheBinsOf128) {
  // (100, 100, 84), chroma 16: neutral, U and V in the bins of 128 (4);
  // Y = 98.2, bin 3. (100, 100, 80), chroma 20: U = 118.1, bin 3, as in the
  // uniform model.
  EXPECT_EQ(Occupied(Describe(
                CloudOfColors({100, 100, 84}),
                Options(ColorSpace::kYuv, ColorModel::kNoiseFloorHistogram))),
            (std::map<int, float>{{(3 * 8 + 4) * 8 + 4, 1}}));
  const PointCloud tinted = CloudOfColors({100, 100, 80});
  EXPECT_EQ(Describe(tinted, Options(ColorSpace::kYuv,
                                     ColorModel::kNoiseFloorHistogram)),
            Describe(tinted,
                     Options(ColorSpace::kYuv, ColorModel::kUniformHistogram)));
}

TEST(NoiseFloorHistogramTest, HsvCellsMatchTheirDefinitionOverTheCube) {
  ExpectCellsOverTheCube(
      ColorModel::kNoiseFloorHistogram, {{8, 8, 8}, {12, 5, 3}, {7, 1, 1}},
      [](int r, int g, int b, const std::array<int, 3>& n) {
        const double max = std::max({r, g, b});
        const double delta = max - std::min({r, g, b});
        const int v = static_cast<int>(std::floor(max * n[2] / 256));
        if (delta <= kChromaNoiseFloor) return v;  // neutral: H, S bin 0
        const int h = static_cast<int>(std::floor(Hue(r, g, b) * n[0] / 360));
        const int s = std::min(static_cast<int>(std::floor(delta / max * n[1])),
                               n[1] - 1);
        return (h * n[1] + s) * n[2] + v;
      });
}

TEST(ColorModelTest, BinsAreCheckedAndNamed) {
  EXPECT_EQ(ColorBinsName({8, 8, 8}), "8");
  EXPECT_EQ(ColorBinsName({8, 4, 4}), "8x4x4");
  EXPECT_EQ(*ParseColorBins("8"), (std::array<int, 3>{8, 8, 8}));
  EXPECT_EQ(*ParseColorBins("8x4x4"), (std::array<int, 3>{8, 4, 4}));
  for (const char* bad : {"8x4", "", "a", "8x4x4x4", "8,4,4"}) {
    EXPECT_EQ(ParseColorBins(bad).status().code(),
              absl::StatusCode::kInvalidArgument)
        << bad;
  }
  for (const std::array<int, 3>& bins :
       {std::array<int, 3>{0, 8, 8}, std::array<int, 3>{33, 1, 1},
        std::array<int, 3>{16, 16, 32}}) {
    const absl::Status status = ValidateColorOptions(
        Options(ColorSpace::kHsv, ColorModel::kHistogram, bins));
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(status.message().find("color_bins is " + ColorBinsName(bins)),
              std::string::npos)
        << status;
  }
  // Bins do not matter to the other models.
  EXPECT_TRUE(ValidateColorOptions(
                  Options(ColorSpace::kHsv, ColorModel::kMeanColor, {0, 0, 0}))
                  .ok());
  EXPECT_EQ(ColorDescriptorSize(Options(ColorSpace::kNone)), 0);
  EXPECT_EQ(ColorDescriptorSize(Options(ColorSpace::kRgb)), 3);
  EXPECT_EQ(ColorDescriptorSize(
                Options(ColorSpace::kRgb, ColorModel::kHistogram, {8, 4, 2})),
            64);
  EXPECT_EQ(ParseColorModel("histogram").value(), ColorModel::kHistogram);
  EXPECT_EQ(ParseColorModel("uniform_histogram").value(),
            ColorModel::kUniformHistogram);
  EXPECT_EQ(ColorDescriptorSize(Options(
                ColorSpace::kHsv, ColorModel::kUniformHistogram, {8, 4, 2})),
            64);
  EXPECT_EQ(
      ValidateColorOptions(
          Options(ColorSpace::kHsv, ColorModel::kUniformHistogram, {0, 8, 8}))
          .code(),
      absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ColorOptionsName(Options(ColorSpace::kHsv,
                                     ColorModel::kUniformHistogram, {8, 4, 4})),
            "hsv uniform_histogram 8x4x4");
  EXPECT_EQ(ParseColorModel("noise_floor_histogram").value(),
            ColorModel::kNoiseFloorHistogram);
  EXPECT_EQ(ColorOptionsName(
                Options(ColorSpace::kYuv, ColorModel::kNoiseFloorHistogram)),
            "yuv noise_floor_histogram 8");
  const absl::Status unknown = ParseColorModel("hist").status();
  EXPECT_FALSE(unknown.ok());
  EXPECT_NE(
      unknown.message().find("uniform_histogram or noise_floor_histogram"),
      std::string::npos);
}

TEST(ColorModelTest, HistogramsSumToOne) {
  std::mt19937 random(5);
  std::vector<uint8_t> rgb(3 * 777);
  for (uint8_t& c : rgb) c = static_cast<uint8_t>(random() % 256);
  const PointCloud cloud = CloudOfColors(rgb);
  for (ColorModel model :
       {ColorModel::kHistogram, ColorModel::kUniformHistogram,
        ColorModel::kNoiseFloorHistogram}) {
    for (ColorSpace space :
         {ColorSpace::kRgb, ColorSpace::kYuv, ColorSpace::kHsv}) {
      const Values histogram =
          Describe(cloud, Options(space, model, {8, 4, 4}));
      ASSERT_EQ(histogram.size(), 128u);
      double sum = 0;
      for (float v : histogram) sum += v;
      EXPECT_NEAR(sum, 1.0, 1e-5)
          << ColorSpaceName(space) << " " << ColorModelName(model);
    }
  }
}

}  // namespace
}  // namespace objmem
