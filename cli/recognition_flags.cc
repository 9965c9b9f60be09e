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

// Parses every word with `parse`, or the default when the flag was not given.
template <class T, class Parse>
absl::StatusOr<std::vector<T>> Values(bool given, const std::string& text,
                                      T fallback, Parse parse) {
  if (!given) return std::vector<T>{fallback};
  std::vector<T> values;
  for (const std::string& word : Words(text)) {
    absl::StatusOr<T> value = parse(word);
    if (!value.ok()) return value.status();
    values.push_back(*value);
  }
  if (values.empty()) return absl::InvalidArgumentError("a flag is empty");
  return values;
}

// The numbers of a flag, or the default when the flag was not given.
absl::StatusOr<std::vector<double>> Numbers(bool given, const std::string& text,
                                            double fallback,
                                            const std::string& flag) {
  if (!given) return std::vector<double>{fallback};
  return ParseValueList(text, flag);
}

std::string Number(double value) { return absl::StrCat(value); }

}  // namespace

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
  for (absl::string_view part : absl::StrSplit(text, ',', absl::SkipEmpty())) {
    double value;
    if (!absl::SimpleAtod(part, &value)) {
      return absl::InvalidArgumentError(flag + " value '" + std::string(part) +
                                        "' is not a number");
    }
    values.push_back(value);
  }
  if (values.empty()) return absl::InvalidArgumentError(flag + " is empty");
  return values;
}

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
  if (groups & kColorSpace) {
    Add(app, color_space_, "--color-space",
        std::string(ColorSpaceName(defaults.color_space)),
        "colour constancy: none, rgb, yuv or hsv");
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
  flag.value = std::move(default_value);
  flag.option = app.add_option(name, flag.value, help)->capture_default_str();
  return flag;
}

bool RecognitionFlags::AnyGiven() const {
  for (const Flag* flag : {&descriptor_, &bins_, &sign_mode_, &sign_threshold_,
                           &padding_, &vfh_radius_, &color_space_,
                           &color_weight_, &distance_, &unknown_threshold_}) {
    if (flag->given()) return true;
  }
  return false;
}

absl::StatusOr<std::vector<RecognitionOptions>> RecognitionFlags::Sweep()
    const {
  const RecognitionOptions& d = defaults_;
  absl::StatusOr<std::vector<ShapeDescriptorKind>> kinds =
      Values(descriptor_.given(), descriptor_.value, d.shape.kind,
             ParseShapeDescriptor);
  absl::StatusOr<std::vector<SignMode>> signs =
      Values(sign_mode_.given(), sign_mode_.value, d.shape.good.sign_mode,
             ParseSignMode);
  absl::StatusOr<std::vector<ColorSpace>> spaces = Values(
      color_space_.given(), color_space_.value, d.color_space, ParseColorSpace);
  absl::StatusOr<std::vector<DistanceFunction>> distances;
  if (distance_.given() && distance_.value == "all") {
    distances = std::vector<DistanceFunction>(kAllDistanceFunctions.begin(),
                                              kAllDistanceFunctions.end());
  } else {
    distances = Values(distance_.given(), distance_.value, d.distance,
                       ParseDistanceFunction);
  }
  absl::StatusOr<std::vector<double>> bins =
      Numbers(bins_.given(), bins_.value, d.shape.good.bins, "--bins");
  absl::StatusOr<std::vector<double>> radii =
      Numbers(vfh_radius_.given(), vfh_radius_.value, d.shape.vfh_normal_radius,
              "--vfh-radius");
  absl::StatusOr<std::vector<double>> weights =
      Numbers(color_weight_.given(), color_weight_.value, d.color_weight,
              "--color-weight");
  for (const absl::Status& status :
       {kinds.status(), signs.status(), spaces.status(), distances.status(),
        bins.status(), radii.status(), weights.status()}) {
    if (!status.ok()) return status;
  }
  for (double b : *bins) {
    if (b != std::floor(b)) {
      return absl::InvalidArgumentError(
          absl::StrCat("--bins value ", b, " is not a whole number"));
    }
  }

  // The scalars that take one value.
  RecognitionOptions base = d;
  const auto scalar = [](const Flag& flag, const char* name,
                         auto& out) -> absl::Status {
    if (!flag.given()) return absl::OkStatus();
    double value;
    if (!absl::SimpleAtod(flag.value, &value)) {
      return absl::InvalidArgumentError(
          absl::StrCat(name, " value '", flag.value, "' is not a number"));
    }
    out = static_cast<std::remove_reference_t<decltype(out)>>(value);
    return absl::OkStatus();
  };
  if (absl::Status s = scalar(sign_threshold_, "--sign-threshold",
                              base.shape.good.sign_threshold);
      !s.ok()) {
    return s;
  }
  if (absl::Status s = scalar(padding_, "--padding", base.shape.good.padding);
      !s.ok()) {
    return s;
  }
  if (unknown_threshold_.given()) {
    float threshold = 0;
    if (absl::Status s =
            scalar(unknown_threshold_, "--unknown-threshold", threshold);
        !s.ok()) {
      return s;
    }
    base.unknown_threshold = threshold;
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
  std::vector<RecognitionOptions> sweep;
  for (const ShapeDescriptorOptions& shape : shapes) {
    for (DistanceFunction distance : *distances) {
      for (ColorSpace space : *spaces) {
        for (double w : *weights) {
          RecognitionOptions options = base;
          options.shape = shape;
          options.distance = distance;
          options.color_space = space;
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
