// objmem-bridge: a ROS 1 node (roscpp) that makes objmem part of a
// perception pipeline, over the C++ client.
//
// Subscribes
//   objmem/cloud        sensor_msgs/PointCloud2, one segmented object each:
//                       recognized, the message forwarded as it is
//   objmem/scene        sensor_msgs/PointCloud2, a whole frame (organized or
//                       not): its table found and every object on it
//                       recognized (RecognizeScene)
//   objmem/track        sensor_msgs/PointCloud2, a camera's frames in stamp
//                       order: one tracking session for the topic
//                       (TrackFrame per frame), the camera's pose from tf
//                       when ~fixed_frame is set (else the camera is fixed)
//   objmem/label        std_msgs/String JSON: {"recognition_id": ...,
//                       "label": ...} corrects that recognition;
//                       {"track_id": ..., "label": ..., "views": K} teaches
//                       that track of the objmem/track session (up to K
//                       views, default the server's); {"label": ...} teaches
//                       the last cloud received
// Publishes
//   objmem/recognition  std_msgs/String JSON: label, known, distance,
//                       recognition_id, neighbours, and the input's stamp
//                       (secs, nsecs) and frame_id
//   objmem/markers      visualization_msgs/MarkerArray: the label as text at
//                       the cloud's centroid, for RViz
//   objmem/scene_objects  std_msgs/String JSON: the table (coefficients,
//                       inlier_count, noise, hull) or the reason there is
//                       none, and per object label, known, distance,
//                       recognition_id (objmem/label corrects it),
//                       point_count, pose (position, orientation x y z w),
//                       box (extents, min, max) and centroid, with the
//                       input's stamp and frame_id
//   objmem/scene_markers  visualization_msgs/MarkerArray in the input's
//                       frame: a box per object along its oriented box, its
//                       label as text above it, the table's hull as a line
//                       strip
//   objmem/tracks       std_msgs/String JSON per frame of objmem/track: its
//                       stamp, frame_id (the fixed frame, else the
//                       camera's), session, session_opened, ended (track
//                       ids), and per object track_id, track_state,
//                       frames_seen, fused_label, confidence, votes, this
//                       frame's label, known, distance and recognition_id,
//                       centroid, pose and box in frame_id
//   objmem/track_markers  visualization_msgs/MarkerArray in that frame: per
//                       track a box (CUBE, id = track id) and "#ID LABEL
//                       CONFIDENCE" (TEXT) above it; an ended track's
//                       deleted
//   objmem/errors       std_msgs/String JSON: the gRPC code and message,
//                       what was being done, and the input's stamp and
//                       frame_id
// Parameters
//   ~server        objmem-server target (default 127.0.0.1:50051; several
//                  replicas as ipv4:HOST:PORT,HOST:PORT)
//   ~token         bearer token (default $OBJMEM_TOKEN)
//   ~tls_ca        PEM CA of the server's certificate (TLS)
//   ~robot_id      provenance of what it teaches (default: the node's name)
//   ~top_k         neighbours per recognition (default 5)
//   ~deadline_ms   per call (default 5000)
//   ~queue_size    clouds waiting while the server is busy; the newest win
//                  (default 2; objmem/scene and objmem/track keep only the
//                  newest frame)
//   ~fixed_frame   the frame objmem/track's camera poses are in (tf's
//                  fixed_frame -> camera at each frame's stamp); empty: a
//                  fixed camera (default)
//   ~tf_timeout_ms how long a frame waits for its transform (default 100);
//                  a frame without one is skipped, reported on
//                  objmem/errors
//   ~track_session objmem/track's session name (default: the node's name
//                  and the topic's, e.g. bridge.objmem.track)
//
// Each subscription's callbacks run in turn on a spinner thread of their
// own (four threads), so a frame being answered never holds back a cloud
// or a label. A message reaches the server as it came: the PointCloud2's
// fields and bytes are copied once into the request, and the server reads
// the layout (organized, big-endian, padded). The node never dies on a bad
// cloud or a lost server: every failure is published on objmem/errors, and
// gRPC reconnects by itself.
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/String.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "client/memory_client.h"
#include "cloud_io/point_cloud2.h"
#include "http/json_mapping.h"
#include "nlohmann/json.hpp"
#include "objmem/loopback_address.h"
#include "objmem/v1/perceptual_memory.pb.h"

