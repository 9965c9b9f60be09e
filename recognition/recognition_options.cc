#include "recognition/recognition_options.h"

#include <cmath>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "cloud/float_text.h"

namespace objmem {

RecognitionOptions ServiceDefaultRecognitionOptions() {
  RecognitionOptions options;
  options.shape.good.bins = 15;
  options.shape.good.sign_mode = SignMode::kPerAxis;
  options.color.space = ColorSpace::kHsv;
  options.color.model = ColorModel::kHistogram;
  options.color.bins = {8, 8, 8};
  options.color_weight = 0.9f;
  options.distance = DistanceFunction::kManhattan;
  return options;
}

absl::Status ValidateRecognitionOptions(const RecognitionOptions& options) {
  if (absl::Status shape = ValidateShapeDescriptorOptions(options.shape);
      !shape.ok()) {
    return shape;
  }
  if (!(options.color_weight >= 0 && options.color_weight <= 1)) {
    return absl::InvalidArgumentError(
        absl::StrCat("color_weight is ", FloatText(options.color_weight),
                     "; it must be in [0, 1]"));
  }
  if (options.color_weight > 0 && options.color.space == ColorSpace::kNone) {
    return absl::InvalidArgumentError(
        absl::StrCat("color_weight is ", FloatText(options.color_weight),
                     " but color_space is none; choose rgb, yuv or hsv"));
  }
  if (absl::Status color = ValidateColorOptions(options.color); !color.ok()) {
    return color;
  }
  if (options.unknown_threshold &&
      !(*options.unknown_threshold >= 0 &&
        std::isfinite(*options.unknown_threshold))) {
    return absl::InvalidArgumentError(absl::StrCat(
        "unknown_threshold is ", FloatText(*options.unknown_threshold),
        "; it must be a finite value >= 0"));
  }
  return absl::OkStatus();
}

std::string DescribeRecognitionOptions(const RecognitionOptions& options) {
  std::string out = absl::StrCat(
      "descriptor=", std::string(ShapeDescriptorName(options.shape.kind)));
  switch (options.shape.kind) {
    case ShapeDescriptorKind::kGood:
      absl::StrAppend(
          &out, " bins=", options.shape.good.bins, " sign_mode=",
          std::string(SignModeName(options.shape.good.sign_mode)),
          " sign_threshold=", FloatText(options.shape.good.sign_threshold),
          " padding=", options.shape.good.padding);
      break;
    case ShapeDescriptorKind::kEsf:
      break;
    case ShapeDescriptorKind::kVfh:
      absl::StrAppend(&out, " normal_radius=", options.shape.vfh_normal_radius);
      break;
  }
  absl::StrAppend(
      &out, " color_space=", std::string(ColorSpaceName(options.color.space)));
  // A memory described before the colour models existed has none: it reads
  // as per_point, the default.
  if (options.color.space != ColorSpace::kNone) {
    absl::StrAppend(&out, " color_model=",
                    std::string(ColorModelName(options.color.model)));
    if (IsColorHistogram(options.color.model)) {
      absl::StrAppend(&out, " color_bins=", ColorBinsName(options.color.bins));
    }
  }
  absl::StrAppend(
      &out, " color_weight=", FloatText(options.color_weight),
      " distance=", std::string(DistanceFunctionName(options.distance)));
  if (options.unknown_threshold) {
    absl::StrAppend(
        &out, " unknown_threshold=", FloatText(*options.unknown_threshold));
  }
  return out;
}

absl::StatusOr<RecognitionOptions> ParseRecognitionOptions(
    std::string_view description) {
  RecognitionOptions options;
  for (absl::string_view token :
       absl::StrSplit(absl::string_view(description.data(), description.size()),
                      ' ', absl::SkipEmpty())) {
    const std::pair<std::string, std::string> kv =
        absl::StrSplit(token, absl::MaxSplits('=', 1));
    const std::string& key = kv.first;
    const std::string& value = kv.second;
    const auto bad = [&] {
      return absl::InvalidArgumentError(absl::StrCat(
          "configuration token '", std::string(token), "' is malformed"));
    };
    bool ok = true;
    if (key == "descriptor") {
      absl::StatusOr<ShapeDescriptorKind> kind = ParseShapeDescriptor(value);
      if (!kind.ok()) return kind.status();
      options.shape.kind = *kind;
    } else if (key == "bins") {
      ok = absl::SimpleAtoi(value, &options.shape.good.bins);
    } else if (key == "sign_mode") {
      absl::StatusOr<SignMode> mode = ParseSignMode(value);
      if (!mode.ok()) return mode.status();
      options.shape.good.sign_mode = *mode;
    } else if (key == "sign_threshold") {
      ok = absl::SimpleAtof(value, &options.shape.good.sign_threshold);
    } else if (key == "padding") {
      ok = absl::SimpleAtod(value, &options.shape.good.padding);
    } else if (key == "normal_radius") {
      ok = absl::SimpleAtod(value, &options.shape.vfh_normal_radius);
    } else if (key == "color_space") {
      absl::StatusOr<ColorSpace> space = ParseColorSpace(value);
      if (!space.ok()) return space.status();
      options.color.space = *space;
    } else if (key == "color_model") {
      absl::StatusOr<ColorModel> model = ParseColorModel(value);
      if (!model.ok()) return model.status();
      options.color.model = *model;
    } else if (key == "color_bins") {
      absl::StatusOr<std::array<int, 3>> bins = ParseColorBins(value);
      if (!bins.ok()) return bins.status();
      options.color.bins = *bins;
    } else if (key == "color_weight") {
      ok = absl::SimpleAtof(value, &options.color_weight);
    } else if (key == "distance") {
      absl::StatusOr<DistanceFunction> distance = ParseDistanceFunction(value);
      if (!distance.ok()) return distance.status();
      options.distance = *distance;
    } else if (key == "unknown_threshold") {
      float threshold;
      ok = absl::SimpleAtof(value, &threshold);
      options.unknown_threshold = threshold;
    } else {
      ok = false;
    }
    if (!ok) return bad();
  }
  if (absl::Status valid = ValidateRecognitionOptions(options); !valid.ok()) {
    return valid;
  }
  return options;
}

}  // namespace objmem
