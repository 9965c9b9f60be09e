#include "server/proto_conversion.h"

#include <cmath>
#include <tuple>

#include "absl/strings/str_cat.h"
#include "cloud_io/point_cloud2.h"
#include "objmem/cloud_proto.h"

namespace objmem::server {
namespace {

absl::StatusOr<PointCloud> CloudFromRos(const v1::PointCloud2& ros,
                                        int max_points) {
  PointCloud2Layout layout;
  layout.height = ros.height();
  layout.width = ros.width();
  layout.is_bigendian = ros.is_bigendian();
  layout.point_step = ros.point_step();
  layout.row_step = ros.row_step();
  layout.fields.reserve(static_cast<size_t>(ros.fields_size()));
  for (const v1::PointField& field : ros.fields()) {
    layout.fields.push_back(
        {field.name(), field.offset(), field.datatype(), field.count()});
  }
  return DecodePointCloud2(layout, ros.data(),
                           static_cast<uint64_t>(max_points));
}

}  // namespace

absl::StatusOr<PointCloud> CloudFromProto(const v1::PointCloud& proto,
                                          int max_points) {
  if (proto.frame_id().size() > kMaxFrameIdBytes) {
    return absl::InvalidArgumentError(
        absl::StrCat("cloud.frame_id has ", proto.frame_id().size(),
                     " bytes; at most ", kMaxFrameIdBytes, " are allowed"));
  }
  if (proto.has_ros()) {
    if (proto.xyz_size() > 0 || !proto.rgb().empty()) {
      return absl::InvalidArgumentError(
          "cloud has both xyz/rgb and ros; give the view one way");
    }
    return CloudFromRos(proto.ros(), max_points);
  }
  const size_t values = static_cast<size_t>(proto.xyz_size());
  if (values % 3 != 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "cloud.xyz has ", values, " values; it must hold 3 per point"));
  }
  const size_t points = values / 3;
  if (points > static_cast<size_t>(max_points)) {
    return absl::ResourceExhaustedError(
        absl::StrCat("cloud has ", points, " points; at most ", max_points,
                     " are accepted (the server's max_points)"));
  }
  if (!proto.rgb().empty() && proto.rgb().size() != 3 * points) {
    return absl::InvalidArgumentError(absl::StrCat(
        "cloud.rgb has ", proto.rgb().size(), " bytes for ", points,
        " points; it must be empty or exactly 3 per point (", 3 * points, ")"));
  }
  PointCloud cloud;
  cloud.xyz.assign(proto.xyz().begin(), proto.xyz().end());
  cloud.rgb.assign(proto.rgb().begin(), proto.rgb().end());
  return cloud;
}

absl::StatusOr<SceneCloud> SceneFromProto(
    const v1::RecognizeSceneRequest& request, int max_scene_points) {
  const v1::PointCloud& cloud = request.cloud();
  const uint64_t points =
      cloud.has_ros() ? uint64_t{cloud.ros().width()} * cloud.ros().height()
                      : static_cast<uint64_t>(cloud.xyz_size()) / 3;
  if (points > static_cast<uint64_t>(max_scene_points)) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "scene has ", points, " points; at most ", max_scene_points,
        " are accepted (the server's --max-scene-points)"));
  }
  if (cloud.has_ros() && (request.width() != 0 || request.height() != 0)) {
    return absl::InvalidArgumentError(
        "width and height are set beside cloud.ros; a PointCloud2 carries "
        "its own, leave them 0");
  }
  absl::StatusOr<PointCloud> decoded = CloudFromProto(cloud, max_scene_points);
  if (!decoded.ok()) return decoded.status();
  SceneCloud scene;
  scene.points = *std::move(decoded);
  if (cloud.has_ros()) {
    scene.width = cloud.ros().width();
    scene.height = cloud.ros().height();
  } else if (request.width() == 0 && request.height() == 0) {
    scene.width = static_cast<uint32_t>(scene.size());
    scene.height = 1;
  } else {
    const uint64_t pixels = uint64_t{request.width()} * request.height();
    if (pixels != scene.size()) {
      return absl::InvalidArgumentError(absl::StrCat(
          "width × height is ", request.width(), " × ", request.height(), " = ",
          pixels, "; it must equal the ", scene.size(),
          " points of cloud.xyz (or both be 0 for an unorganized cloud)"));
    }
    scene.width = request.width();
    scene.height = request.height();
  }
  if (scene.height == 0) scene.height = 1;
  return scene;
}

