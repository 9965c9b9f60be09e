#include "storage/instance_codec.h"

namespace objmem::storage {

absl::StatusOr<Instance> DecodeInstance(const StoredInstance& stored) {
  Instance instance;
  instance.id = stored.id;
  instance.label = std::string(stored.label);
  instance.provenance.robot_id = std::string(stored.robot_id);
  instance.provenance.unix_micros = stored.created_unix_micros;
  absl::StatusOr<LearningEvent> event = EventFromCode(stored.event);
  if (!event.ok()) return event.status();
  instance.provenance.event = *event;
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

absl::StatusOr<LearningEvent> EventFromCode(int64_t code) {
  switch (code) {
    case 0:
      return LearningEvent::kTeach;
    case 1:
      return LearningEvent::kCorrect;
    default:
      return absl::FailedPreconditionError(
          absl::StrCat("learning event code ", code,
                       " is not 0 (teach) or 1 (correct) "
                       "(corrupt database)"));
  }
}

absl::StatusOr<LoggedChange::Kind> ChangeKindFromCode(int64_t code) {
  switch (code) {
    case static_cast<int64_t>(LoggedChange::Kind::kInsert):
    case static_cast<int64_t>(LoggedChange::Kind::kDelete):
    case static_cast<int64_t>(LoggedChange::Kind::kForget):
      return static_cast<LoggedChange::Kind>(code);
    default:
      return absl::FailedPreconditionError(
          absl::StrCat("change kind ", code,
                       " is not insert, delete or forget "
                       "(corrupt database)"));
  }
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
