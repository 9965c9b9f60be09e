#include "cli/track_commands.h"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "cli/credential_options.h"
#include "cli/scene_flags.h"
#include "cli/tracking_flags.h"
#include "client/memory_client.h"
#include "cloud_io/cloud_io.h"
#include "http/json_mapping.h"
#include "memory/instance.h"
#include "objmem/cloud_proto.h"
#include "objmem/scene_options_proto.h"
#include "objmem/tracking_options_proto.h"

namespace objmem::cli {
namespace {

struct StampedPose {
  double stamp = 0;
  v1::Pose pose;
};

// A TUM RGB-D trajectory: `stamp tx ty tz qx qy qz qw` per line, '#'
// comments. InvalidArgument naming the file and line of a malformed one.
absl::StatusOr<std::vector<StampedPose>> ReadPoses(const std::string& path) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot be read"));
  std::vector<StampedPose> poses;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    double v[8];
    for (double& value : v) fields >> value;
    std::string rest;
    if (fields.fail() || (fields >> rest)) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, ":", number,
                       ": expected `stamp tx ty tz qx qy qz qw` (8 numbers)"));
    }
    StampedPose pose;
    pose.stamp = v[0];
    pose.pose.mutable_position()->set_x(static_cast<float>(v[1]));
    pose.pose.mutable_position()->set_y(static_cast<float>(v[2]));
    pose.pose.mutable_position()->set_z(static_cast<float>(v[3]));
    pose.pose.mutable_orientation()->set_x(static_cast<float>(v[4]));
    pose.pose.mutable_orientation()->set_y(static_cast<float>(v[5]));
    pose.pose.mutable_orientation()->set_z(static_cast<float>(v[6]));
    pose.pose.mutable_orientation()->set_w(static_cast<float>(v[7]));
    poses.push_back(std::move(pose));
  }
  return poses;
}

// What a human reads: a line when a track appears, changes its fused label
// or ends.
class TrackPrinter {
 public:
  void Print(const std::string& file, const v1::TrackFrameResponse& frame) {
    if (frame.session_opened()) {
      std::printf("%s\tsession %s opened\n", file.c_str(),
                  frame.session().c_str());
      said_.clear();
    }
    for (const v1::TrackedObject& track : frame.objects()) {
      auto [at, fresh] = said_.emplace(track.track_id(), track.fused_label());
      if (!fresh && at->second == track.fused_label()) continue;
      at->second = track.fused_label();
      std::printf(
          "%s\ttrack %lld\t%s\t%s %.2f\tat %.3f %.3f %.3f %s\n", file.c_str(),
          static_cast<long long>(track.track_id()), fresh ? "new" : "now",
          track.fused_label().empty() ? "unknown" : track.fused_label().c_str(),
          track.confidence(), track.centroid().x(), track.centroid().y(),
          track.centroid().z(), frame.frame_id().c_str());
    }
    for (int64_t ended : frame.ended()) {
      std::printf("%s\ttrack %lld\tended\n", file.c_str(),
                  static_cast<long long>(ended));
      said_.erase(ended);
    }
  }

 private:
  std::map<int64_t, std::string> said_;  // track id → fused label printed
};

