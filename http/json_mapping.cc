#include "http/json_mapping.h"

#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <limits>
#include <string>
#include <type_traits>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/time/time.h"
#include "cloud/float_text.h"
#include "cloud_io/cloud_io.h"
#include "objmem/cloud_proto.h"

namespace objmem::http {
namespace {

using nlohmann::json;

constexpr size_t kMaxFrameIdBytes = 256;

// A value as the caller wrote it, cut short for messages.
std::string Quote(const json& value) {
  std::string text = value.dump(-1, ' ', false, json::error_handler_t::replace);
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return text;
}

// A repeated field as a JSON array.
// Floats as their shortest text (cloud/float_text.h), the rest as they are.
template <typename Repeated>
json Array(const Repeated& values) {
  json array = json::array();
  for (const auto& value : values) {
    if constexpr (std::is_same_v<std::decay_t<decltype(value)>, float>) {
      array.push_back(JsonFloat(value));
    } else {
      array.push_back(value);
    }
  }
  return array;
}

// The body parsed as a JSON object, or InvalidArgument saying what it is
// instead (`shape` shows the object expected).
absl::StatusOr<json> ParseJsonObject(std::string_view body,
                                     std::string_view shape) {
  json parsed;
  try {
    parsed = json::parse(body);
  } catch (const json::exception& e) {  // bad syntax, or a number too large
    return absl::InvalidArgumentError(
        absl::StrCat("body is not valid JSON: ", e.what()));
  }
  if (!parsed.is_object()) {
    return absl::InvalidArgumentError(
        absl::StrCat("body must be a JSON object ", std::string(shape)));
  }
  return parsed;
}

// A cloud from a parsed JSON object (xyz, rgb, frame_id and nothing else).
absl::StatusOr<v1::PointCloud> CloudFromJsonObject(const json& parsed) {
  v1::PointCloud cloud;
  bool has_xyz = false;
  for (const auto& [key, value] : parsed.items()) {
    if (key == "xyz") {
      if (!value.is_array()) {
        return absl::InvalidArgumentError(absl::StrCat(
            "xyz is ", Quote(value), "; it must be an array of numbers"));
      }
      has_xyz = true;
      cloud.mutable_xyz()->Reserve(static_cast<int>(value.size()));
      for (size_t i = 0; i < value.size(); ++i) {
        if (value[i].is_null()) {
          // A pixel the sensor saw nothing at (JSON has no NaN).
          cloud.add_xyz(std::numeric_limits<float>::quiet_NaN());
          continue;
        }
        if (!value[i].is_number()) {
          return absl::InvalidArgumentError(absl::StrCat(
              "xyz[", i, "] is ", Quote(value[i]),
              "; every coordinate must be a number (metres) or null (no "
              "point)"));
        }
        cloud.add_xyz(CoordinateFromDouble(value[i].get<double>()));
      }
    } else if (key == "rgb") {
      if (!value.is_array()) {
        return absl::InvalidArgumentError(
            absl::StrCat("rgb is ", Quote(value),
                         "; it must be an array of integers in [0, 255]"));
      }
      std::string rgb;
      rgb.reserve(value.size());
      for (size_t i = 0; i < value.size(); ++i) {
        const json& channel = value[i];
        if (!channel.is_number_unsigned() || channel.get<uint64_t>() > 255) {
          return absl::InvalidArgumentError(
              absl::StrCat("rgb[", i, "] is ", Quote(channel),
                           "; every channel must be an integer in [0, 255]"));
        }
        rgb.push_back(static_cast<char>(channel.get<int>()));
      }
      cloud.set_rgb(std::move(rgb));
    } else if (key == "frame_id") {
      if (!value.is_string() ||
          value.get_ref<const std::string&>().size() > kMaxFrameIdBytes) {
        return absl::InvalidArgumentError(absl::StrCat(
            "frame_id is ", Quote(value), "; it must be a string of at most ",
            kMaxFrameIdBytes, " bytes"));
      }
      cloud.set_frame_id(value.get<std::string>());
    } else {
      return absl::InvalidArgumentError(absl::StrCat(
          "field '", key, "' is unknown; a cloud has xyz, rgb and frame_id"));
    }
  }
  if (!has_xyz) {
    return absl::InvalidArgumentError(
        "xyz is missing; a cloud is {\"xyz\": [x, y, z, ...], \"rgb\": [r, g, "
        "b, ...]}");
  }
  return cloud;
}

}  // namespace

absl::StatusOr<v1::PointCloud> CloudFromBody(std::string_view body,
                                             std::string_view content_type) {
  if (body.empty()) {
    return absl::InvalidArgumentError(
        "body is empty; send a .pcd or .ply file, or JSON {\"xyz\": [...], "
        "\"rgb\": [...]}");
  }
  const size_t first = body.find_first_not_of(" \t\r\n");
  if (content_type.substr(0, 16) == "application/json" ||
      (first != std::string_view::npos && body[first] == '{')) {
    absl::StatusOr<json> parsed =
        ParseJsonObject(body, "{\"xyz\": [...], \"rgb\": [...]}");
    if (!parsed.ok()) return parsed.status();
    return CloudFromJsonObject(*parsed);
  }
  absl::StatusOr<PointCloud> cloud = ParsePointCloudFile(body, "body");
  if (!cloud.ok()) return cloud.status();
  return CloudToProto(*cloud);
}

absl::StatusOr<v1::RecognizeSceneRequest> SceneFromBody(
    std::string_view body, std::string_view content_type) {
  v1::RecognizeSceneRequest request;
  if (body.empty()) {
    return absl::InvalidArgumentError(
        "body is empty; send a .pcd or .ply frame, or JSON {\"xyz\": [...], "
        "\"rgb\": [...], \"width\": W, \"height\": H, \"options\": {...}}");
  }
  const size_t first = body.find_first_not_of(" \t\r\n");
  if (content_type.substr(0, 16) != "application/json" &&
      (first == std::string_view::npos || body[first] != '{')) {
    absl::StatusOr<SceneCloud> scene = ParseSceneFile(body, "body");
    if (!scene.ok()) return scene.status();
    *request.mutable_cloud() = CloudToProto(scene->points);
    if (scene->organized()) {
      request.set_width(scene->width);
      request.set_height(scene->height);
    }
    return request;
  }
  absl::StatusOr<json> object =
      ParseJsonObject(body, "{\"xyz\": [...], \"width\": W, ...}");
  if (!object.ok()) return object.status();
  json& parsed = *object;
  for (const char* key : {"width", "height"}) {
    if (!parsed.contains(key)) continue;
    const json& value = parsed[key];
    if (!value.is_number_unsigned() ||
        value.get<uint64_t>() > std::numeric_limits<uint32_t>::max()) {
      return absl::InvalidArgumentError(
          absl::StrCat(key, " is ", Quote(value),
                       "; it must be an integer in [0, 4294967295]"));
    }
    const auto pixels = static_cast<uint32_t>(value.get<uint64_t>());
    if (std::string_view(key) == "width") {
      request.set_width(pixels);
    } else {
      request.set_height(pixels);
    }
    parsed.erase(key);
  }
  if (parsed.contains("options")) {
    absl::StatusOr<v1::SceneOptions> options =
        SceneOptionsFromJson(parsed["options"]);
    if (!options.ok()) return options.status();
    *request.mutable_options() = *std::move(options);
    parsed.erase("options");
  }
  absl::StatusOr<v1::PointCloud> cloud = CloudFromJsonObject(parsed);
  if (!cloud.ok()) return cloud.status();
  *request.mutable_cloud() = *std::move(cloud);
  return request;
}

absl::StatusOr<v1::SceneOptions> SceneOptionsFromJson(const json& options) {
  if (!options.is_object()) {
    return absl::InvalidArgumentError(
        absl::StrCat("options is ", Quote(options),
                     "; it must be an object of SceneOptions fields"));
  }
  v1::SceneOptions proto;
  google::protobuf::util::JsonParseOptions parse;
  const auto status = google::protobuf::util::JsonStringToMessage(
      options.dump(), &proto, parse);
  if (!status.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("options: ", std::string(status.message())));
  }
  return proto;
}