namespace objmem::bridge {
namespace {

using nlohmann::json;
using sensor_msgs::PointCloud2;
using visualization_msgs::Marker;
using visualization_msgs::MarkerArray;

json StampOf(const std_msgs::Header& header) {
  return {{"secs", header.stamp.sec}, {"nsecs", header.stamp.nsec}};
}

json Vector(const v1::Vector3& v) { return {v.x(), v.y(), v.z()}; }

json Pose(const v1::Vector3& center, const v1::Quaternion& q) {
  return {{"position", Vector(center)},
          {"orientation", {q.x(), q.y(), q.z(), q.w()}}};
}

json Box(const v1::Vector3& extents, const v1::Vector3& min,
         const v1::Vector3& max) {
  return {
      {"extents", Vector(extents)}, {"min", Vector(min)}, {"max", Vector(max)}};
}

// The message in the request's wire form, field for field.
v1::PointCloud WireCloud(const PointCloud2& cloud) {
  v1::PointCloud wire;
  v1::PointCloud2& ros = *wire.mutable_ros();
  ros.set_height(cloud.height);
  ros.set_width(cloud.width);
  for (const sensor_msgs::PointField& field : cloud.fields) {
    v1::PointField& out = *ros.add_fields();
    out.set_name(field.name);
    out.set_offset(field.offset);
    out.set_datatype(field.datatype);
    out.set_count(field.count);
  }
  ros.set_is_bigendian(cloud.is_bigendian != 0);
  ros.set_point_step(cloud.point_step);
  ros.set_row_step(cloud.row_step);
  ros.set_data(reinterpret_cast<const char*>(cloud.data.data()),
               cloud.data.size());
  ros.set_is_dense(cloud.is_dense != 0);
  wire.set_frame_id(cloud.header.frame_id);
  return wire;
}

// The mean of the cloud's finite points as the server decodes them
// (DecodePointCloud2), or nothing: a layout it refuses, or no finite point.
std::optional<std::array<double, 3>> Centroid(const PointCloud2& cloud) {
  PointCloud2Layout layout;
  layout.height = cloud.height;
  layout.width = cloud.width;
  layout.is_bigendian = cloud.is_bigendian != 0;
  layout.point_step = cloud.point_step;
  layout.row_step = cloud.row_step;
  for (const sensor_msgs::PointField& field : cloud.fields) {
    layout.fields.push_back(
        {field.name, field.offset, field.datatype, field.count});
  }
  const absl::StatusOr<PointCloud> points = DecodePointCloud2(
      layout,
      std::string_view(reinterpret_cast<const char*>(cloud.data.data()),
                       cloud.data.size()),
      uint64_t{cloud.width} * cloud.height);
  if (!points.ok()) return std::nullopt;
  std::array<double, 3> total{};
  size_t count = 0;
  for (size_t i = 0; i + 2 < points->xyz.size(); i += 3) {
    const float* p = &points->xyz[i];
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
      continue;
    }
    for (size_t axis = 0; axis < 3; ++axis) total[axis] += p[axis];
    ++count;
  }
  if (count == 0) return std::nullopt;
  for (double& t : total) t /= static_cast<double>(count);
  return total;
}

// A CUBE along an answer's oriented box (a scene object's or a track's).
template <typename Item>
Marker BoxMarker(const std_msgs::Header& header, const std::string& ns, int id,
                 const Item& item, std::array<float, 4> rgba) {
  Marker box;
  box.header = header;
  box.ns = ns;
  box.id = id;
  box.type = Marker::CUBE;
  box.action = Marker::ADD;
  box.pose.position.x = item.box_center().x();
  box.pose.position.y = item.box_center().y();
  box.pose.position.z = item.box_center().z();
  box.pose.orientation.x = item.box_orientation().x();
  box.pose.orientation.y = item.box_orientation().y();
  box.pose.orientation.z = item.box_orientation().z();
  box.pose.orientation.w = item.box_orientation().w();
  box.scale.x = std::max(item.box_extents().x(), 1e-3f);
  box.scale.y = std::max(item.box_extents().y(), 1e-3f);
  box.scale.z = std::max(item.box_extents().z(), 1e-3f);
  box.color.r = rgba[0];
  box.color.g = rgba[1];
  box.color.b = rgba[2];
  box.color.a = rgba[3];
  return box;
}

// White text facing the viewer at (x, y, z).
Marker TextMarker(const std_msgs::Header& header, const std::string& ns, int id,
                  const std::string& text, double x, double y, double z) {
  Marker marker;
  marker.header = header;
  marker.ns = ns;
  marker.id = id;
  marker.type = Marker::TEXT_VIEW_FACING;
  marker.action = Marker::ADD;
  marker.text = text;
  marker.pose.position.x = x;
  marker.pose.position.y = y;
  marker.pose.position.z = z;
  marker.pose.orientation.w = 1.0;
  marker.scale.z = 0.04;
  marker.color.r = marker.color.g = marker.color.b = marker.color.a = 1.0f;
  return marker;
}

// `name` with every run of characters outside `allowed` made one '.'.
std::string Dotted(const std::string& name, const std::string& allowed) {
  std::string out;
  for (const char c : name) {
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) != 0 ||
                    allowed.find(c) != std::string::npos;
    if (ok) {
      out += c;
    } else if (out.empty() || out.back() != '.') {
      out += '.';
    }
  }
  return out;
}

