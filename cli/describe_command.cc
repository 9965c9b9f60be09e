#include "cli/describe_command.h"

#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/recognition_flags.h"
#include "cloud/float_text.h"
#include "cloud_io/cloud_io.h"
#include "recognition/cloud_validation.h"
#include "recognition/color_descriptor.h"
#include "recognition/good_descriptor.h"
#include "recognition/shape_descriptor.h"

namespace objmem::cli {
namespace {

struct DescribeArguments {
  bool json = false;
  std::vector<std::string> files;
  // The authors' reference GOOD by default (RecognitionOptions' defaults).
  std::unique_ptr<RecognitionFlags> recognition;
};

// Describes one file; returns the error message, or empty on success.
std::string DescribeFile(const std::string& path,
                         const ShapeDescriptorOptions& shape,
                         const ColorOptions& color_options, bool json) {
  absl::StatusOr<PointCloud> loaded = LoadPointCloudFile(path);
  if (!loaded.ok()) return std::string(loaded.status().message());
  absl::StatusOr<PointCloud> cloud = PrepareCloud(*std::move(loaded));
  if (!cloud.ok()) return std::string(cloud.status().message());

  std::vector<float> values;
  std::unique_ptr<GoodDescriptor> good;
  if (shape.kind == ShapeDescriptorKind::kGood) {
    absl::StatusOr<GoodDescriptor> computed =
        ComputeGoodDescriptor(*cloud, shape.good);
    if (!computed.ok()) return std::string(computed.status().message());
    good = std::make_unique<GoodDescriptor>(*std::move(computed));
    values = good->histogram;
  } else {
    absl::StatusOr<std::vector<float>> computed =
        ComputeShapeDescriptor(*cloud, shape);
    if (!computed.ok()) return std::string(computed.status().message());
    values = *std::move(computed);
  }
  std::vector<float> color;
  if (color_options.space != ColorSpace::kNone) {
    absl::StatusOr<std::vector<float>> computed =
        ComputeColorDescriptor(*cloud, color_options);
    if (!computed.ok()) return std::string(computed.status().message());
    color = *std::move(computed);
  }

  if (!json) {
    std::string line = path;
    for (float v : values) line += "\t" + FloatText(v);
    for (float v : color) line += "\t" + FloatText(v);
    std::cout << line << "\n";
    return "";
  }
  nlohmann::json out;
  out["path"] = path;
  out["descriptor"] = std::string(ShapeDescriptorName(shape.kind));
  out["points"] = cloud->size();
  out["values"] = JsonFloats(values);
  if (color_options.space != ColorSpace::kNone) {
    out["color_space"] = std::string(ColorSpaceName(color_options.space));
    out["color_model"] = std::string(ColorModelName(color_options.model));
    if (IsColorHistogram(color_options.model)) {
      out["color_bins"] = ColorBinsName(color_options.bins);
    }
    out["color"] = JsonFloats(color);
  }
  if (good) {
    out["bins"] = shape.good.bins;
    out["sign_mode"] = std::string(SignModeName(shape.good.sign_mode));
    out["reference_frame"] = {{"transform", good->transform}};
    out["bounding_box"] = {{"center", good->bbox_center},
                           {"dimensions", good->bbox_dimensions}};
    std::vector<std::string> order;
    for (Projection p : good->order) order.emplace_back(ProjectionName(p));
    out["projection_order"] = order;
  }
  std::cout << out.dump() << "\n";
  return "";
}

}  // namespace

void AddDescribeCommand(CLI::App& app, std::function<int()>& run) {
  auto args = std::make_shared<DescribeArguments>();
  CLI::App* command = app.add_subcommand(
      "describe",
      "Print the shape (and colour) descriptor of point cloud files");
  args->recognition = std::make_unique<RecognitionFlags>(
      *command, RecognitionOptions{},
      RecognitionFlags::kShape | RecognitionFlags::kColor);
  command->add_flag("--json", args->json,
                    "one JSON object per file, with frame and bounding box");
  command->add_option("files", args->files, ".pcd or .ply files")->required();
  command->callback([args, &run] {
    run = [args]() -> int {
      absl::StatusOr<RecognitionOptions> options = args->recognition->Options();
      if (!options.ok()) {
        std::cerr << "objmem-lab describe: " << options.status().message()
                  << "\n";
        return 2;
      }
      int failures = 0;
      for (const std::string& path : args->files) {
        const std::string error =
            DescribeFile(path, options->shape, options->color, args->json);
        if (!error.empty()) {
          std::cerr << "objmem-lab describe: " << error << "\n";
          ++failures;
        }
      }
      return failures == 0 ? 0 : 1;
    };
  });
}

}  // namespace objmem::cli
