// RecognizeScene on the real server (127.0.0.1, OS-chosen port, a real
// SQLite file) through the real client library: the real table-top frame
// and synthetic frames of the sample views, each object recognized exactly
// as Recognize of its points, Correct by a scene object's id, and every bad
// input refused without a crash or a change to the memory.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "cloud_io/cloud_io.h"
#include "evaluation/synthetic_scene.h"
#include "objmem/cloud_proto.h"
#include "scene/scene_object.h"
#include "server/objmem_server.h"
#include "tests/server/server_test_support.h"

namespace objmem {
namespace {

using client::MemoryClient;
using testing::SampleCloud;
using testing::TempDir;

class SceneRecognitionTest : public ::testing::Test {
 protected:
  void StartServer(server::ServerOptions options = {}) {
    absl::StatusOr<std::unique_ptr<server::ObjmemServer>> started =
        testing::StartLoadedServer(options, dir_.path() + "/data");
    ASSERT_TRUE(started.ok()) << started.status();
    server_ = *std::move(started);
  }

  MemoryClient Client() {
    return MemoryClient(absl::StrCat("127.0.0.1:", server_->port()), "robot",
                        std::chrono::seconds(30));
  }

  // Teaches both sample views of each sample category.
  void TeachSamples(MemoryClient& client) {
    for (const char* category : {"cup", "fork", "cocacola", "pepsi", "plate"}) {
      for (int i = 0; i < 2; ++i) {
        ASSERT_TRUE(client.Teach(category, SampleCloud(category, i)).ok());
      }
    }
  }

  // The object's points as the scene has them, sent alone.
  static PointCloud PointsOf(const SceneCloud& scene,
                             const v1::SceneObject& object) {
    std::vector<int> indices(object.point_indices().begin(),
                             object.point_indices().end());
    return ObjectPoints(scene, indices);
  }

  // What the scene answered for the object is what Recognize answers for
  // its points: label, distance and neighbours.
  static void ExpectSameAsAlone(MemoryClient& client, const SceneCloud& scene,
                                const v1::SceneObject& object, int top_k) {
    absl::StatusOr<v1::RecognizeResponse> alone =
        client.Recognize(PointsOf(scene, object), top_k);
    ASSERT_TRUE(alone.ok()) << alone.status();
    const v1::RecognizeResponse& in_scene = object.recognition();
    EXPECT_EQ(in_scene.known(), alone->known());
    EXPECT_EQ(in_scene.label(), alone->label());
    EXPECT_EQ(in_scene.distance(), alone->distance());
    ASSERT_EQ(in_scene.neighbours_size(), alone->neighbours_size());
    for (int n = 0; n < alone->neighbours_size(); ++n) {
      EXPECT_EQ(in_scene.neighbours(n).instance_id(),
                alone->neighbours(n).instance_id());
      EXPECT_EQ(in_scene.neighbours(n).distance(),
                alone->neighbours(n).distance());
    }
    EXPECT_FALSE(in_scene.recognition_id().empty());
    EXPECT_EQ(object.point_count(), object.point_indices_size());
  }

  int64_t InstanceCount(MemoryClient& client) {
    absl::StatusOr<v1::GetMemoryInfoResponse> info = client.GetMemoryInfo();
    EXPECT_TRUE(info.ok());
    return info.ok() ? info->instance_count() : -1;
  }