namespace {

json VectorJson(const v1::Vector3& v) {
  return json::array({JsonFloat(v.x()), JsonFloat(v.y()), JsonFloat(v.z())});
}

json QuaternionJson(const v1::Quaternion& q) {
  return json::array(
      {JsonFloat(q.x()), JsonFloat(q.y()), JsonFloat(q.z()), JsonFloat(q.w())});
}

// The geometry fields a SceneObject and a TrackedObject share by name.
template <typename Message>
void GeometryJson(const Message& object, json& item) {
  item["centroid"] = VectorJson(object.centroid());
  item["box"] = {{"center", VectorJson(object.box_center())},
                 {"orientation", QuaternionJson(object.box_orientation())},
                 {"extents", VectorJson(object.box_extents())}};
  item["min"] = VectorJson(object.min());
  item["max"] = VectorJson(object.max());
}

json SceneObjectJson(const v1::SceneObject& object) {
  json item = RecognitionToJson(object.recognition());
  item["point_count"] = object.point_count();
  GeometryJson(object, item);
  if (object.point_indices_size() > 0) {
    item["point_indices"] = Array(object.point_indices());
  }
  return item;
}

}  // namespace

std::string_view TrackStateName(v1::TrackState state) {
  switch (state) {
    case v1::TRACK_STATE_TENTATIVE:
      return "tentative";
    case v1::TRACK_STATE_CONFIRMED:
      return "confirmed";
    case v1::TRACK_STATE_LOST:
      return "lost";
    default:
      return "unspecified";
  }
}

