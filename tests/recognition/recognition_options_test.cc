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
  good.color_space = ColorSpace::kYuv;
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
  vfh.color_space = ColorSpace::kRgb;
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
    EXPECT_EQ(parsed->color_space, options.color_space);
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

TEST(RecognitionOptionsTest, ServiceDefaultsAreThePapersBest) {
  const RecognitionOptions options = ServiceDefaultRecognitionOptions();
  EXPECT_TRUE(ValidateRecognitionOptions(options).ok());
  EXPECT_EQ(DescribeRecognitionOptions(options),
            "descriptor=good bins=15 sign_mode=per_axis sign_threshold=0.0015 "
            "padding=0.02 color_space=hsv color_weight=0.9 distance=manhattan");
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