namespace {

// The wire's floats, from the scene's floats or a sighting's doubles.
template <typename T>
void SetVector(const std::array<T, 3>& from, v1::Vector3& to) {
  to.set_x(static_cast<float>(from[0]));
  to.set_y(static_cast<float>(from[1]));
  to.set_z(static_cast<float>(from[2]));
}

template <typename T>
void SetQuaternion(const std::array<T, 4>& from, v1::Quaternion& to) {
  to.set_x(static_cast<float>(from[0]));
  to.set_y(static_cast<float>(from[1]));
  to.set_z(static_cast<float>(from[2]));
  to.set_w(static_cast<float>(from[3]));
}

// The geometry fields a SceneObject and a TrackedObject share by name.
template <typename Message>
void GeometryToProto(const SceneObjectGeometry& g, Message& out) {
  SetVector(g.centroid, *out.mutable_centroid());
  SetVector(g.box_center, *out.mutable_box_center());
  SetQuaternion(g.box_orientation, *out.mutable_box_orientation());
  SetVector(g.box_extents, *out.mutable_box_extents());
  SetVector(g.min, *out.mutable_min());
  SetVector(g.max, *out.mutable_max());
}

}  // namespace

void DetectedSceneToProto(const DetectedScene& scene, bool include_points,
                          v1::RecognizeSceneResponse& response) {
  const TableTopSegmentation& found = scene.segmentation;
  if (found.plane) {
    v1::SupportPlane& plane = *response.mutable_plane();
    plane.mutable_coefficients()->Assign(found.plane->coefficients.begin(),
                                         found.plane->coefficients.end());
    plane.set_inlier_count(found.plane->inliers);
    plane.mutable_noise()->set_band(HeightNoise::kBand);
    plane.mutable_noise()->mutable_spread()->Assign(
        found.plane->noise.spread.begin(), found.plane->noise.spread.end());
    for (const auto& corner : found.plane->hull) {
      SetVector(corner, *plane.add_hull());
    }
  }
  response.set_objects_not_recognized(found.objects_not_recognized);
  response.set_objects_not_described(scene.objects_not_described);
  response.set_too_small(found.too_small);
  response.set_too_large(found.too_large);
  response.set_reason(found.reason);
  v1::SceneStageTimes& times = *response.mutable_times();
  times.set_voxels(found.times.voxels);
  times.set_plane(found.times.plane);
  times.set_objects(found.times.objects);
  times.set_describe(scene.describe_ms);
  for (const DetectedObject& object : scene.objects) {
    v1::SceneObject& out = *response.add_objects();
    out.set_point_count(static_cast<int64_t>(object.cloud.size()));
    GeometryToProto(object.geometry, out);
    if (include_points) {
      out.mutable_point_indices()->Assign(object.indices.begin(),
                                          object.indices.end());
    }
  }
}

CameraPose CameraPoseFromProto(const v1::Pose& proto) {
  return CameraPose{
      {proto.position().x(), proto.position().y(), proto.position().z()},
      {proto.orientation().x(), proto.orientation().y(),
       proto.orientation().z(), proto.orientation().w()}};
}

void TrackToProto(const TrackSummary& track, v1::TrackedObject& out) {
  out.set_track_id(track.track_id);
  switch (track.state) {
    case TrackState::kTentative:
      out.set_state(v1::TRACK_STATE_TENTATIVE);
      break;
    case TrackState::kConfirmed:
      out.set_state(v1::TRACK_STATE_CONFIRMED);
      break;
    case TrackState::kLost:
      out.set_state(v1::TRACK_STATE_LOST);
      break;
  }
  out.set_frames_seen(track.frames_seen);
  out.set_first_stamp(track.first_stamp);
  out.set_last_stamp(track.last_stamp);
  out.set_fused_label(track.fused_label);
  out.set_confidence(track.confidence);
  for (const CategoryEvidence& vote : track.votes) {
    v1::CategoryVote& to = *out.add_votes();
    to.set_label(vote.label);
    to.set_evidence(vote.evidence);
  }
  GeometryToProto(track.geometry, out);
  out.set_reidentified(track.reidentified);
}