std::string Trimmed(std::string text, char c) {
  const size_t first = text.find_first_not_of(c);
  if (first == std::string::npos) return "";
  return text.substr(first, text.find_last_not_of(c) - first + 1);
}

// The token (~token, else $OBJMEM_TOKEN) and the CA (~tls_ca, a PEM file's
// path); a CA that cannot be read is an error, never plaintext.
absl::StatusOr<client::ClientCredentials> Credentials(
    const ros::NodeHandle& parameters) {
  client::ClientCredentials credentials;
  credentials.token = parameters.param<std::string>("token", "");
  if (credentials.token.empty()) {
    if (const char* token = std::getenv("OBJMEM_TOKEN")) {
      credentials.token = token;
    }
  }
  if (const std::string ca = parameters.param<std::string>("tls_ca", "");
      !ca.empty()) {
    absl::StatusOr<std::string> pem = client::ReadTlsCa(ca);
    if (!pem.ok()) {
      return absl::InvalidArgumentError("~tls_ca " +
                                        std::string(pem.status().message()));
    }
    credentials.tls_ca_pem = *std::move(pem);
  }
  return credentials;
}

class Bridge {
 public:
  explicit Bridge(const client::ClientCredentials& credentials)
      : private_("~") {
    const std::string name = Trimmed(ros::this_node::getName(), '/');
    std::string robot = private_.param<std::string>("robot_id", "");
    if (robot.empty()) robot = Dotted(name, "._:-");
    if (robot.empty()) robot = "ros";
    top_k_ = private_.param("top_k", 5);
    const int queue_size = private_.param("queue_size", 2);
    const std::string server = private_.param<std::string>(
        "server", std::string(kDefaultServerAddress));
    client_ = std::make_unique<client::MemoryClient>(
        server, robot,
        std::chrono::milliseconds(private_.param("deadline_ms", 5000)),
        credentials);
    recognitions_ = node_.advertise<std_msgs::String>("objmem/recognition", 10);
    markers_ = node_.advertise<MarkerArray>("objmem/markers", 10);
    errors_ = node_.advertise<std_msgs::String>("objmem/errors", 10);
    scene_objects_ =
        node_.advertise<std_msgs::String>("objmem/scene_objects", 10);
    scene_markers_ = node_.advertise<MarkerArray>("objmem/scene_markers", 10);
    tracks_ = node_.advertise<std_msgs::String>("objmem/tracks", 10);
    track_markers_ = node_.advertise<MarkerArray>("objmem/track_markers", 10);
    fixed_frame_ = private_.param<std::string>("fixed_frame", "");
    tf_timeout_ = ros::Duration(private_.param("tf_timeout_ms", 100) / 1000.0);
    if (!fixed_frame_.empty()) {
      tf_ = std::make_unique<tf2_ros::Buffer>();
      tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_);
    }
    track_session_ = private_.param<std::string>("track_session", "");
    if (track_session_.empty()) {
      std::string session = Trimmed(
          Dotted(name + "/" + ros::names::resolve("objmem/track"), "_-"), '.');
      if (session.size() > 64) session = session.substr(session.size() - 64);
      track_session_ = Trimmed(session, '.');
    }
    // A frame is several MB: only the newest waits. Asking for TCP_NODELAY
    // sends a message's last segment at once, not after Nagle's wait.
    const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
    subscriptions_.push_back(node_.subscribe(
        "objmem/cloud", static_cast<uint32_t>(std::max(1, queue_size)),
        &Bridge::OnCloud, this, hints));
    subscriptions_.push_back(
        node_.subscribe("objmem/label", 10, &Bridge::OnLabel, this));
    subscriptions_.push_back(
        node_.subscribe("objmem/scene", 1, &Bridge::OnScene, this, hints));
    subscriptions_.push_back(
        node_.subscribe("objmem/track", 1, &Bridge::OnTrack, this, hints));
    ROS_INFO("objmem_bridge: robot %s, server %s", robot.c_str(),
             server.c_str());
  }

 private:
  void Report(const std::string& action, const absl::Status& status,
              const PointCloud2* cloud = nullptr) {
    json error{{"action", action},
               {"code", absl::StatusCodeToString(status.code())},
               {"message", std::string(status.message())}};
    if (cloud != nullptr) {
      error["stamp"] = StampOf(cloud->header);
      error["frame_id"] = cloud->header.frame_id;
    }
    ROS_WARN("objmem_bridge: %s failed: %s: %s", action.c_str(),
             absl::StatusCodeToString(status.code()).c_str(),
             std::string(status.message()).c_str());
    Publish(errors_, error);
  }

  static void Publish(ros::Publisher& publisher, const json& body) {
    std_msgs::String message;
    message.data = body.dump();
    publisher.publish(message);
  }

  void OnCloud(const PointCloud2::ConstPtr& cloud) {
    {
      const std::lock_guard lock(mutex_);
      last_cloud_ = cloud;
    }
    v1::RecognizeRequest request;
    *request.mutable_cloud() = WireCloud(*cloud);
    request.set_top_k(top_k_);
    absl::StatusOr<v1::RecognizeResponse> answer =
        client_->Recognize(std::move(request));
    if (!answer.ok()) {
      Report("recognize", answer.status(), cloud.get());
      return;
    }
    json neighbours = json::array();
    for (const v1::Neighbour& n : answer->neighbours()) {
      neighbours.push_back({{"instance_id", n.instance_id()},
                            {"label", n.label()},
                            {"distance", n.distance()}});
    }
    Publish(recognitions_, {{"label", answer->label()},
                            {"known", answer->known()},
                            {"distance", answer->distance()},
                            {"recognition_id", answer->recognition_id()},
                            {"neighbours", std::move(neighbours)},
                            {"stamp", StampOf(cloud->header)},
                            {"frame_id", cloud->header.frame_id}});
    const std::optional<std::array<double, 3>> where = Centroid(*cloud);
    if (!where) return;
    Marker marker = TextMarker(cloud->header, "objmem", 0,
                               answer->known() ? answer->label() : "unknown",
                               (*where)[0], (*where)[1], (*where)[2]);
    marker.scale.z = 0.05;
    marker.lifetime = ros::Duration(2.0);
    MarkerArray markers;
    markers.markers.push_back(std::move(marker));
    markers_.publish(markers);
  }

  void OnScene(const PointCloud2::ConstPtr& cloud) {
    v1::RecognizeSceneRequest request;
    *request.mutable_cloud() = WireCloud(*cloud);
    request.set_top_k(top_k_);
    absl::StatusOr<v1::RecognizeSceneResponse> answer =
        client_->RecognizeScene(std::move(request));
    if (!answer.ok()) {
      Report("recognize_scene", answer.status(), cloud.get());
      return;
    }
    json result{{"plane", nullptr},
                {"reason", answer->reason()},
                {"objects", json::array()},
                {"objects_not_recognized", answer->objects_not_recognized()},
                {"objects_not_described", answer->objects_not_described()},
                {"stamp", StampOf(cloud->header)},
                {"frame_id", cloud->header.frame_id}};
    if (answer->has_plane()) {
      const v1::SupportPlane& plane = answer->plane();
      json hull = json::array();
      for (const v1::Vector3& corner : plane.hull()) {
        hull.push_back(Vector(corner));
      }
      result["plane"] = {{"coefficients", plane.coefficients()},
                         {"inlier_count", plane.inlier_count()},
                         {"noise",
                          {{"band", plane.noise().band()},
                           {"spread", plane.noise().spread()}}},
                         {"hull", std::move(hull)}};
    }
    for (const v1::SceneObject& item : answer->objects()) {
      const v1::RecognizeResponse& r = item.recognition();
      result["objects"].push_back(
          {{"label", r.label()},
           {"known", r.known()},
           {"distance", r.distance()},
           {"recognition_id", r.recognition_id()},
           {"point_count", item.point_count()},
           {"pose", Pose(item.box_center(), item.box_orientation())},
           {"box", Box(item.box_extents(), item.min(), item.max())},
           {"centroid", Vector(item.centroid())}});
    }
    Publish(scene_objects_, result);
    PublishSceneMarkers(cloud->header, *answer);
  }

  // The scene's boxes, labels and table hull for RViz.
  void PublishSceneMarkers(const std_msgs::Header& header,
                           const v1::RecognizeSceneResponse& answer) {
    MarkerArray markers;
    Marker clear;
    clear.header = header;
    clear.ns = "objmem_scene";
    clear.action = Marker::DELETEALL;
    markers.markers.push_back(clear);
    int index = 0;
    for (const v1::SceneObject& item : answer.objects()) {
      const std::string label =
          item.recognition().known() ? item.recognition().label() : "unknown";
      markers.markers.push_back(BoxMarker(header, "objmem_scene_boxes", index,
                                          item, {1.0f, 0.85f, 0.1f, 0.4f}));
      // The label above the box: its highest point along the sensor's -y
      // (up in a camera's optical frame) is close enough.
      markers.markers.push_back(TextMarker(
          header, "objmem_scene_labels", index, label, item.centroid().x(),
          item.min().y() - 0.03, item.centroid().z()));
      ++index;
    }
    if (answer.has_plane() && answer.plane().hull_size() > 0) {
      Marker hull;
      hull.header = header;
      hull.ns = "objmem_scene_table";
      hull.id = 0;
      hull.type = Marker::LINE_STRIP;
      hull.action = Marker::ADD;
      for (int i = 0; i <= answer.plane().hull_size(); ++i) {
        const v1::Vector3& corner =
            answer.plane().hull(i % answer.plane().hull_size());
        geometry_msgs::Point point;
        point.x = corner.x();
        point.y = corner.y();
        point.z = corner.z();
        hull.points.push_back(point);
      }
      hull.pose.orientation.w = 1.0;
      hull.scale.x = 0.005;
      hull.color.g = hull.color.a = 1.0f;
      markers.markers.push_back(std::move(hull));
    }
    scene_markers_.publish(markers);
  }

  void OnTrack(const PointCloud2::ConstPtr& cloud) {
    v1::TrackFrameRequest request;
    request.set_session(track_session_);
    request.set_stamp(cloud->header.stamp.toSec());
    request.set_frame_id(cloud->header.frame_id);
    if (tf_ != nullptr) {
      // The camera in the fixed frame at the frame's stamp.
      geometry_msgs::TransformStamped found;
      try {
        found = tf_->lookupTransform(fixed_frame_, cloud->header.frame_id,
                                     cloud->header.stamp, tf_timeout_);
      } catch (const tf2::TransformException& error) {
        Report("track",
               absl::UnavailableError("no transform " + fixed_frame_ + " -> " +
                                      cloud->header.frame_id +
                                      " at the frame's stamp: " + error.what()),
               cloud.get());
        return;
      }
      const geometry_msgs::Vector3& t = found.transform.translation;
      const geometry_msgs::Quaternion& q = found.transform.rotation;
      v1::Pose& pose = *request.mutable_camera_pose();
      pose.mutable_position()->set_x(static_cast<float>(t.x));
      pose.mutable_position()->set_y(static_cast<float>(t.y));
      pose.mutable_position()->set_z(static_cast<float>(t.z));
      pose.mutable_orientation()->set_x(static_cast<float>(q.x));
      pose.mutable_orientation()->set_y(static_cast<float>(q.y));
      pose.mutable_orientation()->set_z(static_cast<float>(q.z));
      pose.mutable_orientation()->set_w(static_cast<float>(q.w));
      request.set_fixed_frame(fixed_frame_);
    }
    *request.mutable_scene()->mutable_cloud() = WireCloud(*cloud);
    request.mutable_scene()->set_top_k(top_k_);
    absl::StatusOr<v1::TrackFrameResponse> answer =
        client_->TrackFrame(std::move(request));
    if (!answer.ok()) {
      Report("track", answer.status(), cloud.get());
      return;
    }
    json result{{"stamp", StampOf(cloud->header)},
                {"frame_id", answer->frame_id()},
                {"session", answer->session()},
                {"session_opened", answer->session_opened()},
                {"ended", answer->ended()},
                {"objects", json::array()}};
    for (const v1::TrackedObject& track : answer->objects()) {
      const v1::RecognizeResponse& r = track.object().recognition();
      json votes = json::array();
      for (const v1::CategoryVote& vote : track.votes()) {
        votes.push_back(
            {{"label", vote.label()}, {"evidence", vote.evidence()}});
      }
      result["objects"].push_back(
          {{"track_id", track.track_id()},
           {"track_state", http::TrackStateName(track.state())},
           {"frames_seen", track.frames_seen()},
           {"fused_label", track.fused_label()},
           {"confidence", track.confidence()},
           {"votes", std::move(votes)},
           {"label", r.label()},
           {"known", r.known()},
           {"distance", r.distance()},
           {"recognition_id", r.recognition_id()},
           {"centroid", Vector(track.centroid())},
           {"pose", Pose(track.box_center(), track.box_orientation())},
           {"box", Box(track.box_extents(), track.min(), track.max())}});
    }
    Publish(tracks_, result);
    PublishTrackMarkers(cloud->header, *answer);
  }

  // Each track's box and "#ID LABEL CONFIDENCE" for RViz, in the answer's
  // frame; the ended tracks' deleted.
  void PublishTrackMarkers(const std_msgs::Header& input,
                           const v1::TrackFrameResponse& answer) {
    std_msgs::Header header;
    header.stamp = input.stamp;
    header.frame_id = answer.frame_id();
    MarkerArray markers;
    for (const int64_t ended : answer.ended()) {
      for (const char* ns : {"objmem_tracks", "objmem_track_labels"}) {
        Marker gone;
        gone.header = header;
        gone.ns = ns;
        gone.id = static_cast<int>(ended);
        gone.action = Marker::DELETE;
        markers.markers.push_back(std::move(gone));
      }
    }
    for (const v1::TrackedObject& track : answer.objects()) {
      const bool confirmed = track.state() == v1::TRACK_STATE_CONFIRMED;
      const int id = static_cast<int>(track.track_id());
      markers.markers.push_back(
          BoxMarker(header, "objmem_tracks", id, track,
                    confirmed ? std::array{0.1f, 0.8f, 0.3f, 0.4f}
                              : std::array{0.6f, 0.6f, 0.6f, 0.4f}));
      char text[160];
      std::snprintf(
          text, sizeof(text), "#%lld %s %.2f",
          static_cast<long long>(track.track_id()),
          track.fused_label().empty() ? "?" : track.fused_label().c_str(),
          track.confidence());
      markers.markers.push_back(TextMarker(
          header, "objmem_track_labels", id, text, track.centroid().x(),
          track.centroid().y(), track.centroid().z()));
    }
    if (!markers.markers.empty()) track_markers_.publish(markers);
  }

  void OnLabel(const std_msgs::String::ConstPtr& message) {
    const json request = json::parse(message->data, nullptr, false);
    std::optional<int64_t> track_id;
    std::optional<int> views;
    std::string problem;
    if (request.is_discarded() || !request.is_object()) {
      problem = "not a JSON object";
    } else if (!request.contains("label") || !request["label"].is_string()) {
      problem = "a JSON object with a string label is needed";
    } else if (request.contains("track_id") && !request["track_id"].is_null()) {
      if (!request["track_id"].is_number_integer()) {
        problem =
            "track_id must be an integer, not " + request["track_id"].dump();
      } else {
        track_id = request["track_id"].get<int64_t>();
      }
      if (request.contains("views") && !request["views"].is_null()) {
        if (!request["views"].is_number_integer()) {
          problem = "views must be an integer, not " + request["views"].dump();
        } else {
          views = request["views"].get<int>();
        }
      }
    } else if (request.contains("recognition_id") &&
               !request["recognition_id"].is_null() &&
               !request["recognition_id"].is_string()) {
      problem = "recognition_id must be a string, not " +
                request["recognition_id"].dump();
    }
    if (!problem.empty()) {
      Report("label",
             absl::InvalidArgumentError(
                 "objmem/label takes {\"label\": ...}, "
                 "{\"recognition_id\": ..., \"label\": ...} or "
                 "{\"track_id\": ..., \"label\": ..., \"views\": K}: " +
                 problem));
      return;
    }
    const std::string label = request["label"].get<std::string>();
    if (track_id) {
      absl::StatusOr<v1::CorrectResponse> taught =
          client_->CorrectTrack(label, track_session_, *track_id, views);
      if (!taught.ok()) {
        Report("correct_track", taught.status());
        return;
      }
      ROS_INFO("objmem_bridge: taught track %lld as %s (%d instances)",
               static_cast<long long>(*track_id), label.c_str(),
               taught->instance_ids_size());
      return;
    }
    const std::string recognition_id =
        request.value("recognition_id", json()).is_string()
            ? request["recognition_id"].get<std::string>()
            : "";
    if (!recognition_id.empty()) {
      absl::StatusOr<int64_t> instance =
          client_->CorrectById(label, recognition_id);
      if (!instance.ok()) {
        Report("correct", instance.status());
        return;
      }
      ROS_INFO("objmem_bridge: corrected to %s (instance %lld)", label.c_str(),
               static_cast<long long>(*instance));
      return;
    }
    PointCloud2::ConstPtr cloud;
    {
      const std::lock_guard lock(mutex_);
      cloud = last_cloud_;
    }
    if (cloud == nullptr) {
      Report("teach",
             absl::FailedPreconditionError("no cloud received yet to teach"));
      return;
    }
    absl::StatusOr<int64_t> instance = client_->Teach(label, WireCloud(*cloud));
    if (!instance.ok()) {
      Report("teach", instance.status());
      return;
    }
    ROS_INFO("objmem_bridge: taught %s (instance %lld)", label.c_str(),
             static_cast<long long>(*instance));
  }

  ros::NodeHandle node_;
  ros::NodeHandle private_;
  std::unique_ptr<client::MemoryClient> client_;
  int top_k_ = 5;
  std::string fixed_frame_;
  ros::Duration tf_timeout_;
  std::unique_ptr<tf2_ros::Buffer> tf_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::string track_session_;
  ros::Publisher recognitions_, markers_, errors_, scene_objects_,
      scene_markers_, tracks_, track_markers_;
  std::vector<ros::Subscriber> subscriptions_;
  std::mutex mutex_;
  PointCloud2::ConstPtr last_cloud_;  // guarded by mutex_
};

}  // namespace
}  // namespace objmem::bridge

int main(int argc, char** argv) {
  ros::init(argc, argv, "objmem_bridge");
  const absl::StatusOr<objmem::client::ClientCredentials> credentials =
      objmem::bridge::Credentials(ros::NodeHandle("~"));
  if (!credentials.ok()) {
    // Before the node runs, rosconsole prints nothing: the error goes to
    // stderr itself.
    std::fprintf(stderr, "objmem-bridge: %s\n",
                 std::string(credentials.status().message()).c_str());
    return 1;
  }
  objmem::bridge::Bridge bridge(*credentials);
  // One thread a subscription: each topic's callbacks in turn, the topics
  // side by side.
  ros::AsyncSpinner spinner(4);
  spinner.start();
  ros::waitForShutdown();
  return 0;
}