// `objmem where [LABEL]`: the fleet's last sightings, newest first.
void AddWhereCommand(CLI::App& app, std::function<int()>& run) {
  auto c = std::make_shared<Connection>();
  auto label = std::make_shared<std::string>();
  auto robot = std::make_shared<std::string>();
  auto frame = std::make_shared<std::string>();
  auto since = std::make_shared<double>(0);
  auto until = std::make_shared<double>(0);
  auto limit = std::make_shared<int>(0);
  CLI::App* cmd = app.add_subcommand(
      "where",
      "Where objects were last seen by any robot's tracks, newest first");
  AddConnectionOptions(*cmd, *c);
  cmd->add_option("label", *label, "the fused label; default: every label");
  cmd->add_option("--seen-by", *robot, "only sightings by this robot");
  cmd->add_option("--frame", *frame, "only sightings in this frame");
  cmd->add_option("--since", *since,
                  "only those last seen at or after (unix seconds)");
  cmd->add_option("--until", *until,
                  "only those last seen before (unix seconds)");
  cmd->add_option("--limit", *limit,
                  "at most this many (0: the server's default, 20)");
  cmd->callback([=, &run] {
    run = [=]() -> int {
      v1::FindObjectsRequest find;
      find.set_label(*label);
      find.set_robot_id(*robot);
      find.set_frame(*frame);
      find.set_since(*since);
      find.set_until(*until);
      find.set_limit(*limit);
      client::MemoryClient client = Connect(*c);
      absl::StatusOr<v1::FindObjectsResponse> found = client.FindObjects(find);
      if (!found.ok()) return Fail("where", found.status());
      if (c->json) {
        std::cout << http::SightingsToJson(*found).dump() << "\n";
        return 0;
      }
      if (found->sightings().empty()) {
        std::printf("no sightings%s%s\n", label->empty() ? "" : " of ",
                    label->c_str());
        return 0;
      }
      for (const v1::Sighting& s : found->sightings()) {
        std::printf(
            "%s\t%.2f\tat %.3f %.3f %.3f %s\t%s/%s track %lld\t"
            "last seen %s UTC\n",
            s.label().c_str(), s.confidence(), s.position().x(),
            s.position().y(), s.position().z(), s.frame().c_str(),
            s.robot_id().c_str(), s.session().c_str(),
            static_cast<long long>(s.track_id()),
            UtcText(static_cast<int64_t>(s.last_seen() * 1e6)).c_str());
      }
      return 0;
    };
  });
}

// `objmem sessions`: the tracking sessions open on the replica.
void AddSessionsCommand(CLI::App& app, std::function<int()>& run) {
  auto c = std::make_shared<Connection>();
  auto robot = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "sessions",
      "The tracking sessions open on the replica, the latest frame first");
  AddConnectionOptions(*cmd, *c);
  cmd->add_option("--of", *robot, "only this robot's sessions");
  cmd->callback([=, &run] {
    run = [=]() -> int {
      client::MemoryClient client = Connect(*c);
      absl::StatusOr<v1::ListSessionsResponse> listed =
          client.ListSessions(*robot);
      if (!listed.ok()) return Fail("sessions", listed.status());
      if (c->json) {
        std::cout << http::SessionsToJson(*listed).dump() << "\n";
        return 0;
      }
      if (listed->sessions().empty()) {
        std::printf("no sessions open on replica %s\n",
                    listed->replica_id().c_str());
        return 0;
      }
      for (const v1::SessionInfo& s : listed->sessions()) {
        std::printf(
            "%s/%s\t%llu frames\t%d tracks (%d confirmed)\t%s\t"
            "last frame %s UTC%s\n",
            s.robot_id().c_str(), s.session().c_str(),
            static_cast<unsigned long long>(s.frames()), s.tracks(),
            s.confirmed(), s.frame_id().c_str(),
            UtcText(s.last_frame_unix_micros()).c_str(),
            s.streamed() ? " (streamed)" : "");
      }
      return 0;
    };
  });
}

}  // namespace