json SceneToJson(const v1::RecognizeSceneResponse& scene) {
  json out = {{"plane", nullptr},
              {"objects", json::array()},
              {"objects_not_recognized", scene.objects_not_recognized()},
              {"objects_not_described", scene.objects_not_described()},
              {"too_small", scene.too_small()},
              {"too_large", scene.too_large()},
              {"reason", scene.reason()},
              {"times_ms",
               {{"voxels", scene.times().voxels()},
                {"plane", scene.times().plane()},
                {"objects", scene.times().objects()},
                {"describe", scene.times().describe()},
                {"search", scene.times().search()}}}};
  if (scene.has_plane()) {
    json hull = json::array();
    for (const v1::Vector3& corner : scene.plane().hull()) {
      hull.push_back(VectorJson(corner));
    }
    out["plane"] = {{"coefficients", Array(scene.plane().coefficients())},
                    {"inlier_count", scene.plane().inlier_count()},
                    {"noise",
                     {{"band", scene.plane().noise().band()},
                      {"spread", Array(scene.plane().noise().spread())}}},
                    {"hull", std::move(hull)}};
  }
  for (const v1::SceneObject& object : scene.objects()) {
    out["objects"].push_back(SceneObjectJson(object));
  }
  return out;
}

json TrackFrameToJson(const v1::TrackFrameResponse& frame) {
  json out = SceneToJson(frame.scene());
  out["session"] = frame.session();
  out["session_opened"] = frame.session_opened();
  out["frame"] = frame.frame();
  out["frame_id"] = frame.frame_id();
  out["ended"] = Array(frame.ended());
  for (const v1::TrackedObject& tracked : frame.objects()) {
    // The frame's own answer and camera-frame geometry under "camera",
    // the track's in the fixed frame at the top.
    json item = RecognitionToJson(tracked.object().recognition());
    item["camera"] = SceneObjectJson(tracked.object());
    item["point_count"] = tracked.object().point_count();
    item["track_id"] = tracked.track_id();
    item["track_state"] = TrackStateName(tracked.state());
    item["frames_seen"] = tracked.frames_seen();
    item["first_stamp"] = tracked.first_stamp();
    item["last_stamp"] = tracked.last_stamp();
    item["fused_label"] = tracked.fused_label();
    item["confidence"] = tracked.confidence();
    json votes = json::array();
    for (const v1::CategoryVote& vote : tracked.votes()) {
      votes.push_back({{"label", vote.label()}, {"evidence", vote.evidence()}});
    }
    item["votes"] = std::move(votes);
    item["reidentified"] = tracked.reidentified();
    GeometryJson(tracked, item);
    out["objects"].push_back(std::move(item));
  }
  return out;
}

