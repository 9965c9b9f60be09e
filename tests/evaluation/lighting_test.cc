// The lighting experiment: each change of light by value, and the
// evaluation's invariants (the recorded light is the offline result, light
// cannot move a shape-only result, hue survives brightness).
#include "evaluation/lighting.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "evaluation/cross_validation.h"
#include "evaluation/evaluation_dataset.h"
#include "recognition/object_view.h"
#include "tests/test_data.h"

namespace objmem {
namespace {

PointCloud Points(std::vector<uint8_t> rgb) {
  PointCloud cloud;
  cloud.rgb = std::move(rgb);
  for (size_t i = 0; i < cloud.rgb.size() / 3; ++i) {
    cloud.xyz.insert(cloud.xyz.end(), {0.01f * static_cast<float>(i),
                                       0.02f * static_cast<float>(i % 7),
                                       0.03f * static_cast<float>(i % 3)});
  }
  return cloud;
}

// Issue 44 §4: a dataset seen through one noisy camera (--camera-noise):
// every view's colours move by about the noise (the mean |N(0, σ)| is 0.8
// σ, less where 0 and 255 clamp), its points do not, two loads agree, and
// views of one file name get one draw wherever the dataset lies.
TEST(CameraNoiseTest, EveryViewIsSeenThroughOneCameraRepeatably) {
  const std::string samples = testing::SampleDataDir();
  absl::StatusOr<EvaluationDataset> clean = LoadEvaluationDataset(samples);
  absl::StatusOr<EvaluationDataset> noisy = LoadEvaluationDataset(samples, 5);
  absl::StatusOr<EvaluationDataset> again = LoadEvaluationDataset(samples, 5);
  ASSERT_TRUE(clean.ok() && noisy.ok() && again.ok()) << noisy.status();
  ASSERT_EQ(noisy->clouds.size(), clean->clouds.size());
  for (size_t v = 0; v < clean->clouds.size(); ++v) {
    SCOPED_TRACE(clean->files[v]);
    const PointCloud& before = clean->clouds[v];
    const PointCloud& after = noisy->clouds[v];
    EXPECT_EQ(after.xyz, before.xyz);
    EXPECT_EQ(after.rgb, again->clouds[v].rgb);
    ASSERT_EQ(after.rgb.size(), before.rgb.size());
    double moved = 0;
    for (size_t i = 0; i < before.rgb.size(); ++i) {
      moved += std::abs(int{after.rgb[i]} - int{before.rgb[i]});
    }
    moved /= static_cast<double>(before.rgb.size());
    EXPECT_GT(moved, 2.0);
    EXPECT_LT(moved, 4.5);
  }
  // A copy elsewhere is seen through the same draw.
  const testing::TempDir copy;
  std::filesystem::copy(samples, copy.path(),
                        std::filesystem::copy_options::recursive);
  absl::StatusOr<EvaluationDataset> elsewhere =
      LoadEvaluationDataset(copy.path(), 5);
  ASSERT_TRUE(elsewhere.ok()) << elsewhere.status();
  for (size_t v = 0; v < noisy->clouds.size(); ++v) {
    EXPECT_EQ(elsewhere->clouds[v].rgb, noisy->clouds[v].rgb) << v;
  }
  absl::StatusOr<EvaluationDataset> unchanged =
      LoadEvaluationDataset(samples, 0);
  ASSERT_TRUE(unchanged.ok());
  EXPECT_EQ(unchanged->clouds[0].rgb, clean->clouds[0].rgb);
  for (const double bad : {-1.0, 256.0, std::nan("")}) {
    absl::StatusOr<EvaluationDataset> refused =
        LoadEvaluationDataset(samples, bad);
    EXPECT_EQ(refused.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(refused.status().message().find("camera_noise is"),
              std::string::npos)
        << refused.status();
  }
}

TEST(LightChangeTest, BrightnessScalesRoundsAndClamps) {
  const PointCloud cloud = Points({200, 100, 1, 0, 255, 3});
  EXPECT_EQ(ApplyLightChange(cloud, LightChange::kBrightness, 0.5, 1).rgb,
            (std::vector<uint8_t>{100, 50, 1, 0, 128, 2}));
  EXPECT_EQ(ApplyLightChange(cloud, LightChange::kBrightness, 2, 1).rgb,
            (std::vector<uint8_t>{255, 200, 2, 0, 255, 6}));
  EXPECT_EQ(ApplyLightChange(cloud, LightChange::kBrightness, 1, 1).rgb,
            cloud.rgb);
  EXPECT_EQ(ApplyLightChange(cloud, LightChange::kBrightness, 2, 1).xyz,
            cloud.xyz);  // light moves no point
}

TEST(LightChangeTest, TemperatureWarmsRedAndCoolsBlue) {
  const PointCloud grey = Points({100, 100, 100});
  EXPECT_EQ(ApplyLightChange(grey, LightChange::kTemperature, 5, 1).rgb,
            (std::vector<uint8_t>{140, 100, 60}));
  EXPECT_EQ(ApplyLightChange(grey, LightChange::kTemperature, -5, 1).rgb,
            (std::vector<uint8_t>{60, 100, 140}));
  EXPECT_EQ(ApplyLightChange(grey, LightChange::kTemperature, 0, 1).rgb,
            grey.rgb);
}

TEST(LightChangeTest, TheLampBrightensBySeededFalloff) {
  std::vector<uint8_t> rgb(3 * 300, 50);
  const PointCloud cloud = Points(rgb);
  const PointCloud lit = ApplyLightChange(cloud, LightChange::kLamp, 1, 7);
  int brighter = 0, spread = 0;
  for (size_t i = 0; i < lit.rgb.size(); ++i) {
    EXPECT_GE(lit.rgb[i], 50);
    EXPECT_LE(lit.rgb[i], 50 + 128);
    brighter += lit.rgb[i] > 50;
    spread += lit.rgb[i] != lit.rgb[0];
  }
  EXPECT_EQ(brighter, 900);  // every point gets some light
  EXPECT_GT(spread, 0);      // but not the same: it falls off with distance
  EXPECT_EQ(ApplyLightChange(cloud, LightChange::kLamp, 1, 7).rgb, lit.rgb);
  EXPECT_NE(ApplyLightChange(cloud, LightChange::kLamp, 1, 8).rgb, lit.rgb);
  EXPECT_EQ(ApplyLightChange(cloud, LightChange::kLamp, 0, 7).rgb, cloud.rgb);
}

TEST(LightChangeTest, NoiseHasItsSigmaAndItsSeed) {
  const PointCloud grey = Points(std::vector<uint8_t>(3 * 3000, 128));
  const PointCloud noisy = ApplyLightChange(grey, LightChange::kNoise, 10, 3);
  double sum = 0, squares = 0;
  for (uint8_t v : noisy.rgb) {
    sum += v - 128;
    squares += (v - 128.0) * (v - 128.0);
  }
  const double n = static_cast<double>(noisy.rgb.size());
  EXPECT_NEAR(sum / n, 0, 0.5);
  EXPECT_NEAR(std::sqrt(squares / n), 10, 0.5);
  EXPECT_EQ(ApplyLightChange(grey, LightChange::kNoise, 10, 3).rgb, noisy.rgb);
  EXPECT_EQ(ApplyLightChange(grey, LightChange::kNoise, 0, 3).rgb, grey.rgb);
}

TEST(LightChangeTest, BadStrengthsAndNamesAreRefused) {
  const std::pair<LightChange, double> bad[] = {
      {LightChange::kBrightness, 0},   {LightChange::kBrightness, -1},
      {LightChange::kTemperature, 11}, {LightChange::kLamp, -0.5},
      {LightChange::kNoise, -1},       {LightChange::kNoise, std::nan("")}};
  for (const auto& [change, strength] : bad) {
    const absl::Status status = ValidateStrength(change, strength);
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << strength;
  }
  EXPECT_NE(ValidateStrength(LightChange::kBrightness, 0)
                .message()
                .find("brightness k is 0; it must be > 0"),
            std::string::npos);
  for (LightChange change : kAllLightChanges) {
    EXPECT_EQ(*ParseLightChange(LightChangeName(change)), change);
    for (double s : DefaultStrengths(change)) {
      EXPECT_TRUE(ValidateStrength(change, s).ok());
    }
  }
  EXPECT_NE(ParseLightChange("sunlight").status().message().find("sunlight"),
            std::string::npos);
}

// Three categories of random blobs, each of two colours (half its points
// each) and differing only in which: red and green, red and blue, green and
// blue, all of one brightness, with a little noise.
struct Synthetic {
  std::vector<PointCloud> clouds;
  std::vector<int> labels;
  std::vector<int> folds;
};

Synthetic TwoToneDataset() {
  Synthetic data;
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> position(-0.05f, 0.05f);
  std::uniform_int_distribution<int> jitter(-10, 10);
  const int red[3] = {170, 40, 40}, green[3] = {40, 170, 40},
            blue[3] = {40, 40, 170};
  const int* tones[3][2] = {{red, green}, {red, blue}, {green, blue}};
  for (int c = 0; c < 3; ++c) {
    for (int v = 0; v < 12; ++v) {
      PointCloud cloud;
      for (int p = 0; p < 300; ++p) {
        cloud.xyz.insert(cloud.xyz.end(),
                         {position(rng), 2 * position(rng), 3 * position(rng)});
        const int* tone = tones[c][p % 2];
        for (int k = 0; k < 3; ++k) {
          cloud.rgb.push_back(static_cast<uint8_t>(tone[k] + jitter(rng)));
        }
      }
      data.clouds.push_back(std::move(cloud));
      data.labels.push_back(c);
    }
  }
  data.folds = *StratifiedFolds(data.labels, 4, 1);
  return data;
}

RecognitionOptions Colour(ColorSpace space, ColorModel model,
                          std::array<int, 3> bins = {8, 8, 8}) {
  RecognitionOptions options;
  options.shape.good.bins = 5;
  options.color.space = space;
  options.color.model = model;
  options.color.bins = bins;
  options.color_weight = 0.9f;
  return options;
}

TEST(EvaluateLightingTest,
     RecordedLightIsTheOfflineResultAndShapeIgnoresLight) {
  const Synthetic data = TwoToneDataset();
  RecognitionOptions shape_only;
  shape_only.shape.good.bins = 5;
  const std::vector<RecognitionOptions> configurations = {
      shape_only, Colour(ColorSpace::kRgb, ColorModel::kPerPoint),
      Colour(ColorSpace::kHsv, ColorModel::kHistogram)};
  std::vector<LightingCondition> conditions;
  for (LightChange change : kAllLightChanges) {
    for (double s : DefaultStrengths(change)) conditions.push_back({change, s});
  }
  absl::StatusOr<std::vector<LightingResult>> results = EvaluateLighting(
      data.clouds, data.labels, data.folds, configurations, conditions, 9);
  ASSERT_TRUE(results.ok()) << results.status();
  ASSERT_EQ(results->size(), configurations.size() * conditions.size());
  for (size_t c = 0; c < configurations.size(); ++c) {
    std::vector<ObjectView> views;
    for (const PointCloud& cloud : data.clouds) {
      views.push_back(*DescribeObjectView(cloud, configurations[c]));
    }
    const double offline =
        CrossValidate(views, data.labels, data.folds, configurations[c])
            ->accuracy;
    for (size_t k = 0; k < conditions.size(); ++k) {
      const LightingResult& r = (*results)[c * conditions.size() + k];
      EXPECT_EQ(r.condition.change, conditions[k].change);
      if (r.condition.strength == UnchangedStrength(r.condition.change)) {
        EXPECT_EQ(r.accuracy, offline)
            << ColorOptionsName(r.options.color) << " "
            << LightChangeName(r.condition.change);
      }
      if (c == 0) {
        EXPECT_EQ(r.accuracy, offline);  // shape only: light-blind
      }
    }
  }
}

TEST(EvaluateLightingTest, HueAloneSurvivesBrightnessWhereRgbDoesNot) {
  const Synthetic data = TwoToneDataset();
  const RecognitionOptions hue =
      Colour(ColorSpace::kHsv, ColorModel::kHistogram, {8, 1, 1});
  const RecognitionOptions rgb =
      Colour(ColorSpace::kRgb, ColorModel::kPerPoint);
  std::vector<LightingCondition> conditions;
  for (double k : DefaultStrengths(LightChange::kBrightness)) {
    conditions.push_back({LightChange::kBrightness, k});
  }
  absl::StatusOr<std::vector<LightingResult>> results = EvaluateLighting(
      data.clouds, data.labels, data.folds, {hue, rgb}, conditions, 9);
  ASSERT_TRUE(results.ok()) << results.status();
  const size_t unchanged = 3;  // k = 1
  ASSERT_EQ(conditions[unchanged].strength, 1);
  const double hue_recorded = (*results)[unchanged].accuracy;
  const double rgb_recorded =
      (*results)[conditions.size() + unchanged].accuracy;
  EXPECT_EQ(hue_recorded, 1.0);
  EXPECT_EQ(rgb_recorded, 1.0);
  for (size_t k = 0; k < conditions.size(); ++k) {
    EXPECT_EQ((*results)[k].accuracy, hue_recorded)
        << "hue alone at k = " << conditions[k].strength;
  }
  // Darkened to a quarter or brightened threefold, RGB's mean colour moves
  // as near to another category's as to its own (the three means differ by
  // which channel is low).
  EXPECT_LT((*results)[conditions.size() + 0].accuracy, rgb_recorded);
  EXPECT_LT((*results)[conditions.size() + 6].accuracy, rgb_recorded);
}

// Views without colour: light has nothing to change, so a shape-only sweep
// runs cleanly (it once wrote through the empty colour array), and a colour
// configuration is refused naming the view.
TEST(EvaluateLightingTest, ColourlessViewsRunShapeOnlyAndRefuseColour) {
  Synthetic data = TwoToneDataset();
  for (PointCloud& cloud : data.clouds) cloud.rgb.clear();
  const PointCloud unchanged =
      ApplyLightChange(data.clouds[0], LightChange::kLamp, 2, 3);
  EXPECT_EQ(unchanged.xyz, data.clouds[0].xyz);
  EXPECT_TRUE(unchanged.rgb.empty());
  RecognitionOptions shape_only;
  shape_only.shape.good.bins = 5;
  std::vector<LightingCondition> conditions;
  for (LightChange change : kAllLightChanges) {
    for (double s : DefaultStrengths(change)) conditions.push_back({change, s});
  }
  absl::StatusOr<std::vector<LightingResult>> results = EvaluateLighting(
      data.clouds, data.labels, data.folds, {shape_only}, conditions, 9);
  ASSERT_TRUE(results.ok()) << results.status();
  ASSERT_EQ(results->size(), conditions.size());
  for (const LightingResult& r : *results) {
    EXPECT_EQ(r.accuracy, results->front().accuracy);
  }
  absl::StatusOr<std::vector<LightingResult>> colour = EvaluateLighting(
      data.clouds, data.labels, data.folds,
      {shape_only, Colour(ColorSpace::kHsv, ColorModel::kHistogram)},
      conditions, 9);
  EXPECT_EQ(colour.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(colour.status().message().find("view 0"), std::string::npos)
      << colour.status();
}

TEST(EvaluateLightingTest, BadInputIsRefused) {
  const Synthetic data = TwoToneDataset();
  RecognitionOptions shape_only;
  EXPECT_EQ(EvaluateLighting(data.clouds, data.labels, data.folds, {shape_only},
                             {{LightChange::kBrightness, 0}}, 1)
                .status()
                .code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(EvaluateLighting(data.clouds, {0, 1}, data.folds, {shape_only},
                             {{LightChange::kBrightness, 1}}, 1)
                .status()
                .code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace objmem
