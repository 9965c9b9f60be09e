#include "evaluation/lighting.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <utility>

#include "absl/strings/str_cat.h"
#include "evaluation/cross_validation.h"
#include "evaluation/view_descriptions.h"
#include "memory/worker_pool.h"
#include "recognition/color_descriptor.h"
#include "recognition/object_view.h"
#include "recognition/shape_descriptor.h"

namespace objmem {
namespace {

uint8_t Clamp(double value) {
  return static_cast<uint8_t>(std::clamp(std::round(value), 0.0, 255.0));
}

constexpr double kLampDistance = 0.3;  // m from the centroid
constexpr double kLampReach = 0.15;    // m: the falloff's half-distance

// Sets the colour of every view from `clouds` under `color` (nothing
// without a colour space).
absl::Status SetColors(const std::vector<PointCloud>& clouds,
                       const ColorOptions& color,
                       std::vector<ObjectView>& views) {
  if (color.space == ColorSpace::kNone) return absl::OkStatus();
  absl::StatusOr<std::vector<std::vector<float>>> colors =
      DescribeColors(clouds, color);
  if (!colors.ok()) return colors.status();
  for (size_t v = 0; v < views.size(); ++v) {
    views[v].color = std::move((*colors)[v]);
  }
  return absl::OkStatus();
}

}  // namespace

std::string_view LightChangeName(LightChange change) {
  switch (change) {
    case LightChange::kBrightness:
      return "brightness";
    case LightChange::kTemperature:
      return "temperature";
    case LightChange::kLamp:
      return "lamp";
    case LightChange::kNoise:
      return "noise";
  }
  return "?";
}

absl::StatusOr<LightChange> ParseLightChange(std::string_view name) {
  for (LightChange change : kAllLightChanges) {
    if (LightChangeName(change) == name) return change;
  }
  return absl::InvalidArgumentError(absl::StrCat(
      "light change '", std::string(name),
      "' is unknown; expected brightness, temperature, lamp or noise"));
}

std::vector<double> DefaultStrengths(LightChange change) {
  switch (change) {
    case LightChange::kBrightness:
      return {0.25, 0.5, 0.75, 1, 1.5, 2, 3};
    case LightChange::kTemperature:
      return {-5, -4, -3, -2, -1, 0, 1, 2, 3, 4, 5};
    case LightChange::kLamp:
      return {0, 0.25, 0.5, 1, 2, 4};
    case LightChange::kNoise:
      return {0, 5, 10, 20};
  }
  return {};
}

double UnchangedStrength(LightChange change) {
  return change == LightChange::kBrightness ? 1 : 0;
}

absl::Status ValidateStrength(LightChange change, double strength) {
  const std::string name(LightChangeName(change));
  if (!std::isfinite(strength)) {
    return absl::InvalidArgumentError(
        absl::StrCat(name, " strength is ", strength, "; it must be finite"));
  }
  switch (change) {
    case LightChange::kBrightness:
      if (strength <= 0) {
        return absl::InvalidArgumentError(absl::StrCat(
            "brightness k is ", strength, "; it must be > 0 (1 = unchanged)"));
      }
      break;
    case LightChange::kTemperature:
      if (std::fabs(strength) > 10) {
        return absl::InvalidArgumentError(absl::StrCat(
            "temperature t is ", strength, "; it must be in [-10, 10]"));
      }
      break;
    case LightChange::kLamp:
    case LightChange::kNoise:
      if (strength < 0) {
        return absl::InvalidArgumentError(
            absl::StrCat(name, " strength is ", strength, "; it must be >= 0"));
      }
      break;
  }
  return absl::OkStatus();
}

PointCloud ApplyLightChange(const PointCloud& cloud, LightChange change,
                            double strength, uint64_t seed) {
  PointCloud out = cloud;
  if (!cloud.has_color()) return out;
  const size_t n = cloud.size();
  uint8_t* rgb = out.rgb.data();
  switch (change) {
    case LightChange::kBrightness:
      for (size_t i = 0; i < 3 * n; ++i) rgb[i] = Clamp(rgb[i] * strength);
      break;
    case LightChange::kTemperature: {
      const double gain[3] = {1 + 0.08 * strength, 1, 1 - 0.08 * strength};
      for (size_t i = 0; i < 3 * n; ++i) rgb[i] = Clamp(rgb[i] * gain[i % 3]);
      break;
    }
    case LightChange::kLamp: {
      double center[3] = {0, 0, 0};
      for (size_t i = 0; i < n; ++i) {
        for (int c = 0; c < 3; ++c) center[c] += cloud.xyz[3 * i + c];
      }
      std::mt19937_64 rng(seed);
      std::normal_distribution<double> normal(0, 1);
      double direction[3], norm = 0;
      for (double& d : direction) {
        d = normal(rng);
        norm += d * d;
      }
      norm = std::sqrt(norm);
      double lamp[3];
      for (int c = 0; c < 3; ++c) {
        lamp[c] = center[c] / static_cast<double>(n) +
                  kLampDistance * direction[c] / norm;
      }
      for (size_t i = 0; i < n; ++i) {
        double d2 = 0;
        for (int c = 0; c < 3; ++c) {
          const double d = cloud.xyz[3 * i + c] - lamp[c];
          d2 += d * d;
        }
        const double added =
            128 * strength / (1 + d2 / (kLampReach * kLampReach));
        for (int c = 0; c < 3; ++c) {
          rgb[3 * i + c] = Clamp(rgb[3 * i + c] + added);
        }
      }
      break;
    }
    case LightChange::kNoise: {
      std::mt19937_64 rng(seed);
      std::normal_distribution<double> noise(0, strength > 0 ? strength : 1);
      if (strength > 0) {
        for (size_t i = 0; i < 3 * n; ++i) rgb[i] = Clamp(rgb[i] + noise(rng));
      }
      break;
    }
  }
  return out;
}

absl::StatusOr<std::vector<LightingResult>> EvaluateLighting(
    const std::vector<PointCloud>& clouds, const std::vector<int>& labels,
    const std::vector<int>& folds,
    const std::vector<RecognitionOptions>& configurations,
    const std::vector<LightingCondition>& conditions, uint64_t seed) {
  if (clouds.size() != labels.size() || clouds.size() != folds.size()) {
    return absl::InvalidArgumentError(
        "clouds, labels and folds differ in size");
  }
  for (const LightingCondition& condition : conditions) {
    if (absl::Status valid =
            ValidateStrength(condition.change, condition.strength);
        !valid.ok()) {
      return valid;
    }
  }
  const size_t n = clouds.size();
  // The views as recorded, per configuration; light moves colours only, so
  // each shape is described once for the configurations that share it.
  std::vector<
      std::pair<ShapeDescriptorOptions, std::vector<std::vector<float>>>>
      shapes;
  std::vector<std::vector<ObjectView>> recorded(configurations.size());
  for (size_t c = 0; c < configurations.size(); ++c) {
    const RecognitionOptions& options = configurations[c];
    if (absl::Status valid = ValidateRecognitionOptions(options); !valid.ok()) {
      return valid;
    }
    auto shape = std::find_if(shapes.begin(), shapes.end(), [&](const auto& s) {
      return s.first == options.shape;
    });
    if (shape == shapes.end()) {
      absl::StatusOr<std::vector<std::vector<float>>> described =
          DescribeShapes(clouds, options.shape);
      if (!described.ok()) return described.status();
      shape =
          shapes.emplace(shapes.end(), options.shape, *std::move(described));
    }
    recorded[c].resize(n);
    for (size_t v = 0; v < n; ++v) recorded[c][v].shape = shape->second[v];
    if (absl::Status colored = SetColors(clouds, options.color, recorded[c]);
        !colored.ok()) {
      return colored;
    }
  }
  // Shape alone is the same under every light: nothing to change.
  const bool any_color =
      std::any_of(configurations.begin(), configurations.end(),
                  [](const RecognitionOptions& o) {
                    return o.color.space != ColorSpace::kNone;
                  });
  // One condition at a time: its changed clouds, then every configuration.
  std::vector<std::vector<LightingResult>> by_configuration(
      configurations.size());
  for (const LightingCondition& condition : conditions) {
    std::vector<PointCloud> changed(any_color ? n : 0);
    WorkerPool::Shared().ParallelFor(changed.size(), [&](size_t v) {
      changed[v] = ApplyLightChange(clouds[v], condition.change,
                                    condition.strength, seed + v);
    });
    for (size_t c = 0; c < configurations.size(); ++c) {
      const RecognitionOptions& options = configurations[c];
      std::vector<ObjectView> queries = recorded[c];
      if (absl::Status colored = SetColors(changed, options.color, queries);
          !colored.ok()) {
        return colored;
      }
      absl::StatusOr<CrossValidationResult> validated =
          CrossValidate(recorded[c], labels, folds, options, &queries);
      if (!validated.ok()) return validated.status();
      by_configuration[c].push_back(LightingResult{
          options, condition, validated->accuracy, validated->fold_accuracy});
    }
  }
  std::vector<LightingResult> results;
  for (std::vector<LightingResult>& list : by_configuration) {
    results.insert(results.end(), list.begin(), list.end());
  }
  return results;
}

}  // namespace objmem
