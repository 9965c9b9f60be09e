// The stored configuration's text form: DescribeRecognitionOptions and
// ParseRecognitionOptions are inverses, and malformed text is refused.
#include "recognition/recognition_options.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace objmem