void AddTrackCommands(CLI::App& app, std::function<int()>& run) {
  AddWhereCommand(app, run);
  AddSessionsCommand(app, run);
  auto c = std::make_shared<Connection>();
  auto session = std::make_shared<std::string>();
  auto poses_file = std::make_shared<std::string>();
  auto frame_id = std::make_shared<std::string>("camera");
  auto fixed_frame = std::make_shared<std::string>("map");
  auto rate = std::make_shared<double>(15);
  auto first_stamp = std::make_shared<std::optional<double>>();
  auto top_k = std::make_shared<std::optional<int>>();
  auto files = std::make_shared<std::vector<std::string>>();
  CLI::App* cmd = app.add_subcommand(
      "track",
      "Run frames through a tracking session: stable track ids and labels "
      "fused from every view");
  AddConnectionOptions(*cmd, *c);
  cmd->add_option("--session", *session,
                  "the session: opened by its first frame, continued by "
                  "later runs with the same name until it expires")
      ->required();
  cmd->add_option("--poses", *poses_file,
                  "camera poses, a TUM RGB-D trajectory (stamp tx ty tz qx qy "
                  "qz qw per line, one per frame); default: a fixed camera")
      ->check(CLI::ExistingFile);
  cmd->add_option("--frame-id", *frame_id, "the camera's frame")
      ->capture_default_str();
  cmd->add_option("--fixed-frame", *fixed_frame, "with --poses: their frame")
      ->capture_default_str();
  cmd->add_option("--rate", *rate, "without --poses: frames per second")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--first-stamp", *first_stamp,
                  "without --poses: the first frame's stamp (seconds; "
                  "default: now, so that a later run continues the session)");
  cmd->add_option("--top-k", *top_k, "neighbours shown per object");
  // Only the flags given are sent; the others take the server's defaults.
  auto scene_flags = std::make_shared<SceneFlags>(*cmd, SceneOptions{});
  auto tracking_flags = std::make_shared<TrackingFlags>(*cmd, TrackerOptions{});
  cmd->add_option("frames", *files, ".pcd or .ply frames, in stamp order")
      ->required();
  cmd->callback([=, &run] {
    run = [=]() -> int {
      std::vector<StampedPose> poses;
      if (!poses_file->empty()) {
        absl::StatusOr<std::vector<StampedPose>> read = ReadPoses(*poses_file);
        if (!read.ok()) return Fail("track", read.status());
        if (read->size() < files->size()) {
          std::cerr << "objmem track: " << *poses_file << " has "
                    << read->size() << " poses for " << files->size()
                    << " frames\n";
          return 2;
        }
        poses = *std::move(read);
      }
      const v1::SceneOptions scene_options = SceneOptionsToProto(
          scene_flags->Parsed(),
          [&](std::string_view name) { return scene_flags->Given(name); });
      const v1::TrackingOptions tracking_options = TrackerOptionsToProto(
          tracking_flags->Parsed(),
          [&](std::string_view name) { return tracking_flags->Given(name); });
      const double start =
          first_stamp->has_value()
              ? **first_stamp
              : std::chrono::duration<double>(
                    std::chrono::system_clock::now().time_since_epoch())
                    .count();
      client::MemoryClient client = Connect(*c);
      TrackPrinter printer;
      for (size_t i = 0; i < files->size(); ++i) {
        const std::string& file = (*files)[i];
        absl::StatusOr<SceneCloud> scene = LoadSceneFile(file);
        if (!scene.ok()) return Fail("track", scene.status(), file);
        v1::TrackFrameRequest request;
        request.set_session(*session);
        request.set_frame_id(*frame_id);
        if (poses.empty()) {
          request.set_stamp(start + static_cast<double>(i) / *rate);
        } else {
          request.set_stamp(poses[i].stamp);
          *request.mutable_camera_pose() = poses[i].pose;
          request.set_fixed_frame(*fixed_frame);
        }
        v1::RecognizeSceneRequest& frame = *request.mutable_scene();
        *frame.mutable_cloud() = CloudToProto(scene->points);
        if (scene->organized()) {
          frame.set_width(scene->width);
          frame.set_height(scene->height);
        }
        *frame.mutable_options() = scene_options;
        if (*top_k) frame.set_top_k(**top_k);
        if (i == 0) *request.mutable_options() = tracking_options;
        absl::StatusOr<v1::TrackFrameResponse> tracked =
            client.TrackFrame(std::move(request));
        if (!tracked.ok()) return Fail("track", tracked.status(), file);
        if (c->json) {
          nlohmann::json out = http::TrackFrameToJson(*tracked);
          out["file"] = file;
          std::cout << out.dump() << "\n";
        } else {
          printer.Print(file, *tracked);
        }
      }
      return 0;
    };
  });
}

}  // namespace objmem::cli
