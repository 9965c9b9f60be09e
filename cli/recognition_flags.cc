#include "cli/recognition_flags.h"

#include <cmath>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"

namespace objmem::cli {
namespace {

// The values of a flag that names words: a comma-separated list.
std::vector<std::string> Words(const std::string& text) {
  return absl::StrSplit(text, ',', absl::SkipEmpty());
}

// A sweep value list: "0:1:0.1" (inclusive), "0.2,0.5" or "0.9".
// InvalidArgument naming `flag`.
absl::StatusOr<std::vector<double>> ParseValueList(const std::string& text,
                                                   const std::string& flag) {
  std::vector<double> values;
  const std::vector<std::string> range = absl::StrSplit(text, ':');
  if (range.size() == 3) {
    double start, stop, step;
    if (!absl::SimpleAtod(range[0], &start) ||
        !absl::SimpleAtod(range[1], &stop) ||
        !absl::SimpleAtod(range[2], &step) || step <= 0) {
      return absl::InvalidArgumentError(
          flag + " range must be START:STOP:STEP with STEP > 0");
    }
    for (int i = 0; start + i * step <= stop + 1e-9; ++i) {
      values.push_back(std::round((start + i * step) * 1e6) / 1e6);
    }
    return values;
  }
  for (const std::string& part : Words(text)) {
    double value;
    if (!absl::SimpleAtod(part, &value)) {
      return absl::InvalidArgumentError(flag + " value '" + part +
                                        "' is not a number");
    }
    values.push_back(value);
  }
  if (values.empty()) {
    return absl::InvalidArgumentError(flag + " is empty");
  }
  return values;
}

// Each helper takes a RecognitionFlags::Flag (given(), value, name).

// Parses every word with `parse`, or the default when the flag was not given.
template <class Flag, class T, class Parse>
absl::StatusOr<std::vector<T>> Values(const Flag& flag, T fallback,
                                      Parse parse) {
  if (!flag.given()) return std::vector<T>{fallback};
  std::vector<T> values;
  for (const std::string& word : Words(flag.value)) {
    absl::StatusOr<T> value = parse(word);
    if (!value.ok()) return value.status();
    values.push_back(*value);
  }
  if (values.empty()) {
    return absl::InvalidArgumentError(flag.name + " is empty");
  }
  return values;
}

// The numbers of a flag, or the default when the flag was not given.
template <class Flag>
absl::StatusOr<std::vector<double>> Numbers(const Flag& flag, double fallback) {
  if (!flag.given()) return std::vector<double>{fallback};
  return ParseValueList(flag.value, flag.name);
}

// The one number of a flag, or the default when the flag was not given.
template <class Flag>
absl::StatusOr<double> Scalar(const Flag& flag, double fallback) {
  if (!flag.given()) return fallback;
  double value;
  if (!absl::SimpleAtod(flag.value, &value)) {
    return absl::InvalidArgumentError(
        absl::StrCat(flag.name, " value '", flag.value, "' is not a number"));
  }
  return value;
}

std::string Number(double value) { return absl::StrCat(value); }

}  // namespace

RecognitionFlags::RecognitionFlags(CLI::App& app,
                                   const RecognitionOptions& defaults,
                                   unsigned groups)
    : defaults_(defaults) {
  const ShapeDescriptorOptions& shape = defaults.shape;
  if (groups & kShape) {
    Add(app, descriptor_, "--descriptor",
        std::string(ShapeDescriptorName(shape.kind)), "good, esf or vfh");
    Add(app, bins_, "--bins", Number(shape.good.bins),
        "GOOD bins per projection axis");
    Add(app, sign_mode_, "--sign-mode",
        std::string(SignModeName(shape.good.sign_mode)),
        "GOOD sign disambiguation: reference or per_axis");
    Add(app, sign_threshold_, "--sign-threshold",
        Number(shape.good.sign_threshold), "GOOD sign threshold (m)");
    Add(app, padding_, "--padding", Number(shape.good.padding),
        "GOOD padding (m)");
    Add(app, vfh_radius_, "--vfh-radius", Number(shape.vfh_normal_radius),
        "VFH normal estimation radius (m)");
  }
  if (groups & kColor) {
    Add(app, color_space_, "--color-space",
        std::string(ColorSpaceName(defaults.color.space)),
        "colour space: none, rgb, yuv or hsv");
    Add(app, color_model_, "--color-model",
        std::string(ColorModelName(defaults.color.model)),
        "colour model: per_point (the paper's), mean_color, histogram, "
        "uniform_histogram or noise_floor_histogram");
    Add(app, color_bins_, "--color-bins", ColorBinsName(defaults.color.bins),
        "histogram bins per channel: N or NxNxN (e.g. 8x4x4)");
  }
  if (groups & kColorWeight) {
    Add(app, color_weight_, "--color-weight", Number(defaults.color_weight),
        "w of D = (1 - w) d_shape + w d_colour, in [0, 1]");
  }
  if (groups & kDistance) {
    Add(app, distance_, "--distance",
        std::string(DistanceFunctionName(defaults.distance)),
        "one of the 14 distance functions (a list, or all)");
  }
  if (groups & kUnknown) {
    Flag& unknown = Add(
        app, unknown_threshold_, "--unknown-threshold",
        defaults.unknown_threshold ? Number(*defaults.unknown_threshold) : "",
        "nearest distance above which a view is unknown (default: none)");
    if (!defaults.unknown_threshold) unknown.option->default_str("");
  }
}

RecognitionFlags::Flag& RecognitionFlags::Add(CLI::App& app, Flag& flag,
                                              const std::string& name,
                                              std::string default_value,
                                              const std::string& help) {
  flag.name = name;
  flag.value = std::move(default_value);
  flag.option = app.add_option(name, flag.value, help)->capture_default_str();
  return flag;
}

bool RecognitionFlags::AnyGiven(unsigned groups) const {
  const std::pair<const Flag*, Group> flags[] = {
      {&descriptor_, kShape},  {&bins_, kShape},
      {&sign_mode_, kShape},   {&sign_threshold_, kShape},
      {&padding_, kShape},     {&vfh_radius_, kShape},
      {&color_space_, kColor}, {&color_model_, kColor},
      {&color_bins_, kColor},  {&color_weight_, kColorWeight},
      {&distance_, kDistance}, {&unknown_threshold_, kUnknown}};
  for (const auto& [flag, group] : flags) {
    if ((groups & group) && flag->given()) return true;
  }
  return false;
}

absl::StatusOr<std::vector<RecognitionOptions>> RecognitionFlags::Sweep()
    const {
  const RecognitionOptions& d = defaults_;
  absl::StatusOr<std::vector<ShapeDescriptorKind>> kinds =
      Values(descriptor_, d.shape.kind, ParseShapeDescriptor);
  absl::StatusOr<std::vector<SignMode>> signs =
      Values(sign_mode_, d.shape.good.sign_mode, ParseSignMode);
  absl::StatusOr<std::vector<ColorSpace>> spaces =
      Values(color_space_, d.color.space, ParseColorSpace);
  absl::StatusOr<std::vector<ColorModel>> models =
      Values(color_model_, d.color.model, ParseColorModel);
  absl::StatusOr<std::vector<std::array<int, 3>>> color_bins =
      Values(color_bins_, d.color.bins, ParseColorBins);
  absl::StatusOr<std::vector<DistanceFunction>> distances;
  if (distance_.given() && distance_.value == "all") {
    distances = std::vector<DistanceFunction>(kAllDistanceFunctions.begin(),
                                              kAllDistanceFunctions.end());
  } else {
    distances = Values(distance_, d.distance, ParseDistanceFunction);
  }
  absl::StatusOr<std::vector<double>> bins = Numbers(bins_, d.shape.good.bins);
  absl::StatusOr<std::vector<double>> radii =
      Numbers(vfh_radius_, d.shape.vfh_normal_radius);
  absl::StatusOr<std::vector<double>> weights =
      Numbers(color_weight_, d.color_weight);
  absl::StatusOr<double> sign_threshold =
      Scalar(sign_threshold_, d.shape.good.sign_threshold);
  absl::StatusOr<double> padding = Scalar(padding_, d.shape.good.padding);
  absl::StatusOr<double> unknown = Scalar(unknown_threshold_, 0);
  for (const absl::Status& status :
       {kinds.status(), signs.status(), spaces.status(), models.status(),
        color_bins.status(), distances.status(), bins.status(), radii.status(),
        weights.status(), sign_threshold.status(), padding.status(),
        unknown.status()}) {
    if (!status.ok()) return status;
  }
  for (double b : *bins) {
    if (b != std::floor(b)) {
      return absl::InvalidArgumentError(
          absl::StrCat("--bins value ", b, " is not a whole number"));
    }
  }
  // The scalars take one value each.
  RecognitionOptions base = d;
  base.shape.good.sign_threshold = static_cast<float>(*sign_threshold);
  base.shape.good.padding = *padding;
  if (unknown_threshold_.given()) {
    base.unknown_threshold = static_cast<float>(*unknown);
  }

  std::vector<ShapeDescriptorOptions> shapes;
  for (ShapeDescriptorKind kind : *kinds) {
    ShapeDescriptorOptions shape = base.shape;
    shape.kind = kind;
    if (kind == ShapeDescriptorKind::kGood) {
      for (SignMode sign : *signs) {
        for (double b : *bins) {
          shape.good.sign_mode = sign;
          shape.good.bins = static_cast<int>(b);
          shapes.push_back(shape);
        }
      }
    } else if (kind == ShapeDescriptorKind::kVfh) {
      for (double r : *radii) {
        shape.vfh_normal_radius = r;
        shapes.push_back(shape);
      }
    } else {
      shapes.push_back(shape);
    }
  }
  // The colour descriptions: the bins vary a histogram only, and a space of
  // none has no model.
  std::vector<ColorOptions> colors;
  for (ColorSpace space : *spaces) {
    for (ColorModel model : *models) {
      for (const std::array<int, 3>& b : *color_bins) {
        ColorOptions color = base.color;
        color.space = space;
        color.model = model;
        color.bins = b;
        const bool repeat =
            (!IsColorHistogram(model) && b != color_bins->front()) ||
            (space == ColorSpace::kNone &&
             (model != models->front() || b != color_bins->front()));
        if (!repeat) colors.push_back(color);
      }
    }
  }
  std::vector<RecognitionOptions> sweep;
  for (const ShapeDescriptorOptions& shape : shapes) {
    for (DistanceFunction distance : *distances) {
      for (const ColorOptions& color : colors) {
        for (double w : *weights) {
          RecognitionOptions options = base;
          options.shape = shape;
          options.distance = distance;
          options.color = color;
          options.color_weight = static_cast<float>(w);
          if (absl::Status valid = ValidateRecognitionOptions(options);
              !valid.ok()) {
            return valid;
          }
          sweep.push_back(options);
        }
      }
    }
  }
  return sweep;
}

absl::StatusOr<RecognitionOptions> RecognitionFlags::Options() const {
  absl::StatusOr<std::vector<RecognitionOptions>> sweep = Sweep();
  if (!sweep.ok()) return sweep.status();
  if (sweep->size() != 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("the flags name ", sweep->size(),
                     " configurations; this command takes one value of each"));
  }
  return sweep->front();
}

}  // namespace objmem::cli
