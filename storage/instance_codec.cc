#include "storage/instance_codec.h"

namespace objmem::storage {

absl::StatusOr<Instance> DecodeInstance(const StoredInstance& stored) {
  Instance instance;
  instance.id = stored.id;
  instance.label = std::string(stored.label);
  instance.provenance.robot_id = std::string(stored.robot_id);
  instance.provenance.unix_micros = stored.created_unix_micros;
  instance.provenance.event =
      stored.event == 1 ? LearningEvent::kCorrect : LearningEvent::kTeach;
  absl::StatusOr<std::vector<float>> shape =
      FromBytes<float>(stored.shape, "shape");
  if (!shape.ok()) return shape.status();
  absl::StatusOr<std::vector<float>> color =
      FromBytes<float>(stored.color, "color");
  if (!color.ok()) return color.status();
  instance.view.shape = *std::move(shape);
  instance.view.color = *std::move(color);
  return instance;
}

absl::StatusOr<PointCloud> DecodeCloud(std::span<const uint8_t> xyz,
                                       std::span<const uint8_t> rgb) {
  absl::StatusOr<std::vector<float>> points =
      FromBytes<float>(xyz, "cloud_xyz");
  if (!points.ok()) return points.status();
  return PointCloud{*std::move(points),
                    std::vector<uint8_t>(rgb.begin(), rgb.end())};
}

}  // namespace objmem::storage
