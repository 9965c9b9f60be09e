// The stored configuration's text form: DescribeRecognitionOptions and
// ParseRecognitionOptions are inverses, and malformed text is refused.
#include "recognition/recognition_options.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>
#include <random>

#include "cloud/float_text.h"

namespace objmem {
namespace {

std::vector<RecognitionOptions> Configurations() {
  std::vector<RecognitionOptions> all;
  RecognitionOptions good = ServiceDefaultRecognitionOptions();
  all.push_back(good);
  good.shape.good.bins = 5;
  good.shape.good.sign_mode = SignMode::kReference;
  good.shape.good.sign_threshold = 0.002f;
  good.shape.good.padding = 0.01;
  good.color.space = ColorSpace::kYuv;
  good.color_weight = 0.25f;
  good.distance = DistanceFunction::kChiSquared;
  good.unknown_threshold = 1.5f;
  all.push_back(good);
  RecognitionOptions esf;
  esf.shape.kind = ShapeDescriptorKind::kEsf;
  esf.distance = DistanceFunction::kEuclidean;
  all.push_back(esf);
  RecognitionOptions vfh;
  vfh.shape.kind = ShapeDescriptorKind::kVfh;
  vfh.shape.vfh_normal_radius = 0.03;
  vfh.color.space = ColorSpace::kRgb;
  vfh.color_weight = 0.5f;
  all.push_back(vfh);
  return all;
}

TEST(RecognitionOptionsTest, DescriptionRoundTrips) {
  for (const RecognitionOptions& options : Configurations()) {
    const std::string text = DescribeRecognitionOptions(options);
    absl::StatusOr<RecognitionOptions> parsed = ParseRecognitionOptions(text);
    ASSERT_TRUE(parsed.ok()) << text << ": " << parsed.status();
    EXPECT_EQ(DescribeRecognitionOptions(*parsed), text);
    EXPECT_EQ(parsed->shape.kind, options.shape.kind);
    EXPECT_EQ(parsed->color.space, options.color.space);
    EXPECT_FLOAT_EQ(parsed->color_weight, options.color_weight);
    EXPECT_EQ(parsed->distance, options.distance);
    EXPECT_EQ(parsed->unknown_threshold.has_value(),
              options.unknown_threshold.has_value());
    if (options.shape.kind == ShapeDescriptorKind::kGood) {
      EXPECT_EQ(parsed->shape.good.bins, options.shape.good.bins);
      EXPECT_EQ(parsed->shape.good.sign_mode, options.shape.good.sign_mode);
      EXPECT_FLOAT_EQ(parsed->shape.good.sign_threshold,
                      options.shape.good.sign_threshold);
      EXPECT_DOUBLE_EQ(parsed->shape.good.padding, options.shape.good.padding);
    }
    if (options.shape.kind == ShapeDescriptorKind::kVfh) {
      EXPECT_DOUBLE_EQ(parsed->shape.vfh_normal_radius,
                       options.shape.vfh_normal_radius);
    }
  }
}

TEST(RecognitionOptionsTest, ServiceDefaultsAreTheEvaluationsBest) {
  const RecognitionOptions options = ServiceDefaultRecognitionOptions();
  EXPECT_TRUE(ValidateRecognitionOptions(options).ok());
  EXPECT_EQ(DescribeRecognitionOptions(options),
            "descriptor=good bins=15 sign_mode=per_axis sign_threshold=0.0015 "
            "padding=0.02 color_space=hsv color_model=histogram color_bins=8 "
            "color_weight=0.9 distance=manhattan");
  // The paper's configuration, and a default-constructed one, use its
  // colour constancy.
  EXPECT_EQ(RecognitionOptions{}.color.model, ColorModel::kPerPoint);
}

// A memory stored before the colour models has no color_model key: it reads
// as the paper's per_point, and describes itself with the key today.
TEST(RecognitionOptionsTest, AnOldDescriptionReadsAsPerPoint) {
  const std::string old =
      "descriptor=good bins=15 sign_mode=per_axis sign_threshold=0.0015 "
      "padding=0.02 color_space=hsv color_weight=0.9 distance=manhattan";
  absl::StatusOr<RecognitionOptions> parsed = ParseRecognitionOptions(old);
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  EXPECT_EQ(parsed->color.model, ColorModel::kPerPoint);
  EXPECT_EQ(DescribeRecognitionOptions(*parsed),
            "descriptor=good bins=15 sign_mode=per_axis sign_threshold=0.0015 "
            "padding=0.02 color_space=hsv color_model=per_point "
            "color_weight=0.9 distance=manhattan");
  // Shape only: no colour model is written at all.
  EXPECT_EQ(
      DescribeRecognitionOptions(RecognitionOptions{}).find("color_model"),
      std::string::npos);
}

TEST(RecognitionOptionsTest, ColorModelsRoundTripAndBadBinsAreNamed) {
  RecognitionOptions options = ServiceDefaultRecognitionOptions();
  for (ColorModel model : {ColorModel::kPerPoint, ColorModel::kMeanColor,
                           ColorModel::kHistogram}) {
    options.color.model = model;
    options.color.bins = {16, 4, 2};
    absl::StatusOr<RecognitionOptions> parsed =
        ParseRecognitionOptions(DescribeRecognitionOptions(options));
    ASSERT_TRUE(parsed.ok()) << parsed.status();
    EXPECT_EQ(parsed->color.model, model);
    if (model == ColorModel::kHistogram) {
      EXPECT_EQ(parsed->color.bins, (std::array<int, 3>{16, 4, 2}));
    }
  }
  for (const char* bad :
       {"color_space=hsv color_model=histogram color_bins=0",
        "color_space=hsv color_model=histogram color_bins=64x64x64"}) {
    absl::StatusOr<RecognitionOptions> parsed = ParseRecognitionOptions(bad);
    ASSERT_FALSE(parsed.ok()) << bad;
    EXPECT_EQ(parsed.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(parsed.status().message().find("color_bins is"),
              std::string::npos)
        << parsed.status();
  }
  EXPECT_NE(ParseRecognitionOptions("color_model=histogramm")
                .status()
                .message()
                .find("histogramm"),
            std::string::npos);
}

TEST(RecognitionOptionsTest, MalformedTextNamesTheToken) {
  for (const char* text :
       {"bins=many", "colour=hsv", "descriptor=good bins", "color_weight=x"}) {
    absl::StatusOr<RecognitionOptions> parsed = ParseRecognitionOptions(text);
    ASSERT_FALSE(parsed.ok()) << text;
    EXPECT_EQ(parsed.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(parsed.status().message().find("is malformed"), std::string::npos)
        << parsed.status();
  }
  absl::StatusOr<RecognitionOptions> bad_space =
      ParseRecognitionOptions("color_space=cmyk");
  ASSERT_FALSE(bad_space.ok());
  EXPECT_NE(bad_space.status().message().find("cmyk"), std::string::npos);
  // Well-formed but invalid: the validation's message, naming the field.
  absl::StatusOr<RecognitionOptions> heavy =
      ParseRecognitionOptions("color_space=hsv color_weight=1.5");
  ASSERT_FALSE(heavy.ok());
  EXPECT_NE(heavy.status().message().find("color_weight is 1.5"),
            std::string::npos)
      << heavy.status();
}

// Issue 24 §2: floats print as people wrote them, and read back.
TEST(FloatTextTest, ShortestTextThatReadsBackToTheSameFloat) {
  EXPECT_EQ(FloatText(0.9f), "0.9");
  EXPECT_EQ(FloatText(0.0015f), "0.0015");
  EXPECT_EQ(FloatText(1e-05f), "1e-05");
  EXPECT_EQ(FloatText(0.12345679f), "0.12345679");
  EXPECT_EQ(nlohmann::json(JsonFloat(0.9f)).dump(), "0.9");
  EXPECT_EQ(nlohmann::json(0.9f).dump(), "0.8999999761581421")
      << "what JsonFloat is for";
  std::mt19937 random(11);
  for (int i = 0; i < 100'000; ++i) {
    uint32_t bits = static_cast<uint32_t>(random());
    float value;
    std::memcpy(&value, &bits, sizeof value);
    if (!std::isfinite(value)) continue;
    const std::string text = FloatText(value);
    ASSERT_EQ(std::strtof(text.c_str(), nullptr), value) << text;
    ASSERT_EQ(static_cast<float>(JsonFloat(value)), value) << text;
    const std::string dumped = nlohmann::json(JsonFloat(value)).dump();
    ASSERT_EQ(std::strtof(dumped.c_str(), nullptr), value) << dumped;
    // Never longer than the nine significant digits that always read back.
    char nine[32];
    std::snprintf(nine, sizeof nine, "%.9g", value);
    ASSERT_LE(text.size(), std::strlen(nine)) << text << " against " << nine;
  }
}

TEST(FloatTextTest, AConfigurationPrintsItsFloatsShortestAndReadsThemBack) {
  RecognitionOptions options = ServiceDefaultRecognitionOptions();
  options.unknown_threshold = 0.12345679f;
  const std::string text = DescribeRecognitionOptions(options);
  EXPECT_NE(text.find(" color_weight=0.9 "), std::string::npos) << text;
  EXPECT_NE(text.find(" sign_threshold=0.0015 "), std::string::npos) << text;
  EXPECT_NE(text.find(" unknown_threshold=0.12345679"), std::string::npos)
      << text;
  std::mt19937 random(12);
  std::uniform_real_distribution<float> unit(0, 1);
  for (int i = 0; i < 1000; ++i) {
    options.color_weight = unit(random);
    options.shape.good.sign_threshold = unit(random) / 100;
    options.unknown_threshold = unit(random) * 10;
    absl::StatusOr<RecognitionOptions> read =
        ParseRecognitionOptions(DescribeRecognitionOptions(options));
    ASSERT_TRUE(read.ok()) << read.status();
    ASSERT_EQ(read->color_weight, options.color_weight);
    ASSERT_EQ(read->shape.good.sign_threshold,
              options.shape.good.sign_threshold);
    ASSERT_EQ(read->unknown_threshold, options.unknown_threshold);
  }
}

}  // namespace
}  // namespace objmem
