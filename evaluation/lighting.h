#ifndef OBJMEM_EVALUATION_LIGHTING_H_
#define OBJMEM_EVALUATION_LIGHTING_H_

// The paper's third experiment, simulated and repeatable: the recognition of
// views whose light changed (the paper moves a lamp under the camera). A
// change touches a view's colours only; its shape is the recorded one.

#include <cstdint>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "cloud/point_cloud.h"
#include "recognition/recognition_options.h"

namespace objmem {

// Each change maps every point's R, G, B (8-bit) to new values, rounded to
// the nearest integer and clamped to 0–255:
//  - kBrightness, k > 0: every value × k;
//  - kTemperature, t in [−10, 10]: R × (1 + 0.08·t), G unchanged,
//    B × (1 − 0.08·t); t > 0 is warmer (a tungsten lamp), t < 0 cooler;
//  - kLamp, s >= 0: a lamp at a seeded random position 0.3 m from the view's
//    centroid adds 128·s / (1 + (d / 0.15 m)²) to each value of a point at
//    distance d from it (the near side of the object brightens most);
//  - kNoise, σ >= 0: Gaussian noise of standard deviation σ, seeded, added
//    to each value independently (a sensor's).
enum class LightChange { kBrightness, kTemperature, kLamp, kNoise };

std::string_view LightChangeName(LightChange change);
absl::StatusOr<LightChange> ParseLightChange(std::string_view name);
inline constexpr LightChange kAllLightChanges[] = {
    LightChange::kBrightness, LightChange::kTemperature, LightChange::kLamp,
    LightChange::kNoise};

// The sweep of each change, the unchanged light among them:
//  brightness k 0.25, 0.5, 0.75, 1, 1.5, 2, 3; temperature t −5..5 (5 steps
//  each way); lamp s 0, 0.25, 0.5, 1, 2, 4; noise σ 0, 5, 10, 20.
std::vector<double> DefaultStrengths(LightChange change);

// InvalidArgument naming the change and its limit.
absl::Status ValidateStrength(LightChange change, double strength);

// The strength that leaves a view as recorded (1 for brightness, 0 else).
double UnchangedStrength(LightChange change);

// `cloud` under the changed light; `seed` places the lamp and draws the
// noise, so one seed gives one result. Light moves colours only: a cloud
// without colour comes back as it is. The strength must be valid
// (ValidateStrength).
PointCloud ApplyLightChange(const PointCloud& cloud, LightChange change,
                            double strength, uint64_t seed);

struct LightingCondition {
  LightChange change = LightChange::kBrightness;
  double strength = 1;
};

struct LightingResult {
  RecognitionOptions options;
  LightingCondition condition;
  double accuracy = 0;  // correct / all test views
  std::vector<double> fold_accuracy;
};

// The offline protocol (CrossValidate: `folds` from StratifiedFolds, 1-NN
// trained on the other folds' views as recorded) with each fold's test
// views recognized under every condition, for every configuration: one
// result per (configuration, condition), configuration-major. View v's
// changes use the seed `seed` + v. InvalidArgument for sizes that differ,
// an invalid configuration or strength, or a view that cannot be described.
absl::StatusOr<std::vector<LightingResult>> EvaluateLighting(
    const std::vector<PointCloud>& clouds, const std::vector<int>& labels,
    const std::vector<int>& folds,
    const std::vector<RecognitionOptions>& configurations,
    const std::vector<LightingCondition>& conditions, uint64_t seed);

}  // namespace objmem

#endif  // OBJMEM_EVALUATION_LIGHTING_H_
