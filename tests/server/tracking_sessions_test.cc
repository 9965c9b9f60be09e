// Tracking sessions on the real server (127.0.0.1, OS-chosen port, a real
// SQLite file), over the generated stub: the real table-top frame seen by a
// camera that moves by a known rigid motion keeps its one track and id;
// synthetic frames keep every object's id, over TrackFrame and TrackScenes;
// a stream's session is its own; and every bad frame is refused naming its
// field, without a change to the memory or the session.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <thread>

#include "absl/strings/str_cat.h"
#include "cloud_io/cloud_io.h"
#include "evaluation/synthetic_scene.h"
#include "objmem/cloud_proto.h"
#include "server/objmem_server.h"
#include "tests/fault_proxy.h"
#include "tests/server/server_test_support.h"

namespace objmem {
namespace {

using client::MemoryClient;
using testing::SampleCloud;
using testing::TempDir;

class TrackingSessionsTest : public ::testing::Test {
 protected:
  void StartServer(server::ServerOptions options = {}) {
    absl::StatusOr<std::unique_ptr<server::ObjmemServer>> started =
        testing::StartLoadedServer(options, dir_.path() + "/data");
    ASSERT_TRUE(started.ok()) << started.status();
    server_ = *std::move(started);
    stub_ = v1::PerceptualMemory::NewStub(
        grpc::CreateChannel(absl::StrCat("127.0.0.1:", server_->port()),
                            grpc::InsecureChannelCredentials()));
    MemoryClient client(absl::StrCat("127.0.0.1:", server_->port()), "robot",
                        std::chrono::seconds(30));
    for (const char* category : {"cup", "fork", "cocacola", "pepsi", "plate"}) {
      for (int i = 0; i < 2; ++i) {
        ASSERT_TRUE(client.Teach(category, SampleCloud(category, i)).ok());
      }
    }
  }

  absl::StatusOr<v1::TrackFrameResponse> Track(
      const v1::TrackFrameRequest& request,
      const std::string& robot = "robot") {
    grpc::ClientContext context;
    context.AddMetadata("x-robot-id", robot);
    v1::TrackFrameResponse response;
    const grpc::Status status = stub_->TrackFrame(&context, request, &response);
    if (!status.ok()) {
      return absl::Status(static_cast<absl::StatusCode>(status.error_code()),
                          status.error_message());
    }
    return response;
  }

  absl::StatusOr<v1::CorrectResponse> CorrectTrack(
      const std::string& label, const std::string& session, int64_t track_id,
      std::optional<int> views = std::nullopt,
      const std::string& robot = "robot") {
    v1::CorrectRequest request;
    request.set_label(label);
    request.mutable_track()->set_session(session);
    request.mutable_track()->set_track_id(track_id);
    if (views) request.mutable_track()->set_views(*views);
    grpc::ClientContext context;
    context.AddMetadata("x-robot-id", robot);
    v1::CorrectResponse response;
    const grpc::Status status = stub_->Correct(&context, request, &response);
    if (!status.ok()) {
      return absl::Status(static_cast<absl::StatusCode>(status.error_code()),
                          status.error_message());
    }
    return response;
  }

  int64_t InstanceCount() {
    grpc::ClientContext context;
    context.AddMetadata("x-robot-id", "robot");
    v1::GetMemoryInfoResponse info;
    EXPECT_TRUE(stub_->GetMemoryInfo(&context, {}, &info).ok());
    return info.instance_count();
  }

  // A synthetic frame of three sample views, with its up vector.
  static v1::TrackFrameRequest SyntheticFrame(const std::string& session,
                                              double stamp) {
    static const PointCloud cup = SampleCloud("cup", 1),
                            can = SampleCloud("pepsi", 1),
                            coke = SampleCloud("cocacola", 0);
    static const absl::StatusOr<SyntheticScene> scene =
        RenderSyntheticScene({&cup, &can, &coke}, SyntheticSceneOptions{});
    EXPECT_TRUE(scene.ok());
    v1::TrackFrameRequest request =
        testing::TrackFrameOf(scene->cloud, session, stamp);
    request.set_frame_id("camera");
    v1::Vector3& up = *request.mutable_scene()->mutable_options()->mutable_up();
    up.set_x(scene->up[0]);
    up.set_y(scene->up[1]);
    up.set_z(scene->up[2]);
    return request;
  }