absl::StatusOr<storage::SightingQuery> SightingQueryFromProto(
    const v1::FindObjectsRequest& request) {
  storage::SightingQuery query;
  query.label = request.label();
  query.robot_id = request.robot_id();
  query.frame = request.frame();
  for (auto [name, seconds, to] :
       {std::tuple{"since", request.since(), &query.since_unix_micros},
        {"until", request.until(), &query.until_unix_micros}}) {
    // Up to the year 9999, so that the microseconds fit.
    if (!std::isfinite(seconds) || seconds < 0 || seconds > 253402300799.0) {
      return absl::InvalidArgumentError(absl::StrCat(
          name, " is ", seconds,
          "; it must be unix seconds from 0 (no bound) to 253402300799"));
    }
    *to = static_cast<int64_t>(std::llround(seconds * 1e6));
  }
  if (query.until_unix_micros != 0 &&
      query.until_unix_micros <= query.since_unix_micros) {
    return absl::InvalidArgumentError(absl::StrCat("until (", request.until(),
                                                   ") must be after since (",
                                                   request.since(), ")"));
  }
  if (request.limit() < 0 || request.limit() > kMaxSightingsAnswered) {
    return absl::InvalidArgumentError(absl::StrCat(
        "limit is ", request.limit(), "; it must be 0 (",
        kDefaultSightingsAnswered, ") to ", kMaxSightingsAnswered));
  }
  query.limit =
      request.limit() == 0 ? kDefaultSightingsAnswered : request.limit();
  return query;
}

storage::AuditQuery AuditQueryFromProto(const v1::ListAuditRequest& request) {
  storage::AuditQuery query;
  query.robot_id = request.robot_id();
  query.since_unix_micros = request.since_unix_micros();
  query.before_id = request.before_id();
  if (request.limit() != 0) query.limit = request.limit();
  return query;
}

absl::StatusOr<storage::ReviewAction> ReviewActionFromProto(
    v1::ReviewAction action) {
  switch (action) {
    case v1::REVIEW_ACTION_CONFIRM:
      return storage::ReviewAction::kConfirm;
    case v1::REVIEW_ACTION_CORRECT:
      return storage::ReviewAction::kCorrect;
    case v1::REVIEW_ACTION_SKIP:
      return storage::ReviewAction::kSkip;
    default:
      return absl::InvalidArgumentError(absl::StrCat(
          "action is ", static_cast<int>(action),
          "; it must be REVIEW_ACTION_CONFIRM, REVIEW_ACTION_CORRECT or "
          "REVIEW_ACTION_SKIP"));
  }
}

storage::ReviewQuery ReviewQueryFromProto(
    const v1::ListReviewRequest& request) {
  storage::ReviewQuery query;
  query.answered = request.answered();
  if (request.limit() != 0) query.limit = request.limit();
  return query;
}

void ReviewToProto(const storage::ReviewEntry& entry, v1::ReviewEntry& out) {
  out.set_entry_id(entry.id);
  out.set_unix_micros(entry.unix_micros);
  out.set_robot_id(entry.robot_id);
  out.set_replica_id(entry.replica_id);
  out.set_reason(std::string(storage::ReviewReasonName(entry.reason)));
  out.set_usefulness(entry.usefulness);
  out.set_label(entry.label);
  for (const storage::ReviewNeighbour& neighbour : entry.neighbours) {
    v1::Neighbour& n = *out.add_neighbours();
    n.set_instance_id(neighbour.id);
    n.set_label(neighbour.label);
    n.set_distance(neighbour.distance);
  }
  out.set_point_count(entry.point_count);
  if (entry.cloud.size() > 0) *out.mutable_cloud() = CloudToProto(entry.cloud);
  out.set_action(std::string(storage::ReviewActionName(entry.action)));
  out.set_answered_label(entry.answered_label);
  out.set_answered_robot_id(entry.answered_by.robot_id);
  out.set_answered_token_id(entry.answered_by.token_id);
  out.set_answered_unix_micros(entry.answered_unix_micros);
  out.set_instance_id(entry.instance_id);
}

void AuditToProto(const storage::AuditRecord& record, v1::AuditEntry& out) {
  out.set_id(record.id);
  out.set_unix_micros(record.unix_micros);
  out.set_robot_id(record.requester.robot_id);
  out.set_token_id(record.requester.token_id);
  out.set_replica_id(record.replica_id);
  out.set_action(std::string(storage::AuditActionName(record.action)));
  out.set_target(record.target);
  out.set_instance_id(record.instance_id);
  out.set_count(record.count);
  out.set_role(record.role);
  out.set_memory_version(record.memory_version);
}

void TokenToProto(const storage::TokenRecord& token, v1::TokenInfo& out) {
  out.set_robot_id(token.robot_id);
  out.set_role(token.role);
  out.set_created_unix_micros(token.created_unix_micros);
  out.set_last_used_unix_micros(token.last_used_unix_micros);
  out.set_sha256_prefix(token.sha256_prefix);
  out.set_expires_unix_micros(token.expires_unix_micros);
  if (token.limits.max_calls_in_flight) {
    out.set_max_calls_in_flight(*token.limits.max_calls_in_flight);
  }
  if (token.limits.max_calls_per_second) {
    out.set_max_calls_per_second(*token.limits.max_calls_per_second);
  }
}