namespace {

json SessionInfoToJson(const v1::SessionInfo& info) {
  return {{"robot_id", info.robot_id()},
          {"session", info.session()},
          {"opened_unix_micros", info.opened_unix_micros()},
          {"frames", info.frames()},
          {"last_stamp", info.last_stamp()},
          {"last_frame_unix_micros", info.last_frame_unix_micros()},
          {"frame_id", info.frame_id()},
          {"tracks", info.tracks()},
          {"confirmed", info.confirmed()},
          {"streamed", info.streamed()}};
}

}  // namespace

json SessionsToJson(const v1::ListSessionsResponse& sessions) {
  json list = json::array();
  for (const v1::SessionInfo& info : sessions.sessions()) {
    list.push_back(SessionInfoToJson(info));
  }
  return {{"sessions", std::move(list)}, {"replica_id", sessions.replica_id()}};
}

json SessionToJson(const v1::GetSessionResponse& session) {
  return {{"session", SessionInfoToJson(session.info())},
          {"latest", session.has_latest() ? TrackFrameToJson(session.latest())
                                          : json(nullptr)}};
}

json SightingsToJson(const v1::FindObjectsResponse& found) {
  json sightings = json::array();
  for (const v1::Sighting& s : found.sightings()) {
    sightings.push_back({{"label", s.label()},
                         {"confidence", s.confidence()},
                         {"frame", s.frame()},
                         {"position", VectorJson(s.position())},
                         {"box",
                          {{"center", VectorJson(s.box_center())},
                           {"orientation", QuaternionJson(s.box_orientation())},
                           {"extents", VectorJson(s.box_extents())}}},
                         {"min", VectorJson(s.min())},
                         {"max", VectorJson(s.max())},
                         {"robot", s.robot_id()},
                         {"session", s.session()},
                         {"track_id", s.track_id()},
                         {"first_seen", s.first_seen()},
                         {"last_seen", s.last_seen()},
                         {"first_stamp", s.first_stamp()},
                         {"last_stamp", s.last_stamp()}});
  }
  return {{"sightings", std::move(sightings)}};
}

json CloudToJson(const v1::PointCloud& cloud) {
  json rgb = json::array();
  for (unsigned char channel : cloud.rgb()) rgb.push_back(channel);
  return {{"xyz", Array(cloud.xyz())},
          {"rgb", std::move(rgb)},
          {"frame_id", cloud.frame_id()}};
}

std::string FrameBody(const v1::PointCloud& cloud, uint32_t width,
                      uint32_t height, const json& answer) {
  const std::string text =
      answer.dump(-1, ' ', false, json::error_handler_t::replace);
  const uint32_t header[] = {static_cast<uint32_t>(cloud.xyz_size() / 3), width,
                             height, static_cast<uint32_t>(cloud.rgb().size()),
                             static_cast<uint32_t>(text.size())};
  std::string body = "OMF1";
  body.reserve(4 + sizeof(header) + 4 * cloud.xyz_size() + cloud.rgb().size() +
               text.size());
  // The host's order is little-endian (as the stores' arrays are).
  body.append(reinterpret_cast<const char*>(header), sizeof(header));
  body.append(reinterpret_cast<const char*>(cloud.xyz().data()),
              sizeof(float) * static_cast<size_t>(cloud.xyz_size()));
  body.append(cloud.rgb());
  body.append(text);
  return body;
}