  TempDir dir_;
  std::unique_ptr<server::ObjmemServer> server_;
  std::unique_ptr<v1::PerceptualMemory::Stub> stub_;
};

// The camera's pose after `step` steps: 4° about y and 3 cm along x each.
struct Motion {
  double angle;
  double shift;
};
v1::Pose PoseAt(int step) {
  const Motion m{step * 4.0 * M_PI / 180, step * 0.03};
  v1::Pose pose;
  pose.mutable_position()->set_x(static_cast<float>(m.shift));
  pose.mutable_orientation()->set_y(static_cast<float>(std::sin(m.angle / 2)));
  pose.mutable_orientation()->set_w(static_cast<float>(std::cos(m.angle / 2)));
  return pose;
}

// The frame as the moved camera sees it: p_camera = R⁻¹ (p − t).
SceneCloud SeenFrom(const SceneCloud& frame, int step) {
  const double angle = step * 4.0 * M_PI / 180, shift = step * 0.03;
  SceneCloud moved = frame;
  for (size_t i = 0; i < moved.points.size(); ++i) {
    float* p = &moved.points.xyz[3 * i];
    if (!std::isfinite(p[0])) continue;
    const double x = p[0] - shift, z = p[2];
    // R is a turn of `angle` about y; R⁻¹ turns back.
    p[0] = static_cast<float>(std::cos(angle) * x - std::sin(angle) * z);
    p[2] = static_cast<float>(std::sin(angle) * x + std::cos(angle) * z);
  }
  return moved;
}

TEST_F(TrackingSessionsTest, TheRealFrameSeenByAMovingCameraKeepsItsTrack) {
  OBJMEM_REQUIRE_REAL_SCENE(path);
  StartServer();
  absl::StatusOr<SceneCloud> frame = LoadSceneFile(*path);
  ASSERT_TRUE(frame.ok());
  int64_t track_id = 0;
  std::string first_label;
  for (int step = 0; step < 5; ++step) {
    const SceneCloud seen = SeenFrom(*frame, step);
    v1::TrackFrameRequest request =
        testing::TrackFrameOf(seen, "mug-table", step / 15.0);
    request.set_frame_id("camera");
    request.set_fixed_frame("map");
    *request.mutable_camera_pose() = PoseAt(step);
    absl::StatusOr<v1::TrackFrameResponse> r = Track(request);
    ASSERT_TRUE(r.ok()) << r.status();
    SCOPED_TRACE(absl::StrCat("step ", step));
    EXPECT_EQ(r->session(), "mug-table");
    EXPECT_EQ(r->session_opened(), step == 0);
    EXPECT_EQ(r->frame(), static_cast<uint64_t>(step));
    EXPECT_EQ(r->frame_id(), "map");
    ASSERT_EQ(r->objects_size(), 1) << r->scene().reason();
    const v1::TrackedObject& mug = r->objects(0);
    if (step == 0) {
      track_id = mug.track_id();
      first_label = mug.object().recognition().label();
      EXPECT_FALSE(first_label.empty());
    }
    EXPECT_EQ(mug.track_id(), track_id);
    EXPECT_EQ(mug.frames_seen(), step + 1);
    EXPECT_EQ(mug.state(), step >= 2 ? v1::TRACK_STATE_CONFIRMED
                                     : v1::TRACK_STATE_TENTATIVE);
    EXPECT_FALSE(mug.reidentified());
    EXPECT_EQ(mug.fused_label(), first_label);
    // No mug was taught: the evidence is spread over the categories near
    // it, and the confidence is the fused label's share.
    ASSERT_GE(mug.votes_size(), 2);
    EXPECT_EQ(mug.votes(0).label(), first_label);
    EXPECT_DOUBLE_EQ(mug.confidence(), mug.votes(0).evidence());
    EXPECT_GT(mug.confidence(), 0);
    EXPECT_LT(mug.confidence(), 1);
    // The answer shows the neighbours asked for (1), though fusion drew on
    // more.
    EXPECT_EQ(mug.object().recognition().neighbours_size(), 1);
    EXPECT_FALSE(mug.object().recognition().recognition_id().empty());
    EXPECT_TRUE(r->ended().empty());
  }

  // Without the poses, the same moved frames are other places: by the last
  // step the mug has moved 12 cm in the camera's frame, past the gate.
  v1::TrackFrameRequest still = testing::TrackFrameOf(*frame, "unposed", 0);
  still.set_frame_id("camera");
  absl::StatusOr<v1::TrackFrameResponse> r = Track(still);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->objects_size(), 1);
  const SceneCloud far = SeenFrom(*frame, 4);
  *still.mutable_scene()->mutable_cloud() = CloudToProto(far.points);
  still.set_stamp(1);
  absl::StatusOr<v1::TrackFrameResponse> moved = Track(still);
  ASSERT_TRUE(moved.ok()) << moved.status();
  ASSERT_EQ(moved->objects_size(), 1);
  EXPECT_NE(moved->objects(0).track_id(), r->objects(0).track_id());
  EXPECT_FALSE(moved->session_opened());
}

TEST_F(TrackingSessionsTest, SyntheticObjectsKeepTheirIdsOverTheStream) {
  StartServer();
  grpc::ClientContext context;
  context.AddMetadata("x-robot-id", "robot");
  std::unique_ptr<
      grpc::ClientReaderWriter<v1::TrackFrameRequest, v1::TrackFrameResponse>>
      stream = stub_->TrackScenes(&context);
  std::set<int64_t> ids;
  for (int frame = 0; frame < 4; ++frame) {
    // Only the first frame names the session.
    v1::TrackFrameRequest request =
        SyntheticFrame(frame == 0 ? "kitchen" : "", frame / 15.0);
    ASSERT_TRUE(stream->Write(request));
    v1::TrackFrameResponse response;
    ASSERT_TRUE(stream->Read(&response));
    ASSERT_EQ(response.code(), 0) << response.message();
    EXPECT_EQ(response.session(), "kitchen");
    ASSERT_EQ(response.objects_size(), 3) << response.scene().reason();
    std::set<int64_t> seen;
    for (const v1::TrackedObject& object : response.objects()) {
      seen.insert(object.track_id());
      EXPECT_EQ(object.fused_label(), object.object().recognition().label());
    }
    EXPECT_EQ(seen.size(), 3u);
    if (frame == 0) ids = seen;
    EXPECT_EQ(seen, ids) << "frame " << frame;
    if (frame == 1) {
      // While the stream lasts, its session is its own.
      absl::StatusOr<v1::TrackFrameResponse> other =
          Track(SyntheticFrame("kitchen", 1));
      EXPECT_EQ(other.status().code(), absl::StatusCode::kAlreadyExists);
      EXPECT_NE(other.status().message().find("another TrackScenes stream"),
                std::string::npos)
          << other.status();
      // Another robot's "kitchen" is another session.
      absl::StatusOr<v1::TrackFrameResponse> theirs =
          Track(SyntheticFrame("kitchen", 0), "other-robot");
      ASSERT_TRUE(theirs.ok()) << theirs.status();
      EXPECT_TRUE(theirs->session_opened());
    }
  }
  // A bad frame on the stream is answered with its error; the stream and
  // its session go on.
  v1::TrackFrameRequest back = SyntheticFrame("", 0.01);
  ASSERT_TRUE(stream->Write(back));
  v1::TrackFrameResponse refused;
  ASSERT_TRUE(stream->Read(&refused));
  EXPECT_EQ(refused.code(),
            static_cast<int>(grpc::StatusCode::INVALID_ARGUMENT));
  EXPECT_NE(refused.message().find("stamp is 0.01; it must not go back"),
            std::string::npos)
      << refused.message();
  ASSERT_TRUE(stream->Write(SyntheticFrame("", 1)));
  v1::TrackFrameResponse next;
  ASSERT_TRUE(stream->Read(&next));
  ASSERT_EQ(next.code(), 0) << next.message();
  EXPECT_EQ(next.frame(), 4u);
  ASSERT_TRUE(stream->WritesDone());
  v1::TrackFrameResponse none;
  EXPECT_FALSE(stream->Read(&none));
  EXPECT_TRUE(stream->Finish().ok());
  // The stream's end ended its session: a frame opens it afresh.
  absl::StatusOr<v1::TrackFrameResponse> reopened =
      Track(SyntheticFrame("kitchen", 5));
  ASSERT_TRUE(reopened.ok()) << reopened.status();
  EXPECT_TRUE(reopened->session_opened());
}

// Issue 43 §8: a stream whose connection is reset in the middle of a
// frame (through a FaultProxy on loopback, the 4.6 MB frame still on its
// way) ends its session and changes nothing; the server answers the next
// caller, who opens the session afresh.
TEST_F(TrackingSessionsTest, AStreamCutMidFrameEndsItsSessionOnly) {
  StartServer();
  const int64_t instances = InstanceCount();
  std::string error;
  std::unique_ptr<testing::FaultProxy> proxy =
      testing::FaultProxy::Start(server_->port(), error);
  ASSERT_NE(proxy, nullptr) << error;
  auto through = v1::PerceptualMemory::NewStub(
      grpc::CreateChannel(absl::StrCat("127.0.0.1:", proxy->port()),
                          grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  context.AddMetadata("x-robot-id", "robot");
  auto stream = through->TrackScenes(&context);
  ASSERT_TRUE(stream->Write(SyntheticFrame("cut", 0)));
  v1::TrackFrameResponse first;
  ASSERT_TRUE(stream->Read(&first));
  ASSERT_EQ(first.code(), 0) << first.message();
  // The next frame crawls (each byte waits 50 ms each way) and the
  // connection is reset while it is on the wire.
  proxy->Delay(std::chrono::milliseconds(100));
  std::thread writer([&] { (void)stream->Write(SyntheticFrame("", 1)); });
  std::this_thread::sleep_for(std::chrono::milliseconds(60));
  proxy->Cut();
  writer.join();
  v1::TrackFrameResponse none;
  EXPECT_FALSE(stream->Read(&none));
  EXPECT_FALSE(stream->Finish().ok());
  // The server noticed the stream's end: the session is free again, and
  // a frame of the same name opens it afresh.
  absl::StatusOr<v1::TrackFrameResponse> reopened;
  for (int attempt = 0; attempt < 100; ++attempt) {
    reopened = Track(SyntheticFrame("cut", 2));
    if (reopened.ok() ||
        reopened.status().code() != absl::StatusCode::kAlreadyExists) {
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(reopened.ok()) << reopened.status();
  EXPECT_TRUE(reopened->session_opened());
  EXPECT_EQ(reopened->frame(), 0u);
  EXPECT_EQ(InstanceCount(), instances);
}

TEST_F(TrackingSessionsTest, BadFramesAreRefusedByNameAndChangeNothing) {
  server::ServerOptions options;
  options.limits.sessions.max_sessions = 2;
  StartServer(options);
  const int64_t instances = InstanceCount();
  const auto expect = [&](const v1::TrackFrameRequest& request,
                          absl::StatusCode code, const std::string& text) {
    absl::StatusOr<v1::TrackFrameResponse> r = Track(request);
    ASSERT_FALSE(r.ok()) << text;
    EXPECT_EQ(r.status().code(), code) << r.status();
    EXPECT_NE(r.status().message().find(text), std::string::npos) << r.status();
  };
  v1::TrackFrameRequest bad = SyntheticFrame("", 0);
  expect(bad, absl::StatusCode::kInvalidArgument, "session is 0 bytes");
  bad.set_session("a/b");
  expect(bad, absl::StatusCode::kInvalidArgument, "session may hold only");
  bad = SyntheticFrame("s", 0);
  bad.mutable_camera_pose()->mutable_orientation()->set_w(2);
  expect(bad, absl::StatusCode::kInvalidArgument,
         "camera_pose.orientation has norm 2");
  bad = SyntheticFrame("s", 0);
  bad.mutable_options()->set_confirm_frames(0);
  expect(bad, absl::StatusCode::kInvalidArgument,
         "confirm_frames is 0; it must be in [1, 100]");
  bad = SyntheticFrame("s", NAN);
  expect(bad, absl::StatusCode::kInvalidArgument, "stamp is nan");
  bad = SyntheticFrame("s", 0);
  bad.mutable_scene()->set_top_k(0);
  expect(bad, absl::StatusCode::kInvalidArgument, "top_k");
  bad = SyntheticFrame("s", 0);
  bad.mutable_scene()->mutable_options()->set_cluster_tolerance(-1);
  expect(bad, absl::StatusCode::kInvalidArgument, "cluster_tolerance is -1");
  // None of those opened a session: the first good frame does.
  absl::StatusOr<v1::TrackFrameResponse> first = Track(SyntheticFrame("s", 1));
  ASSERT_TRUE(first.ok()) << first.status();
  EXPECT_TRUE(first->session_opened());
  EXPECT_EQ(first->frame(), 0u);

  // Frames that do not continue the session.
  expect(SyntheticFrame("s", 0.5), absl::StatusCode::kInvalidArgument,
         "stamp is 0.5; it must not go back");
  bad = SyntheticFrame("s", 2);
  *bad.mutable_camera_pose()->mutable_orientation() = v1::Quaternion();
  bad.mutable_camera_pose()->mutable_orientation()->set_w(1);
  expect(bad, absl::StatusCode::kInvalidArgument,
         "camera_pose is set but session s's frames are from a fixed camera");
  bad = SyntheticFrame("s", 2);
  bad.mutable_scene()->set_width(bad.scene().width() + 1);
  expect(bad, absl::StatusCode::kInvalidArgument, "but session s's frames are");
  bad = SyntheticFrame("s", 2);
  bad.set_frame_id("other_camera");
  expect(bad, absl::StatusCode::kInvalidArgument,
         "frame_id is 'other_camera' but session s's camera is 'camera'");
  bad = SyntheticFrame("s", 2);
  bad.mutable_options()->set_confirm_frames(5);
  expect(bad, absl::StatusCode::kFailedPrecondition, "options differ");
  // The limit on sessions, named by its flag.
  ASSERT_TRUE(Track(SyntheticFrame("t", 0)).ok());
  expect(SyntheticFrame("u", 0), absl::StatusCode::kResourceExhausted,
         "--max-sessions 2");

  // Nothing changed: the session goes on from its one frame, its tracks
  // kept, and the memory holds what it held.
  absl::StatusOr<v1::TrackFrameResponse> next = Track(SyntheticFrame("s", 2));
  ASSERT_TRUE(next.ok()) << next.status();
  EXPECT_FALSE(next->session_opened());
  EXPECT_EQ(next->frame(), 1u);
  ASSERT_EQ(next->objects_size(), first->objects_size());
  for (int i = 0; i < next->objects_size(); ++i) {
    EXPECT_EQ(next->objects(i).track_id(), first->objects(i).track_id());
    EXPECT_EQ(next->objects(i).frames_seen(), 2);
  }
  EXPECT_EQ(InstanceCount(), instances);
}

TEST_F(TrackingSessionsTest, CorrectingATrackTeachesItsViewsInOneWrite) {
  StartServer();
  absl::StatusOr<v1::TrackFrameResponse> r;
  for (int frame = 0; frame < 4; ++frame) {
    r = Track(SyntheticFrame("desk", frame));
    ASSERT_TRUE(r.ok()) << r.status();
  }
  ASSERT_EQ(r->objects_size(), 3);
  const v1::TrackedObject& cup = r->objects(0);
  ASSERT_NE(cup.fused_label(), "mug");
  const int64_t before = InstanceCount();
  const std::string first_view = cup.object().recognition().recognition_id();

  // Refusals first, each naming what is missing; none stores anything.
  const auto refused = [](const absl::StatusOr<v1::CorrectResponse>& c,
                          absl::StatusCode code, const std::string& text) {
    ASSERT_FALSE(c.ok()) << text;
    EXPECT_EQ(c.status().code(), code) << c.status();
    EXPECT_NE(c.status().message().find(text), std::string::npos) << c.status();
  };
  refused(CorrectTrack("mug", "nowhere", cup.track_id()),
          absl::StatusCode::kNotFound, "session nowhere is not open");
  refused(CorrectTrack("mug", "desk", cup.track_id(), 1, "other-robot"),
          absl::StatusCode::kNotFound, "session desk is not open");
  refused(CorrectTrack("mug", "desk", 999), absl::StatusCode::kNotFound,
          "track 999");
  refused(CorrectTrack("mug", "desk", cup.track_id(), 0),
          absl::StatusCode::kInvalidArgument, "track.views is 0");
  refused(CorrectTrack("mug", "desk", cup.track_id(), 65),
          absl::StatusCode::kInvalidArgument, "it must be 1 to 64");
  refused(CorrectTrack("", "desk", cup.track_id()),
          absl::StatusCode::kInvalidArgument, "label");
  EXPECT_EQ(InstanceCount(), before);

  // Its views, stored at once. The synthetic frames are alike, so the kept
  // views are few; at most the three asked for.
  absl::StatusOr<v1::CorrectResponse> taught =
      CorrectTrack("mug", "desk", cup.track_id(), 3);
  ASSERT_TRUE(taught.ok()) << taught.status();
  ASSERT_GE(taught->instance_ids_size(), 1);
  EXPECT_LE(taught->instance_ids_size(), 3);
  EXPECT_EQ(taught->instance_id(), taught->instance_ids(0));
  EXPECT_EQ(InstanceCount(), before + taught->instance_ids_size());
  grpc::ClientContext context;
  context.AddMetadata("x-robot-id", "robot");
  v1::GetInstanceRequest get;
  get.set_instance_id(taught->instance_id());
  v1::Instance stored;
  ASSERT_TRUE(stub_->GetInstance(&context, get, &stored).ok());
  EXPECT_EQ(stored.label(), "mug");
  EXPECT_EQ(stored.robot_id(), "robot");
  // Each view's provenance says where it was seen: the session, the track
  // and its own frame's stamp (the latest view first: frame 3), in
  // GetInstance with and without the cloud and in the listing.
  ASSERT_TRUE(stored.has_track());
  EXPECT_EQ(stored.track().robot_id(), "robot");
  EXPECT_EQ(stored.track().session(), "desk");
  EXPECT_EQ(stored.track().track_id(), cup.track_id());
  EXPECT_EQ(stored.track().stamp(), 3.0);
  std::set<double> stamps;
  for (int64_t id : taught->instance_ids()) {
    grpc::ClientContext with_cloud;
    with_cloud.AddMetadata("x-robot-id", "robot");
    get.set_instance_id(id);
    get.set_include_cloud(true);
    v1::Instance one;
    ASSERT_TRUE(stub_->GetInstance(&with_cloud, get, &one).ok());
    EXPECT_GT(one.cloud().xyz_size(), 0);
    EXPECT_EQ(one.track().session(), "desk");
    EXPECT_EQ(one.track().track_id(), cup.track_id());
    stamps.insert(one.track().stamp());
  }
  EXPECT_EQ(stamps.size(), static_cast<size_t>(taught->instance_ids_size()));
  for (double stamp : stamps) EXPECT_TRUE(stamp >= 0 && stamp <= 3) << stamp;
  grpc::ClientContext listing;
  listing.AddMetadata("x-robot-id", "robot");
  v1::ListInstancesResponse listed;
  ASSERT_TRUE(stub_->ListInstances(&listing, {}, &listed).ok());
  int from_tracks = 0;
  for (const v1::Instance& instance : listed.instances()) {
    EXPECT_EQ(instance.has_track(), instance.label() == "mug")
        << instance.instance_id();
    from_tracks += instance.has_track();
  }
  EXPECT_EQ(from_tracks, taught->instance_ids_size());

  // The next frame says mug, for the fused label and (its views now in the
  // memory) the frame's own answer; the other tracks are untouched.
  absl::StatusOr<v1::TrackFrameResponse> next =
      Track(SyntheticFrame("desk", 4));
  ASSERT_TRUE(next.ok()) << next.status();
  ASSERT_EQ(next->objects_size(), 3);
  EXPECT_EQ(next->objects(0).track_id(), cup.track_id());
  EXPECT_EQ(next->objects(0).fused_label(), "mug");
  EXPECT_EQ(next->objects(0).object().recognition().label(), "mug");
  EXPECT_EQ(next->objects(0).object().recognition().distance(), 0.0f);
  for (int i = 1; i < 3; ++i) {
    EXPECT_EQ(next->objects(i).fused_label(), r->objects(i).fused_label());
  }
}

// Issue 43 §4: a person watches a robot's live session from another
// robot id (the console's): the sessions listed, the latest frame as the
// robot got it, its points once the watch began, only newer frames sent,
// and the watched robot's track taught by the watcher.
TEST_F(TrackingSessionsTest, AWatcherSeesARobotsLatestFrameAndTeachesItsTrack) {
  StartServer();
  const auto call = [this](auto method, const auto& request, auto& response,
                           const std::string& robot = "operator") {
    grpc::ClientContext context;
    context.AddMetadata("x-robot-id", robot);
    const grpc::Status status =
        (stub_.get()->*method)(&context, request, &response);
    return absl::Status(static_cast<absl::StatusCode>(status.error_code()),
                        status.error_message());
  };
  absl::StatusOr<v1::TrackFrameResponse> first =
      Track(SyntheticFrame("desk", 0), "arm-7");
  ASSERT_TRUE(first.ok()) << first.status();
  ASSERT_TRUE(Track(SyntheticFrame("other", 0), "arm-8").ok());

  v1::ListSessionsRequest list;
  v1::ListSessionsResponse listed;
  ASSERT_TRUE(
      call(&v1::PerceptualMemory::Stub::ListSessions, list, listed).ok());
  ASSERT_EQ(listed.sessions_size(), 2);
  EXPECT_EQ(listed.sessions(0).robot_id(), "arm-8");  // the latest frame first
  list.set_robot_id("arm-7");
  ASSERT_TRUE(
      call(&v1::PerceptualMemory::Stub::ListSessions, list, listed).ok());
  ASSERT_EQ(listed.sessions_size(), 1);
  const v1::SessionInfo& info = listed.sessions(0);
  EXPECT_EQ(info.session(), "desk");
  EXPECT_EQ(info.frames(), 1u);
  EXPECT_EQ(info.tracks(), 3);
  EXPECT_EQ(info.frame_id(), "camera");
  EXPECT_FALSE(info.streamed());
  EXPECT_FALSE(listed.replica_id().empty());

  // Its latest frame, as arm-7 was answered; no points kept before a watch.
  v1::GetSessionRequest get;
  get.set_robot_id("arm-7");
  get.set_session("desk");
  get.set_include_cloud(true);
  v1::GetSessionResponse got;
  ASSERT_TRUE(call(&v1::PerceptualMemory::Stub::GetSession, get, got).ok());
  ASSERT_TRUE(got.has_latest());
  EXPECT_EQ(got.latest().frame(), 0u);
  ASSERT_EQ(got.latest().objects_size(), 3);
  EXPECT_EQ(got.latest().objects(1).track_id(), first->objects(1).track_id());
  EXPECT_EQ(got.latest().objects(1).fused_label(),
            first->objects(1).fused_label());
  EXPECT_FALSE(got.has_cloud());
  // The next frame's points are kept for the watcher, every one finite.
  absl::StatusOr<v1::TrackFrameResponse> second =
      Track(SyntheticFrame("desk", 1), "arm-7");
  ASSERT_TRUE(second.ok()) << second.status();
  get.set_after_frame(0);
  ASSERT_TRUE(call(&v1::PerceptualMemory::Stub::GetSession, get, got).ok());
  ASSERT_TRUE(got.has_latest());
  EXPECT_EQ(got.latest().frame(), 1u);
  const int points = got.cloud().xyz_size() / 3;
  EXPECT_GT(points, 1000);
  EXPECT_LE(points, 100'000);
  EXPECT_EQ(got.cloud().rgb().size(), 3u * points);
  for (float v : got.cloud().xyz()) ASSERT_TRUE(std::isfinite(v));
  // Nothing newer: the session's summary only.
  get.set_after_frame(1);
  ASSERT_TRUE(call(&v1::PerceptualMemory::Stub::GetSession, get, got).ok());
  EXPECT_FALSE(got.has_latest());
  EXPECT_FALSE(got.has_cloud());
  EXPECT_EQ(got.info().frames(), 2u);

  // The watcher teaches arm-7's track; arm-7's next frame says so, and the
  // views' provenance names both robots.
  const int64_t track = second->objects(0).track_id();
  v1::CorrectRequest correct;
  correct.set_label("mug");
  correct.mutable_track()->set_session("desk");
  correct.mutable_track()->set_track_id(track);
  v1::CorrectResponse taught;
  const absl::Status own =
      call(&v1::PerceptualMemory::Stub::Correct, correct, taught);
  EXPECT_EQ(own.code(), absl::StatusCode::kNotFound) << own;  // not its own
  correct.mutable_track()->set_robot_id("arm-7");
  ASSERT_TRUE(call(&v1::PerceptualMemory::Stub::Correct, correct, taught).ok());
  v1::GetInstanceRequest instance;
  instance.set_instance_id(taught.instance_id());
  v1::Instance stored;
  ASSERT_TRUE(
      call(&v1::PerceptualMemory::Stub::GetInstance, instance, stored).ok());
  EXPECT_EQ(stored.robot_id(), "operator");
  EXPECT_EQ(stored.track().robot_id(), "arm-7");
  EXPECT_EQ(stored.track().session(), "desk");
  EXPECT_EQ(stored.track().track_id(), track);
  absl::StatusOr<v1::TrackFrameResponse> third =
      Track(SyntheticFrame("desk", 2), "arm-7");
  ASSERT_TRUE(third.ok()) << third.status();
  EXPECT_EQ(third->objects(0).track_id(), track);
  EXPECT_EQ(third->objects(0).fused_label(), "mug");

  // Refusals, each naming what is wrong.
  const auto refused = [&](v1::GetSessionRequest bad, absl::StatusCode code,
                           const std::string& text) {
    v1::GetSessionResponse none;
    const absl::Status status =
        call(&v1::PerceptualMemory::Stub::GetSession, bad, none);
    EXPECT_EQ(status.code(), code) << status;
    EXPECT_NE(status.message().find(text), std::string::npos) << status;
  };
  v1::GetSessionRequest bad = get;
  bad.set_session("nowhere");
  refused(bad, absl::StatusCode::kNotFound, "session nowhere is not open");
  bad = get;
  bad.set_robot_id("arm 7");
  refused(bad, absl::StatusCode::kInvalidArgument, "robot_id is 'arm 7'");
  bad = get;
  bad.set_session("no/slash");
  refused(bad, absl::StatusCode::kInvalidArgument, "session");
  bad = get;
  bad.clear_robot_id();  // the caller's own: operator has none
  refused(bad, absl::StatusCode::kNotFound, "session desk is not open");
  list.set_robot_id("arm 7");
  EXPECT_EQ(
      call(&v1::PerceptualMemory::Stub::ListSessions, list, listed).code(),
      absl::StatusCode::kInvalidArgument);
  correct.mutable_track()->set_robot_id("arm 7");
  EXPECT_EQ(call(&v1::PerceptualMemory::Stub::Correct, correct, taught).code(),
            absl::StatusCode::kInvalidArgument);
}

TEST_F(TrackingSessionsTest, ATrackWhoseViewsLeftTheCacheIsNotFound) {
  server::ServerOptions options;
  options.recognition_cache_size = 0;  // every view leaves at once
  StartServer(options);
  absl::StatusOr<v1::TrackFrameResponse> r = Track(SyntheticFrame("desk", 0));
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_GE(r->objects_size(), 1);
  const int64_t before = InstanceCount();
  absl::StatusOr<v1::CorrectResponse> taught =
      CorrectTrack("mug", "desk", r->objects(0).track_id());
  ASSERT_FALSE(taught.ok());
  EXPECT_EQ(taught.status().code(), absl::StatusCode::kNotFound);
  EXPECT_NE(taught.status().message().find("left the recognition cache"),
            std::string::npos)
      << taught.status();
  EXPECT_EQ(InstanceCount(), before);
}

}  // namespace
}  // namespace objmem