  TempDir dir_;
  std::unique_ptr<server::ObjmemServer> server_;
};

TEST_F(SceneRecognitionTest, TheRealFrameGivesTheTableAndTheMug) {
  OBJMEM_REQUIRE_REAL_SCENE(path);
  StartServer();
  MemoryClient client = Client();
  TeachSamples(client);
  absl::StatusOr<SceneCloud> scene = LoadSceneFile(*path);
  ASSERT_TRUE(scene.ok());
  // 640 × 480 packed: 4.6 MB on the wire, organized.
  absl::StatusOr<v1::RecognizeSceneResponse> r =
      client.RecognizeScene(*scene, {}, 3, /*include_points=*/true);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_TRUE(r->has_plane()) << r->reason();
  EXPECT_EQ(r->plane().coefficients_size(), 4);
  EXPECT_GE(r->plane().hull_size(), 3);
  ASSERT_EQ(r->objects_size(), 1) << r->reason();
  const v1::SceneObject mug = r->objects(0);
  EXPECT_GT(mug.point_count(), 10'000);
  EXPECT_EQ(mug.recognition().neighbours_size(), 3);
  for (const auto& [low, high] : {std::pair{mug.min().x(), mug.max().x()},
                                  std::pair{mug.min().y(), mug.max().y()},
                                  std::pair{mug.min().z(), mug.max().z()}}) {
    EXPECT_LT(low, high);
    EXPECT_LT(high - low, 0.2f);
  }
  const float q = mug.box_orientation().x() * mug.box_orientation().x() +
                  mug.box_orientation().y() * mug.box_orientation().y() +
                  mug.box_orientation().z() * mug.box_orientation().z() +
                  mug.box_orientation().w() * mug.box_orientation().w();
  EXPECT_NEAR(q, 1.0f, 1e-4f);
  EXPECT_GT(r->times().voxels() + r->times().plane() + r->times().objects(),
            0.0);
  ExpectSameAsAlone(client, *scene, mug, 3);

  // Teaching from the scene needs nothing new: Correct by the object's id
  // stores its segmented points, and the same object is then that label at
  // distance 0.
  const int64_t before = InstanceCount(client);
  absl::StatusOr<int64_t> id =
      client.CorrectById("mug", mug.recognition().recognition_id());
  ASSERT_TRUE(id.ok()) << id.status();
  absl::StatusOr<v1::Instance> stored = client.GetInstance(*id);
  ASSERT_TRUE(stored.ok());
  EXPECT_EQ(stored->label(), "mug");
  EXPECT_EQ(stored->point_count(), mug.point_count());
  EXPECT_EQ(InstanceCount(client), before + 1);
  r = client.RecognizeScene(*scene);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->objects_size(), 1);
  EXPECT_EQ(r->objects(0).recognition().label(), "mug");
  EXPECT_EQ(r->objects(0).recognition().distance(), 0.0f);
  EXPECT_EQ(r->objects(0).point_indices_size(), 0);  // not asked for

  // The same frame as a ROS PointCloud2 (organized, 32-byte points).
  testing::Encoding encoding;
  encoding.height = 480;
  v1::RecognizeSceneRequest request;
  *request.mutable_cloud() = testing::RosCloud(scene->points, encoding);
  auto channel =
      grpc::CreateChannel(absl::StrCat("127.0.0.1:", server_->port()),
                          grpc::InsecureChannelCredentials());
  auto stub = v1::PerceptualMemory::NewStub(channel);
  grpc::ClientContext context;
  context.AddMetadata("x-robot-id", "ros-robot");
  v1::RecognizeSceneResponse ros;
  const grpc::Status status = stub->RecognizeScene(&context, request, &ros);
  ASSERT_TRUE(status.ok()) << status.error_message();
  ASSERT_EQ(ros.objects_size(), 1);
  EXPECT_EQ(ros.objects(0).point_count(), mug.point_count());
  EXPECT_EQ(ros.objects(0).recognition().label(), "mug");
}

TEST_F(SceneRecognitionTest, EachSyntheticObjectIsRecognizedAsItsPointsAlone) {
  StartServer();
  MemoryClient client = Client();
  TeachSamples(client);
  const PointCloud cup = SampleCloud("cup", 1), can = SampleCloud("pepsi", 1),
                   coke = SampleCloud("cocacola", 0);
  absl::StatusOr<SyntheticScene> scene =
      RenderSyntheticScene({&cup, &can, &coke}, SyntheticSceneOptions{});
  ASSERT_TRUE(scene.ok());
  v1::SceneOptions options;
  options.mutable_up()->set_x(scene->up[0]);
  options.mutable_up()->set_y(scene->up[1]);
  options.mutable_up()->set_z(scene->up[2]);
  absl::StatusOr<v1::RecognizeSceneResponse> r =
      client.RecognizeScene(scene->cloud, options, 2, true);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_TRUE(r->has_plane()) << r->reason();
  ASSERT_EQ(r->objects_size(), 3) << r->reason();
  double previous = 0;
  for (const v1::SceneObject& object : r->objects()) {
    ExpectSameAsAlone(client, scene->cloud, object, 2);
    const double distance =
        std::sqrt(object.centroid().x() * object.centroid().x() +
                  object.centroid().y() * object.centroid().y() +
                  object.centroid().z() * object.centroid().z());
    EXPECT_GE(distance, previous);  // nearest first
    previous = distance;
  }
  // max_objects: the nearest one, the other two counted.
  options.set_max_objects(1);
  r = client.RecognizeScene(scene->cloud, options);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->objects_size(), 1);
  EXPECT_EQ(r->objects_not_recognized(), 2);
}

TEST_F(SceneRecognitionTest, BadInputIsRefusedAndChangesNothing) {
  server::ServerOptions options;
  options.limits.max_scene_points = 400'000;
  StartServer(options);
  MemoryClient client = Client();
  TeachSamples(client);
  const int64_t before = InstanceCount(client);
  const auto expect = [&](const absl::StatusOr<v1::RecognizeSceneResponse>& r,
                          absl::StatusCode code, const std::string& text) {
    ASSERT_FALSE(r.ok()) << text;
    EXPECT_EQ(r.status().code(), code) << r.status();
    EXPECT_NE(r.status().message().find(text), std::string::npos) << r.status();
  };
  SceneCloud small;
  small.width = 20;
  small.height = 10;
  small.points.xyz.assign(3 * 200, 0.5f);
  small.points.rgb.assign(3 * 200, 100);

  // Too many points: named with the flag.
  SceneCloud huge;
  huge.width = 1000;
  huge.height = 401;
  huge.points.xyz.assign(3 * 401'000, 1.0f);
  expect(client.RecognizeScene(huge), absl::StatusCode::kResourceExhausted,
         "--max-scene-points");

  // width × height not the points.
  v1::RecognizeSceneRequest request;
  *request.mutable_cloud() = CloudToProto(small.points);
  request.set_width(21);
  request.set_height(10);
  auto channel =
      grpc::CreateChannel(absl::StrCat("127.0.0.1:", server_->port()),
                          grpc::InsecureChannelCredentials());
  auto stub = v1::PerceptualMemory::NewStub(channel);
  const auto call = [&](const v1::RecognizeSceneRequest& message)
      -> absl::StatusOr<v1::RecognizeSceneResponse> {
    grpc::ClientContext context;
    context.AddMetadata("x-robot-id", "robot");
    v1::RecognizeSceneResponse response;
    const grpc::Status status =
        stub->RecognizeScene(&context, message, &response);
    if (!status.ok()) {
      return absl::Status(static_cast<absl::StatusCode>(status.error_code()),
                          status.error_message());
    }
    return response;
  };
  expect(call(request), absl::StatusCode::kInvalidArgument, "width × height");

  // Bad options, each named with its limit.
  const struct {
    void (*set)(v1::SceneOptions&);
    std::string text;
  } bad[] = {
      {[](v1::SceneOptions& o) { o.set_cluster_tolerance(-0.01); },
       "cluster_tolerance is -0.01; it must be a finite value > 0"},
      {[](v1::SceneOptions& o) {
         o.set_min_height_cap(0.3);
         o.set_max_height(0.2);
       },
       "min_height_cap is 0.3; it must be below max_height (0.2)"},
      {[](v1::SceneOptions& o) { o.set_min_height_sigmas(-2); },
       "min_height_sigmas is -2; it must be in [0, 100]"},
      {[](v1::SceneOptions& o) { o.mutable_up(); }, "up is (0, 0, 0)"},
      {[](v1::SceneOptions& o) {
         o.set_min_object_voxels(50);
         o.set_max_object_voxels(40);
       },
       "max_object_voxels is 40; it must be at least min_object_voxels"},
      {[](v1::SceneOptions& o) { o.set_max_objects(0); },
       "max_objects is 0; it must be in [1, 256]"},
  };
  for (const auto& b : bad) {
    v1::SceneOptions options;
    b.set(options);
    expect(client.RecognizeScene(small, options),
           absl::StatusCode::kInvalidArgument, b.text);
  }
  expect(client.RecognizeScene(small, {}, 0),
         absl::StatusCode::kInvalidArgument, "top_k is 0");
  // A colour memory needs colour.
  SceneCloud grey = small;
  grey.points.rgb.clear();
  expect(client.RecognizeScene(grey), absl::StatusCode::kInvalidArgument,
         "rgb");

  // An all-NaN frame, and one whose objects are all too small: answers
  // with the reason, no error.
  SceneCloud nan_frame;
  nan_frame.width = 640;
  nan_frame.height = 480;
  nan_frame.points.xyz.assign(3 * 640 * 480,
                              std::numeric_limits<float>::quiet_NaN());
  nan_frame.points.rgb.assign(3 * 640 * 480, 0);
  absl::StatusOr<v1::RecognizeSceneResponse> r =
      client.RecognizeScene(nan_frame);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_FALSE(r->has_plane());
  EXPECT_EQ(r->objects_size(), 0);
  EXPECT_NE(r->reason().find("no plane"), std::string::npos) << r->reason();
  const PointCloud cup = SampleCloud("cup", 0);
  absl::StatusOr<SyntheticScene> small_objects =
      RenderSyntheticScene({&cup}, SyntheticSceneOptions{});
  ASSERT_TRUE(small_objects.ok());
  v1::SceneOptions large_only;
  large_only.set_min_object_voxels(5000);
  r = client.RecognizeScene(small_objects->cloud, large_only);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_TRUE(r->has_plane()) << r->reason();
  EXPECT_EQ(r->objects_size(), 0);
  EXPECT_NE(r->reason().find("no object on the plane"), std::string::npos)
      << r->reason();

  // Nothing changed, and the server still answers.
  EXPECT_EQ(InstanceCount(client), before);
  EXPECT_TRUE(client.Recognize(SampleCloud("cup", 0)).ok());
}

}  // namespace
}  // namespace objmem