json InfoToJson(const v1::GetMemoryInfoResponse& info) {
  const v1::MemoryConfig& c = info.config();
  json config = {{"shape_descriptor", c.shape_descriptor()},
                 {"bins", c.bins()},
                 {"sign_mode", c.sign_mode()},
                 {"sign_threshold", JsonFloat(c.sign_threshold())},
                 {"padding", c.padding()},
                 {"vfh_normal_radius", c.vfh_normal_radius()},
                 {"color_space", c.color_space()},
                 {"color_model", c.color_model()},
                 {"color_bins", c.color_bins()},
                 {"color_weight", JsonFloat(c.color_weight())},
                 {"distance", c.distance()},
                 {"unknown_threshold", nullptr},
                 {"description", c.description()}};
  if (c.has_unknown_threshold()) {
    config["unknown_threshold"] = JsonFloat(c.unknown_threshold());
  }
  return {
      {"config", std::move(config)},
      {"instance_count", info.instance_count()},
      {"category_count", info.category_count()},
      {"server_version", info.server_version()},
      {"max_points", info.max_points()},
      {"max_message_bytes", info.max_message_bytes()},
      {"recognition_cache_size", info.recognition_cache_size()},
      {"recognition_cache_ttl_seconds", info.recognition_cache_ttl_seconds()},
      {"descriptor_size", info.descriptor_size()},
      {"memory_version", info.memory_version()},
      {"log_head", info.log_head()},
      {"replica_id", info.replica_id()},
      {"storage", info.storage()},
      {"auth", info.auth()},
      {"token_count", info.token_count()}};
}

json TokenToJson(const v1::TokenInfo& token) {
  json out = {{"robot_id", token.robot_id()},
              {"role", token.role()},
              {"created_unix_micros", token.created_unix_micros()},
              {"last_used_unix_micros", token.last_used_unix_micros()},
              {"sha256_prefix", token.sha256_prefix()},
              {"expires_unix_micros", token.expires_unix_micros()}};
  // A limit the token does not set is absent: the server's flag's.
  if (token.has_max_calls_in_flight()) {
    out["max_calls_in_flight"] = token.max_calls_in_flight();
  }
  if (token.has_max_calls_per_second()) {
    out["max_calls_per_second"] = token.max_calls_per_second();
  }
  return out;
}

json TokensToJson(const v1::ListTokensResponse& tokens) {
  json list = json::array();
  for (const v1::TokenInfo& token : tokens.tokens()) {
    list.push_back(TokenToJson(token));
  }
  return {{"tokens", std::move(list)}};
}

json AuditToJson(const v1::ListAuditResponse& audit) {
  json list = json::array();
  for (const v1::AuditEntry& entry : audit.entries()) {
    list.push_back({{"id", entry.id()},
                    {"unix_micros", entry.unix_micros()},
                    {"robot_id", entry.robot_id()},
                    {"token_id", entry.token_id()},
                    {"replica_id", entry.replica_id()},
                    {"action", entry.action()},
                    {"target", entry.target()},
                    {"instance_id", entry.instance_id()},
                    {"count", entry.count()},
                    {"role", entry.role()},
                    {"memory_version", entry.memory_version()}});
  }
  return {{"entries", std::move(list)}};
}

absl::StatusOr<int64_t> ParseTimeOrAge(std::string_view field,
                                       std::string_view text,
                                       int64_t now_unix_micros) {
  const std::string given(text);
  const absl::Status bad = absl::InvalidArgumentError(absl::StrCat(
      std::string(field), " is '", given.substr(0, 64),
      "'; it must be a UTC time (2026-12-24T10:00:00Z) or an age (90m, 24h, "
      "7d)"));
  absl::Time time;
  std::string error;
  if (absl::ParseTime(absl::RFC3339_full, given, &time, &error)) {
    if (time < absl::UnixEpoch()) return bad;
    return absl::ToUnixMicros(time);
  }
  if (text.size() < 2) return bad;
  constexpr std::pair<char, int64_t> kUnits[] = {
      {'s', 1}, {'m', 60}, {'h', 3600}, {'d', 86400}};
  const char unit = text.back();
  int64_t seconds = 0;
  for (auto [name, value] : kUnits) {
    if (unit == name) seconds = value;
  }
  int64_t count = 0;
  constexpr int64_t kMaxAgeDays = 36'500;
  if (seconds == 0 ||
      !absl::SimpleAtoi(given.substr(0, given.size() - 1), &count) ||
      count < 0 || count > kMaxAgeDays * 86400 / seconds) {
    return bad;
  }
  return std::max<int64_t>(0, now_unix_micros - count * seconds * 1'000'000);
}

