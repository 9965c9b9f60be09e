#include "client/describe_command.h"

#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "recognition/cloud_io.h"
#include "recognition/cloud_validation.h"
#include "recognition/color_constancy.h"
#include "recognition/good_descriptor.h"
#include "recognition/shape_descriptor.h"

namespace objmem::cli {
namespace {

struct DescribeArguments {
  std::string descriptor = "good";
  int bins = 15;
  std::string sign_mode = "reference";
  std::string color_space = "none";
  double vfh_radius = 0.06;
  bool json = false;
  std::vector<std::string> files;
};

std::string FormatValue(float v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.9g", v);
  return buffer;
}

// Describes one file; returns the error message, or empty on success.
std::string DescribeFile(const std::string& path,
                         const ShapeDescriptorOptions& shape, ColorSpace space,
                         bool json) {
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
  if (space != ColorSpace::kNone) {
    absl::StatusOr<Color> computed = ComputeColorConstancy(*cloud, space);
    if (!computed.ok()) return std::string(computed.status().message());
    color.assign(computed->begin(), computed->end());
  }

  if (!json) {
    std::string line = path;
    for (float v : values) line += "\t" + FormatValue(v);
    for (float v : color) line += "\t" + FormatValue(v);
    std::cout << line << "\n";
    return "";
  }
  nlohmann::json out;
  out["path"] = path;
  out["descriptor"] = std::string(ShapeDescriptorName(shape.kind));
  out["points"] = cloud->size();
  out["values"] = values;
  if (space != ColorSpace::kNone) {
    out["color_space"] = std::string(ColorSpaceName(space));
    out["color"] = color;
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
  command->add_option("--descriptor", args->descriptor, "good, esf or vfh")
      ->capture_default_str();
  command->add_option("--bins", args->bins, "GOOD bins per projection axis")
      ->capture_default_str();
  command->add_option("--sign-mode", args->sign_mode, "reference or per_axis")
      ->capture_default_str();
  command
      ->add_option("--color-space", args->color_space, "none, rgb, yuv or hsv")
      ->capture_default_str();
  command
      ->add_option("--vfh-radius", args->vfh_radius,
                   "VFH normal estimation radius (m)")
      ->capture_default_str();
  command->add_flag("--json", args->json,
                    "one JSON object per file, with frame and bounding box");
  command->add_option("files", args->files, ".pcd or .ply files")->required();
  command->callback([args, &run] {
    run = [args]() -> int {
      ShapeDescriptorOptions shape;
      absl::StatusOr<ShapeDescriptorKind> kind =
          ParseShapeDescriptor(args->descriptor);
      absl::StatusOr<SignMode> sign = ParseSignMode(args->sign_mode);
      absl::StatusOr<ColorSpace> space = ParseColorSpace(args->color_space);
      for (const absl::Status& status :
           {kind.status(), sign.status(), space.status()}) {
        if (!status.ok()) {
          std::cerr << "objmem describe: " << status.message() << "\n";
          return 2;
        }
      }
      shape.kind = *kind;
      shape.good.bins = args->bins;
      shape.good.sign_mode = *sign;
      shape.vfh_normal_radius = args->vfh_radius;
      if (absl::Status valid = ValidateShapeDescriptorOptions(shape);
          !valid.ok()) {
        std::cerr << "objmem describe: " << valid.message() << "\n";
        return 2;
      }
      int failures = 0;
      for (const std::string& path : args->files) {
        const std::string error = DescribeFile(path, shape, *space, args->json);
        if (!error.empty()) {
          std::cerr << "objmem describe: " << error << "\n";
          ++failures;
        }
      }
      return failures == 0 ? 0 : 1;
    };
  });
}

}  // namespace objmem::cli
