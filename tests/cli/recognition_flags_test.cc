// RecognitionFlags: the one mapping from the command line to
// RecognitionOptions, parsed by CLI11 as the programs parse it.
#include "cli/recognition_flags.h"

#include <gtest/gtest.h>

namespace objmem::cli {
namespace {

// Parses `words` (after the program name) on an app with every flag.
struct Parsed {
  CLI::App app{"test"};
  RecognitionFlags flags;
  Parsed(std::vector<std::string> words, const RecognitionOptions& defaults,
         unsigned groups = RecognitionFlags::kAll)
      : flags(app, defaults, groups) {
    std::vector<const char*> argv = {"test"};
    for (const std::string& w : words) argv.push_back(w.c_str());
    app.parse(static_cast<int>(argv.size()), argv.data());
  }
};

TEST(RecognitionFlagsTest, NoFlagsGiveTheDefaults) {
  Parsed parsed({}, ServiceDefaultRecognitionOptions());
  EXPECT_FALSE(parsed.flags.AnyGiven());
  absl::StatusOr<RecognitionOptions> options = parsed.flags.Options();
  ASSERT_TRUE(options.ok()) << options.status();
  EXPECT_EQ(DescribeRecognitionOptions(*options),
            DescribeRecognitionOptions(ServiceDefaultRecognitionOptions()));
  // Another program's defaults: the reference GOOD, shape only.
  Parsed describe({}, RecognitionOptions{});
  EXPECT_EQ(describe.flags.Options()->shape.good.sign_mode,
            SignMode::kReference);
  EXPECT_EQ(describe.flags.Options()->color.space, ColorSpace::kNone);
}

TEST(RecognitionFlagsTest, EveryFlagReachesItsField) {
  Parsed parsed({"--descriptor", "good", "--bins", "7", "--sign-mode",
                 "reference", "--sign-threshold", "0.002", "--padding", "0.01",
                 "--color-space", "yuv", "--color-weight", "0.25", "--distance",
                 "euclidean", "--unknown-threshold", "1.5"},
                ServiceDefaultRecognitionOptions());
  EXPECT_TRUE(parsed.flags.AnyGiven());
  absl::StatusOr<RecognitionOptions> o = parsed.flags.Options();
  ASSERT_TRUE(o.ok()) << o.status();
  EXPECT_EQ(o->shape.good.bins, 7);
  EXPECT_EQ(o->shape.good.sign_mode, SignMode::kReference);
  EXPECT_FLOAT_EQ(o->shape.good.sign_threshold, 0.002f);
  EXPECT_DOUBLE_EQ(o->shape.good.padding, 0.01);
  EXPECT_EQ(o->color.space, ColorSpace::kYuv);
  EXPECT_FLOAT_EQ(o->color_weight, 0.25f);
  EXPECT_EQ(o->distance, DistanceFunction::kEuclidean);
  ASSERT_TRUE(o->unknown_threshold.has_value());
  EXPECT_FLOAT_EQ(*o->unknown_threshold, 1.5f);
  Parsed vfh({"--descriptor", "vfh", "--vfh-radius", "0.03"},
             RecognitionOptions{});
  EXPECT_DOUBLE_EQ(vfh.flags.Options()->shape.vfh_normal_radius, 0.03);
}

TEST(RecognitionFlagsTest, ListsSweepInAFixedOrder) {
  Parsed parsed({"--descriptor", "good,esf", "--bins", "5,15", "--distance",
                 "manhattan,euclidean", "--color-space", "hsv",
                 "--color-weight", "0:1:0.5"},
                RecognitionOptions{});
  absl::StatusOr<std::vector<RecognitionOptions>> sweep = parsed.flags.Sweep();
  ASSERT_TRUE(sweep.ok()) << sweep.status();
  // (good-5, good-15, esf) x 2 distances x 3 weights.
  ASSERT_EQ(sweep->size(), 18u);
  EXPECT_EQ((*sweep)[0].shape.good.bins, 5);
  EXPECT_FLOAT_EQ((*sweep)[0].color_weight, 0.0f);
  EXPECT_FLOAT_EQ((*sweep)[2].color_weight, 1.0f);
  EXPECT_EQ((*sweep)[3].distance, DistanceFunction::kEuclidean);
  EXPECT_EQ((*sweep)[6].shape.good.bins, 15);
  EXPECT_EQ((*sweep)[12].shape.kind, ShapeDescriptorKind::kEsf);
  Parsed all({"--distance", "all"}, RecognitionOptions{});
  EXPECT_EQ(all.flags.Sweep()->size(), kAllDistanceFunctions.size());
  // One configuration wanted, several named.
  absl::StatusOr<RecognitionOptions> one = parsed.flags.Options();
  ASSERT_FALSE(one.ok());
  EXPECT_NE(one.status().message().find("18 configurations"), std::string::npos)
      << one.status();
}

TEST(RecognitionFlagsTest, ColourModelsSweepWithTheirBins) {
  Parsed parsed(
      {"--color-space", "rgb,hsv", "--color-model", "per_point,histogram",
       "--color-bins", "4,8x4x4", "--color-weight", "0.9"},
      RecognitionOptions{});
  absl::StatusOr<std::vector<RecognitionOptions>> sweep = parsed.flags.Sweep();
  ASSERT_TRUE(sweep.ok()) << sweep.status();
  // Per space: per_point once (bins do not vary it), histogram 4 and 8x4x4.
  std::vector<std::string> names;
  for (const RecognitionOptions& o : *sweep) {
    names.push_back(ColorOptionsName(o.color));
  }
  EXPECT_EQ(names,
            (std::vector<std::string>{
                "rgb per_point", "rgb histogram 4", "rgb histogram 8x4x4",
                "hsv per_point", "hsv histogram 4", "hsv histogram 8x4x4"}));
  Parsed one({"--color-model", "mean_color"},
             ServiceDefaultRecognitionOptions());
  EXPECT_EQ(one.flags.Options()->color.model, ColorModel::kMeanColor);
  // A space of none has no model: one configuration, not one per model.
  Parsed none({"--color-space", "none", "--color-weight", "0", "--color-model",
               "per_point,histogram"},
              RecognitionOptions{});
  EXPECT_EQ(none.flags.Sweep()->size(), 1u);
}

TEST(RecognitionFlagsTest, BadValuesNameTheFlag) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--bins", "0"}, "good.bins is 0"},
      {{"--bins", "7.5"}, "--bins value 7.5 is not a whole number"},
      {{"--bins", "many"}, "--bins value 'many' is not a number"},
      {{"--color-space", "cmyk"}, "cmyk"},
      {{"--color-weight", "1.5"}, "color_weight is 1.5"},
      {{"--color-weight", "0.5", "--color-space", "none"},
       "color_space is none"},
      {{"--padding", "wide"}, "--padding value 'wide' is not a number"},
      {{"--distance", "cosine-ish"}, "cosine-ish"},
      {{"--color-space", ","}, "--color-space is empty"},
      {{"--color-weight", ","}, "--color-weight is empty"},
      {{"--color-model", "hist"}, "color model 'hist' is unknown"},
      {{"--color-bins", "8x4"}, "color bins '8x4' are malformed"},
      {{"--color-bins", "0"}, "color_bins is 0"},
      {{"--color-bins", "40"}, "color_bins is 40"},
  };
  for (const auto& [words, message] : cases) {
    Parsed parsed(words, ServiceDefaultRecognitionOptions());
    absl::StatusOr<RecognitionOptions> options = parsed.flags.Options();
    ASSERT_FALSE(options.ok()) << words[0];
    EXPECT_EQ(options.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(options.status().message().find(message), std::string::npos)
        << options.status();
  }
}

TEST(RecognitionFlagsTest, GroupsLeaveOtherFlagsUndefined) {
  CLI::App app{"describe"};
  RecognitionFlags flags(app, RecognitionOptions{},
                         RecognitionFlags::kShape | RecognitionFlags::kColor);
  std::vector<const char*> argv = {"describe", "--distance", "euclidean"};
  EXPECT_THROW(app.parse(3, argv.data()), CLI::ParseError);
}

}  // namespace
}  // namespace objmem::cli