void SightingToProto(const storage::Sighting& sighting, v1::Sighting& out) {
  out.set_label(sighting.label);
  out.set_confidence(sighting.confidence);
  out.set_frame(sighting.frame);
  SetVector(sighting.position, *out.mutable_position());
  SetVector(sighting.box_min, *out.mutable_min());
  SetVector(sighting.box_max, *out.mutable_max());
  SetVector(sighting.box_center, *out.mutable_box_center());
  SetQuaternion(sighting.box_orientation, *out.mutable_box_orientation());
  SetVector(sighting.box_extents, *out.mutable_box_extents());
  out.set_robot_id(sighting.robot_id);
  out.set_session(sighting.session);
  out.set_track_id(sighting.track_id);
  out.set_first_seen(static_cast<double>(sighting.first_seen_unix_micros) /
                     1e6);
  out.set_last_seen(static_cast<double>(sighting.last_seen_unix_micros) / 1e6);
  out.set_first_stamp(sighting.first_stamp);
  out.set_last_stamp(sighting.last_stamp);
}

v1::MemoryConfig ConfigToProto(const RecognitionOptions& options) {
  v1::MemoryConfig config;
  config.set_shape_descriptor(
      std::string(ShapeDescriptorName(options.shape.kind)));
  config.set_bins(options.shape.good.bins);
  config.set_sign_mode(std::string(SignModeName(options.shape.good.sign_mode)));
  config.set_sign_threshold(options.shape.good.sign_threshold);
  config.set_padding(options.shape.good.padding);
  config.set_vfh_normal_radius(options.shape.vfh_normal_radius);
  config.set_color_space(std::string(ColorSpaceName(options.color.space)));
  config.set_color_model(std::string(ColorModelName(options.color.model)));
  config.set_color_bins(ColorBinsName(options.color.bins));
  config.set_color_weight(options.color_weight);
  config.set_distance(std::string(DistanceFunctionName(options.distance)));
  if (options.unknown_threshold) {
    config.set_unknown_threshold(*options.unknown_threshold);
  }
  config.set_description(DescribeRecognitionOptions(options));
  return config;
}

v1::LearningEvent EventToProto(LearningEvent event) {
  return event == LearningEvent::kCorrect ? v1::LEARNING_EVENT_CORRECT
                                          : v1::LEARNING_EVENT_TEACH;
}

void CategoriesToProto(const std::vector<CategorySummary>& categories,
                       v1::ListCategoriesResponse& response) {
  for (const CategorySummary& summary : categories) {
    v1::Category* category = response.add_categories();
    category->set_name(summary.name);
    category->set_instance_count(static_cast<int64_t>(summary.instance_count));
    for (const std::string& robot : summary.robots) {
      category->add_robot_ids(robot);
    }
  }
}

namespace {

// What a listing and a full instance share: identity and provenance.
void IdentityToProto(InstanceId id, const std::string& label,
                     const Provenance& provenance, v1::Instance& proto) {
  proto.set_instance_id(id);
  proto.set_label(label);
  proto.set_robot_id(provenance.robot_id);
  proto.set_created_unix_micros(provenance.unix_micros);
  proto.set_event(EventToProto(provenance.event));
  if (const std::optional<TrackOrigin>& track = provenance.track) {
    v1::TrackOrigin& origin = *proto.mutable_track();
    origin.set_robot_id(track->robot_id);
    origin.set_session(track->session);
    origin.set_track_id(track->track_id);
    origin.set_stamp(track->stamp);
  }
}

}  // namespace

void InstanceRecordToProto(const storage::InstanceRecord& record,
                           v1::Instance& instance) {
  IdentityToProto(record.id, record.label, record.provenance, instance);
  instance.set_point_count(record.point_count);
}

void InstanceToProto(const Instance& instance, v1::Instance& proto) {
  IdentityToProto(instance.id, instance.label, instance.provenance, proto);
  proto.mutable_shape()->Assign(instance.view.shape.begin(),
                                instance.view.shape.end());
  proto.mutable_color()->Assign(instance.view.color.begin(),
                                instance.view.color.end());
}

void RecognitionToProto(const RecognitionResult& result,
                        v1::RecognizeResponse& response) {
  response.set_known(result.known);
  response.set_label(result.label);
  response.set_distance(result.distance);
  for (const Neighbour& n : result.neighbours) {
    v1::Neighbour* neighbour = response.add_neighbours();
    neighbour->set_instance_id(n.id);
    neighbour->set_label(n.label);
    neighbour->set_distance(n.distance);
  }
}

}  // namespace objmem::server
