#include "evaluation/view_descriptions.h"

#include <algorithm>
#include <cstdlib>

#include "absl/strings/str_cat.h"
#include "memory/worker_pool.h"

namespace objmem {
namespace {

// describe(v) for every view v < n, on all cores.
template <typename Describe>
absl::StatusOr<std::vector<std::vector<float>>> DescribeAll(
    size_t n, const Describe& describe) {
  std::vector<absl::StatusOr<std::vector<float>>> described(
      n, absl::UnknownError("not described"));
  WorkerPool::Shared().ParallelFor(
      n, [&](size_t v) { described[v] = describe(v); });
  std::vector<std::vector<float>> out;
  out.reserve(n);
  for (size_t v = 0; v < n; ++v) {
    if (!described[v].ok()) {
      return absl::InvalidArgumentError(absl::StrCat(
          "view ", v,
          " cannot be described: ", described[v].status().message()));
    }
    out.push_back(*std::move(described[v]));
  }
  return out;
}

}  // namespace

absl::StatusOr<std::vector<std::vector<float>>> DescribeShapes(
    const std::vector<PointCloud>& clouds,
    const ShapeDescriptorOptions& options) {
  return DescribeAll(clouds.size(), [&](size_t v) {
    return ComputeShapeDescriptor(clouds[v], options);
  });
}

absl::StatusOr<std::vector<std::vector<float>>> DescribeColors(
    const std::vector<PointCloud>& clouds, const ColorOptions& options) {
  if (options.space == ColorSpace::kNone) {
    return std::vector<std::vector<float>>(clouds.size());
  }
  return DescribeAll(clouds.size(), [&](size_t v) {
    return ComputeColorDescriptor(clouds[v], options);
  });
}

absl::StatusOr<ColorDescriptions> ColorDescriptions::Compute(
    const std::vector<PointCloud>& clouds,
    const std::vector<RecognitionOptions>& configurations) {
  ColorDescriptions descriptions;
  for (const RecognitionOptions& options : configurations) {
    const auto& known = descriptions.colors_;
    if (std::any_of(known.begin(), known.end(), [&](const auto& entry) {
          return entry.first == options.color;
        })) {
      continue;
    }
    absl::StatusOr<std::vector<std::vector<float>>> colors =
        DescribeColors(clouds, options.color);
    if (!colors.ok()) return colors.status();
    descriptions.colors_.emplace_back(options.color, *std::move(colors));
  }
  return descriptions;
}

const std::vector<std::vector<float>>& ColorDescriptions::Of(
    const ColorOptions& options) const {
  for (const auto& [color, descriptors] : colors_) {
    if (color == options) return descriptors;
  }
  std::abort();  // a configuration Compute was not given: a caller's bug
}

}  // namespace objmem