json CategoriesToJson(const v1::ListCategoriesResponse& categories) {
  json list = json::array();
  for (const v1::Category& category : categories.categories()) {
    list.push_back({{"name", category.name()},
                    {"instance_count", category.instance_count()},
                    {"robots", Array(category.robot_ids())}});
  }
  return {{"categories", std::move(list)}};
}

std::string_view LearningEventName(v1::LearningEvent event) {
  return event == v1::LEARNING_EVENT_CORRECT ? "correct" : "teach";
}

json InstanceToJson(const v1::Instance& instance) {
  json out = {{"instance_id", instance.instance_id()},
              {"label", instance.label()},
              {"robot_id", instance.robot_id()},
              {"created_unix_micros", instance.created_unix_micros()},
              {"event", LearningEventName(instance.event())},
              {"point_count", instance.point_count()}};
  if (instance.shape_size() > 0) {
    out["shape"] = Array(instance.shape());
    out["color"] = Array(instance.color());
  }
  if (instance.has_track()) {
    out["track"] = {{"robot_id", instance.track().robot_id()},
                    {"session", instance.track().session()},
                    {"track_id", instance.track().track_id()},
                    {"stamp", instance.track().stamp()}};
  }
  if (instance.has_cloud()) out["cloud"] = CloudToJson(instance.cloud());
  return out;
}

json InstancesToJson(const v1::ListInstancesResponse& instances) {
  json list = json::array();
  for (const v1::Instance& instance : instances.instances()) {
    list.push_back(InstanceToJson(instance));
  }
  return {{"instances", std::move(list)},
          {"next_page_token", instances.next_page_token()}};
}

json RecognitionToJson(const v1::RecognizeResponse& recognition) {
  json neighbours = json::array();
  for (const v1::Neighbour& neighbour : recognition.neighbours()) {
    neighbours.push_back({{"instance_id", neighbour.instance_id()},
                          {"label", neighbour.label()},
                          {"distance", JsonFloat(neighbour.distance())}});
  }
  return {{"known", recognition.known()},
          {"label", recognition.label()},
          {"distance", JsonFloat(recognition.distance())},
          {"neighbours", std::move(neighbours)},
          {"recognition_id", recognition.recognition_id()}};
}

json ReviewEntryToJson(const v1::ReviewEntry& entry) {
  json neighbours = json::array();
  for (const v1::Neighbour& neighbour : entry.neighbours()) {
    neighbours.push_back({{"instance_id", neighbour.instance_id()},
                          {"label", neighbour.label()},
                          {"distance", JsonFloat(neighbour.distance())}});
  }
  json out = {{"entry_id", entry.entry_id()},
              {"unix_micros", entry.unix_micros()},
              {"robot_id", entry.robot_id()},
              {"replica_id", entry.replica_id()},
              {"reason", entry.reason()},
              {"usefulness", entry.usefulness()},
              {"label", entry.label()},
              {"neighbours", std::move(neighbours)},
              {"point_count", entry.point_count()},
              {"action", entry.action()},
              {"answered_label", entry.answered_label()},
              {"answered_robot_id", entry.answered_robot_id()},
              {"answered_token_id", entry.answered_token_id()},
              {"answered_unix_micros", entry.answered_unix_micros()},
              {"instance_id", entry.instance_id()}};
  if (entry.has_cloud()) out["cloud"] = CloudToJson(entry.cloud());
  return out;
}

json ReviewToJson(const v1::ListReviewResponse& review) {
  json list = json::array();
  for (const v1::ReviewEntry& entry : review.entries()) {
    list.push_back(ReviewEntryToJson(entry));
  }
  return {{"entries", std::move(list)}};
}

}  // namespace objmem::http
