// The real server on 127.0.0.1 (OS-chosen port) over a real SQLite file,
// driven through the real client library.
#include "server/objmem_server.h"

#include <grpcpp/generic/generic_stub.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "objmem/cloud_proto.h"
#include "objmem/status_conversion.h"
#include "storage/sqlite_memory_store.h"
#include "tests/server/server_test_support.h"

namespace objmem {
namespace {

using client::MemoryClient;
using testing::SampleCloud;
using testing::TempDir;

class ObjmemServerTest : public ::testing::Test {
 protected:
  // Starts a server on an OS-chosen port over this test's data directory.
  absl::StatusOr<std::unique_ptr<server::ObjmemServer>> TryStart(
      server::ServerOptions options) {
    options.listen = "127.0.0.1:0";
    options.storage.data_dir = dir_.path() + "/data";
    return server::ObjmemServer::Start(options);
  }

  void StartServer(server::ServerOptions options = {}, bool wait = true) {
    absl::StatusOr<std::unique_ptr<server::ObjmemServer>> started =
        TryStart(std::move(options));
    ASSERT_TRUE(started.ok()) << started.status();
    server_ = *std::move(started);
    if (wait) {
      ASSERT_TRUE(server_->WaitUntilLoaded().ok());
    }
  }

  // The stored memory, whose configuration names `stored` (for example
  // "color_model=per_point"), is refused by a server under the service
  // defaults, the message naming both configurations; with --redescribe
  // the server starts, converted.
  void RedescribeToTheDefaults(const std::string& stored) {
    server::ServerOptions current;
    current.recognition = ServiceDefaultRecognitionOptions();
    absl::StatusOr<std::unique_ptr<server::ObjmemServer>> refused =
        TryStart(current);
    ASSERT_FALSE(refused.ok());
    EXPECT_EQ(refused.status().code(), absl::StatusCode::kFailedPrecondition);
    EXPECT_NE(refused.status().message().find(stored), std::string::npos)
        << refused.status();
    EXPECT_NE(refused.status().message().find("color_model=histogram "),
              std::string::npos)
        << refused.status();
    current.redescribe = true;
    StartServer(current);
  }

  MemoryClient Client(const std::string& robot = "test-robot") {
    return MemoryClient(absl::StrCat("127.0.0.1:", server_->port()), robot,
                        std::chrono::seconds(20));
  }

  // Instances as the store has them, whatever the memory says.
  size_t StoredCount() {
    MemoryClient client = Client();
    v1::ListInstancesRequest request;
    request.set_page_size(1000);
    absl::StatusOr<v1::ListInstancesResponse> page =
        client.ListInstances(request);
    EXPECT_TRUE(page.ok()) << page.status();
    return page.ok() ? page->instances_size() : 0;
  }

  TempDir dir_;
  std::unique_ptr<server::ObjmemServer> server_;
};

TEST_F(ObjmemServerTest, TeachRecognizeCorrectRoundTrip) {
  StartServer();
  MemoryClient client = Client("alpha");
  absl::StatusOr<int64_t> cup = client.Teach("cup", SampleCloud("cup", 0));
  absl::StatusOr<int64_t> fork = client.Teach("fork", SampleCloud("fork", 0));
  ASSERT_TRUE(cup.ok() && fork.ok()) << cup.status() << fork.status();
  EXPECT_NE(*cup, *fork);

  absl::StatusOr<v1::RecognizeResponse> seen =
      client.Recognize(SampleCloud("cup", 1), 2);
  ASSERT_TRUE(seen.ok()) << seen.status();
  EXPECT_TRUE(seen->known());
  EXPECT_EQ(seen->label(), "cup");
  ASSERT_EQ(seen->neighbours_size(), 2);
  EXPECT_EQ(seen->neighbours(0).instance_id(), *cup);
  EXPECT_LE(seen->neighbours(0).distance(), seen->neighbours(1).distance());
  EXPECT_FALSE(seen->recognition_id().empty());

  // Correct by id: no cloud resent; recorded as a correction by "beta".
  MemoryClient beta = Client("beta");
  absl::StatusOr<int64_t> corrected =
      beta.CorrectById("mug", seen->recognition_id());
  ASSERT_TRUE(corrected.ok()) << corrected.status();
  absl::StatusOr<v1::Instance> instance = client.GetInstance(*corrected);
  ASSERT_TRUE(instance.ok()) << instance.status();
  EXPECT_EQ(instance->label(), "mug");
  EXPECT_EQ(instance->robot_id(), "beta");
  EXPECT_EQ(instance->event(), v1::LEARNING_EVENT_CORRECT);
  EXPECT_EQ(instance->point_count(),
            static_cast<int64_t>(SampleCloud("cup", 1).size()));
  EXPECT_EQ(instance->shape_size(), 675);
  // The same view now recognizes as the corrected label, at distance 0.
  absl::StatusOr<v1::RecognizeResponse> again =
      client.Recognize(SampleCloud("cup", 1));
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->label(), "mug");
  EXPECT_EQ(again->distance(), 0.0f);

  // Correct with the cloud itself.
  absl::StatusOr<int64_t> with_cloud =
      client.CorrectWithCloud("fork", SampleCloud("fork", 1));
  ASSERT_TRUE(with_cloud.ok()) << with_cloud.status();
  EXPECT_EQ(client.GetInstance(*with_cloud)->event(),
            v1::LEARNING_EVENT_CORRECT);

  absl::StatusOr<v1::ListCategoriesResponse> categories =
      client.ListCategories();
  ASSERT_TRUE(categories.ok());
  ASSERT_EQ(categories->categories_size(), 3);
  EXPECT_EQ(categories->categories(0).name(), "cup");
  EXPECT_EQ(categories->categories(1).name(), "fork");
  EXPECT_EQ(categories->categories(1).instance_count(), 2);

  absl::StatusOr<v1::GetMemoryInfoResponse> info = client.GetMemoryInfo();
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->instance_count(), 4);
  EXPECT_EQ(info->config().shape_descriptor(), "good");
  EXPECT_EQ(info->descriptor_size(), 675);
  // A new memory gets the service defaults.
  EXPECT_EQ(info->config().sign_mode(), "per_axis");
  EXPECT_EQ(info->config().color_space(), "hsv");
  EXPECT_EQ(info->config().color_model(), "histogram");
  EXPECT_EQ(info->config().color_bins(), "8");
  EXPECT_FLOAT_EQ(info->config().color_weight(), 0.9f);
  EXPECT_EQ(info->config().description(),
            DescribeRecognitionOptions(ServiceDefaultRecognitionOptions()));
}

// Issue 13 §1: a ROS PointCloud2 (organized with NaN holes, big-endian,
// FLOAT64) is described exactly as its packed equivalent.
TEST_F(ObjmemServerTest, PointCloud2ViewsMatchTheirPackedEquivalents) {
  StartServer();
  MemoryClient client = Client();
  PointCloud cup = SampleCloud("cup", 0);  // 701 points
  absl::StatusOr<int64_t> packed = client.Teach("cup", cup);
  ASSERT_TRUE(packed.ok()) << packed.status();
  // Three rows of 234 points: the cup's 701 and one NaN hole.
  PointCloud organized = cup;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  organized.xyz.insert(organized.xyz.begin() + 3 * 350, {nan, nan, nan});
  organized.rgb.insert(organized.rgb.begin() + 3 * 350, {0, 0, 0});
  for (const testing::Encoding encoding :
       {testing::Encoding{.big_endian = true, .height = 3},
        testing::Encoding{.float64 = true, .height = 3, .row_padding = 7}}) {
    v1::TeachRequest request;
    request.set_label("cup");
    *request.mutable_cloud() = testing::RosCloud(organized, encoding);
    v1::TeachResponse taught;
    const grpc::Status status =
        client.stub().Teach(client.NewContext().get(), request, &taught);
    ASSERT_TRUE(status.ok()) << status.error_message();
    absl::StatusOr<v1::Instance> a = client.GetInstance(*packed);
    absl::StatusOr<v1::Instance> b = client.GetInstance(taught.instance_id());
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_EQ(b->point_count(), 701);  // the hole is not a point
    ASSERT_EQ(a->shape_size(), b->shape_size());
    for (int i = 0; i < a->shape_size(); ++i) {
      EXPECT_NEAR(a->shape(i), b->shape(i), 1e-6) << i;
    }
    for (int i = 0; i < a->color_size(); ++i) {
      EXPECT_NEAR(a->color(i), b->color(i), 1e-6) << i;
    }
    // Both ways at once is refused.
    *request.mutable_cloud()->mutable_xyz() = {cup.xyz.begin(), cup.xyz.end()};
    const grpc::Status both =
        client.stub().Teach(client.NewContext().get(), request, &taught);
    EXPECT_EQ(both.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  }
}

TEST_F(ObjmemServerTest, DeleteAndForgetAreDurableAndVisible) {
  StartServer();
  MemoryClient client = Client();
  const int64_t a = *client.Teach("cup", SampleCloud("cup", 0));
  ASSERT_TRUE(client.Teach("cup", SampleCloud("cup", 1)).ok());
  ASSERT_TRUE(client.Teach("plate", SampleCloud("plate", 0)).ok());
  ASSERT_TRUE(client.DeleteInstance(a).ok());
  EXPECT_EQ(client.DeleteInstance(a).code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(client.GetInstance(a).status().code(), absl::StatusCode::kNotFound);
  absl::StatusOr<int64_t> forgotten = client.ForgetCategory("cup");
  ASSERT_TRUE(forgotten.ok());
  EXPECT_EQ(*forgotten, 1);
  EXPECT_EQ(client.ForgetCategory("cup").status().code(),
            absl::StatusCode::kNotFound);
  EXPECT_EQ(StoredCount(), 1u);
  EXPECT_EQ(client.Recognize(SampleCloud("cup", 0))->label(), "plate");
}

TEST_F(ObjmemServerTest, ListInstancesPagesAndFilters) {
  StartServer();
  MemoryClient alpha = Client("alpha");
  MemoryClient beta = Client("beta");
  for (int i = 0; i < 2; ++i) {
    ASSERT_TRUE(alpha.Teach("cup", SampleCloud("cup", i)).ok());
    ASSERT_TRUE(beta.Teach("fork", SampleCloud("fork", i)).ok());
    ASSERT_TRUE(beta.Teach("plate", SampleCloud("plate", i)).ok());
  }
  v1::ListInstancesRequest request;
  request.set_page_size(4);
  absl::StatusOr<v1::ListInstancesResponse> first =
      alpha.ListInstances(request);
  ASSERT_TRUE(first.ok()) << first.status();
  EXPECT_EQ(first->instances_size(), 4);
  ASSERT_FALSE(first->next_page_token().empty());
  request.set_page_token(first->next_page_token());
  absl::StatusOr<v1::ListInstancesResponse> second =
      alpha.ListInstances(request);
  ASSERT_TRUE(second.ok());
  EXPECT_EQ(second->instances_size(), 2);
  EXPECT_TRUE(second->next_page_token().empty());
  EXPECT_GT(second->instances(0).instance_id(),
            first->instances(3).instance_id());

  v1::ListInstancesRequest by_robot;
  by_robot.set_robot_id("beta");
  EXPECT_EQ(alpha.ListInstances(by_robot)->instances_size(), 4);
  v1::ListInstancesRequest by_category;
  by_category.set_category("cup");
  absl::StatusOr<v1::ListInstancesResponse> cups =
      alpha.ListInstances(by_category);
  ASSERT_EQ(cups->instances_size(), 2);
  EXPECT_EQ(cups->instances(0).robot_id(), "alpha");
  EXPECT_EQ(cups->instances(0).event(), v1::LEARNING_EVENT_TEACH);

  v1::ListInstancesRequest bad;
  bad.set_page_token("not-a-token");
  EXPECT_EQ(alpha.ListInstances(bad).status().code(),
            absl::StatusCode::kInvalidArgument);
  bad.set_page_token("");
  bad.set_page_size(1001);
  EXPECT_EQ(alpha.ListInstances(bad).status().code(),
            absl::StatusCode::kInvalidArgument);
}

// 8 robots, each on its own channel, teach and recognize at once; every
// acknowledged teach is immediately visible to another robot.
// The TCP connections established to `port` from this host (the clients'
// ends: remote port `port`, state 01, in /proc/net/tcp and tcp6, as gRPC
// may open either kind of socket for 127.0.0.1).
int ConnectionsTo(int port) {
  int count = 0;
  for (const char* path : {"/proc/net/tcp", "/proc/net/tcp6"}) {
    std::ifstream table(path);
    std::string line;
    std::getline(table, line);  // the header
    while (std::getline(table, line)) {
      std::istringstream fields(line);
      std::string slot, local, remote, state;
      fields >> slot >> local >> remote >> state;
      const size_t colon = remote.rfind(':');
      if (colon != std::string::npos && state == "01" &&
          std::stoi(remote.substr(colon + 1), nullptr, 16) == port) {
        ++count;
      }
    }
  }
  return count;
}

// Each robot's clients in a process share one connection, and different
// robots' do not: one robot's burst of clouds never queues on the wire in
// front of another robot's calls (issue 45 §2).
TEST_F(ObjmemServerTest, EachRobotHasAConnectionOfItsOwn) {
  StartServer();
  const int port = server_->port();
  MemoryClient arm = Client("arm-1");
  MemoryClient arm_again = Client("arm-1");
  MemoryClient cam = Client("cam-1");
  for (MemoryClient* client : {&arm, &arm_again, &cam}) {
    ASSERT_TRUE(client->ListCategories().ok());
  }
  EXPECT_EQ(ConnectionsTo(port), 2);
  MemoryClient eye = Client("eye-1");
  ASSERT_TRUE(eye.ListCategories().ok());
  EXPECT_EQ(ConnectionsTo(port), 3);
}

TEST_F(ObjmemServerTest, EightRobotsShareOneMemory) {
  StartServer();
  const std::vector<std::string> categories = {"cup", "fork", "plate",
                                               "cocacola", "pepsi"};
  constexpr int kRobots = 8;
  constexpr int kTeachesEach = 12;
  std::atomic<int> invisible{0}, failures{0};
  std::vector<std::thread> robots;
  for (int r = 0; r < kRobots; ++r) {
    robots.emplace_back([&, r] {
      MemoryClient self = Client(absl::StrCat("robot-", r));
      MemoryClient other = Client(absl::StrCat("robot-", (r + 1) % kRobots));
      for (int i = 0; i < kTeachesEach; ++i) {
        // A distinct view per teach: a sample shifted and jittered.
        PointCloud cloud = SampleCloud(categories[(r + i) % 5], i % 2);
        for (size_t p = 0; p < cloud.xyz.size(); ++p) {
          cloud.xyz[p] += 1e-4f * static_cast<float>((p * 7 + r * 13 + i) % 11);
        }
        const std::string label = absl::StrCat("robot", r, "-", i);
        absl::StatusOr<int64_t> id = self.Teach(label, cloud);
        if (!id.ok()) {
          if (failures++ == 0) ADD_FAILURE() << label << ": " << id.status();
          continue;
        }
        // Jittered copies of one sample can share a descriptor, so the new
        // instance must be among the nearest at distance 0, not necessarily
        // first.
        absl::StatusOr<v1::RecognizeResponse> seen =
            other.Recognize(cloud, 100);
        bool visible = false;
        for (const v1::Neighbour& n :
             seen.ok() ? seen->neighbours() : decltype(seen->neighbours()){}) {
          visible = visible || (n.instance_id() == *id && n.distance() == 0.0f);
        }
        if (!visible) ++invisible;
      }
    });
  }
  for (std::thread& t : robots) t.join();
  EXPECT_EQ(failures.load(), 0);
  EXPECT_EQ(invisible.load(), 0);
  EXPECT_EQ(Client().GetMemoryInfo()->instance_count(), kRobots * kTeachesEach);
  EXPECT_EQ(StoredCount(), static_cast<size_t>(kRobots * kTeachesEach));
}

TEST_F(ObjmemServerTest, RecognizeStreamAnswersInOrderAndSurvivesBadRequests) {
  StartServer();
  MemoryClient client = Client();
  ASSERT_TRUE(client.Teach("cup", SampleCloud("cup", 0)).ok());
  std::unique_ptr<grpc::ClientContext> context = client.NewContext();
  auto stream = client.stub().RecognizeStream(context.get());
  v1::RecognizeRequest good;
  *good.mutable_cloud() = CloudToProto(SampleCloud("cup", 1));
  v1::RecognizeRequest bad;  // empty cloud
  ASSERT_TRUE(stream->Write(good));
  ASSERT_TRUE(stream->Write(bad));
  ASSERT_TRUE(stream->Write(good));
  stream->WritesDone();
  std::vector<v1::RecognizeStreamResponse> responses;
  for (v1::RecognizeStreamResponse r; stream->Read(&r);) responses.push_back(r);
  EXPECT_TRUE(stream->Finish().ok());
  ASSERT_EQ(responses.size(), 3u);
  for (uint64_t i = 0; i < 3; ++i) EXPECT_EQ(responses[i].sequence(), i);
  EXPECT_EQ(responses[0].code(), 0);
  EXPECT_EQ(responses[0].result().label(), "cup");
  EXPECT_EQ(responses[1].code(),
            static_cast<int>(grpc::StatusCode::INVALID_ARGUMENT));
  EXPECT_NE(responses[1].message().find("at least 10"), std::string::npos);
  EXPECT_EQ(responses[2].result().label(), "cup");
}

// Every bad input gets a precise error and changes nothing.
TEST_F(ObjmemServerTest, BadInputIsRejectedAndChangesNothing) {
  server::ServerOptions options;
  options.limits.max_points = 1000;
  StartServer(options);
  MemoryClient client = Client();
  ASSERT_TRUE(client.Teach("cup", SampleCloud("cup", 0)).ok());
  const size_t before = StoredCount();
  PointCloud good = SampleCloud("fork", 0);  // under 1000 points
  ASSERT_LT(good.size(), 1000u);

  struct Case {
    std::string name;
    absl::Status status;
    absl::StatusCode code;
    std::string needle;
  };
  std::vector<Case> cases;
  const auto teach = [&](const std::string& label, const PointCloud& cloud) {
    return client.Teach(label, cloud).status();
  };
  cases.push_back({"empty cloud", teach("fork", PointCloud{}),
                   absl::StatusCode::kInvalidArgument, "at least 10"});
  PointCloud ragged = good;
  ragged.xyz.pop_back();
  ragged.rgb.clear();
  cases.push_back({"xyz not triples", teach("fork", ragged),
                   absl::StatusCode::kInvalidArgument, "3 per point"});
  PointCloud short_rgb = good;
  short_rgb.rgb.pop_back();
  cases.push_back({"rgb length", teach("fork", short_rgb),
                   absl::StatusCode::kInvalidArgument, "cloud.rgb"});
  PointCloud nan = good;
  for (size_t i = 0; i + 9 < nan.size(); ++i) nan.xyz[3 * i] = std::nanf("");
  cases.push_back({"NaN beyond policy", teach("fork", nan),
                   absl::StatusCode::kInvalidArgument, "finite points"});
  PointCloud huge = SampleCloud("cup", 0);
  while (huge.size() <= 1000) {
    huge.xyz.insert(huge.xyz.end(), huge.xyz.begin(), huge.xyz.end());
    huge.rgb.insert(huge.rgb.end(), huge.rgb.begin(), huge.rgb.end());
  }
  cases.push_back({"too many points", teach("fork", huge),
                   absl::StatusCode::kResourceExhausted, "at most 1000"});
  cases.push_back({"empty label", teach("", good),
                   absl::StatusCode::kInvalidArgument, "label is empty"});
  cases.push_back({"oversized label", teach(std::string(129, 'x'), good),
                   absl::StatusCode::kInvalidArgument, "129 bytes"});
  cases.push_back({"non-UTF-8 label", teach("fo\xffrk", good),
                   absl::StatusCode::kInvalidArgument, "UTF-8"});
  cases.push_back({"unknown instance", client.GetInstance(424242).status(),
                   absl::StatusCode::kNotFound, "424242"});
  cases.push_back({"delete unknown instance", client.DeleteInstance(424242),
                   absl::StatusCode::kNotFound, "424242"});
  cases.push_back({"unknown category", client.ForgetCategory("teapot").status(),
                   absl::StatusCode::kNotFound, "teapot"});
  cases.push_back({"unknown recognition id",
                   client.CorrectById("fork", "0123456789abcdef").status(),
                   absl::StatusCode::kNotFound, "unknown or expired"});
  cases.push_back({"top_k 0", client.Recognize(good, 0).status(),
                   absl::StatusCode::kInvalidArgument, "top_k is 0"});
  cases.push_back({"top_k 101", client.Recognize(good, 101).status(),
                   absl::StatusCode::kInvalidArgument, "top_k is 101"});
  {
    v1::CorrectRequest neither;
    neither.set_label("fork");
    v1::CorrectResponse response;
    const grpc::Status status =
        client.stub().Correct(client.NewContext().get(), neither, &response);
    cases.push_back({"correct without view", FromGrpcStatus(status),
                     absl::StatusCode::kInvalidArgument,
                     "none of recognition_id, cloud and track"});
  }
  {
    MemoryClient anonymous = Client("");
    cases.push_back({"missing robot id", anonymous.Teach("fork", good).status(),
                     absl::StatusCode::kInvalidArgument, "x-robot-id"});
    MemoryClient spaced = Client("robot one");
    cases.push_back({"malformed robot id", spaced.Teach("fork", good).status(),
                     absl::StatusCode::kInvalidArgument, "x-robot-id"});
  }
  for (const Case& c : cases) {
    EXPECT_EQ(c.status.code(), c.code) << c.name << ": " << c.status;
    EXPECT_NE(c.status.message().find(c.needle), std::string::npos)
        << c.name << ": " << c.status;
  }

  // Garbage bytes on the wire: the server answers with an error and lives.
  grpc::GenericStub generic(client.channel());
  for (const char* method : {"/objmem.v1.PerceptualMemory/Teach",
                             "/objmem.v1.PerceptualMemory/Recognize"}) {
    const std::string garbage = "\xff\xff\xff\xff\x0f garbage \x01\x02\x03";
    grpc::Slice slice(garbage);
    grpc::ByteBuffer request(&slice, 1), response;
    std::unique_ptr<grpc::ClientContext> context = client.NewContext();
    std::mutex mutex;
    std::condition_variable done;
    bool finished = false;
    grpc::Status status;
    generic.UnaryCall(context.get(), method, grpc::StubOptions(), &request,
                      &response, [&](grpc::Status s) {
                        std::lock_guard lock(mutex);
                        status = s;
                        finished = true;
                        done.notify_one();
                      });
    std::unique_lock lock(mutex);
    done.wait(lock, [&] { return finished; });
    EXPECT_FALSE(status.ok()) << method;
  }

  EXPECT_EQ(StoredCount(), before);
  EXPECT_EQ(client.GetMemoryInfo()->instance_count(),
            static_cast<int64_t>(before));
  EXPECT_TRUE(client.Teach("fork", good).ok());  // still serving
}

TEST_F(ObjmemServerTest, ConfigurationMismatchIsRefusedUnlessRedescribed) {
  server::ServerOptions hsv;
  hsv.recognition = RecognitionOptions{};
  hsv.recognition->color.space = ColorSpace::kHsv;
  hsv.recognition->color_weight = 0.5f;
  StartServer(hsv);
  ASSERT_TRUE(Client().Teach("cup", SampleCloud("cup", 0)).ok());
  ASSERT_TRUE(Client().Teach("fork", SampleCloud("fork", 0)).ok());
  server_->Shutdown(std::chrono::seconds(5));
  server_.reset();

  server::ServerOptions other = hsv;
  other.recognition->shape.good.bins = 5;
  absl::StatusOr<std::unique_ptr<server::ObjmemServer>> refused =
      TryStart(other);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(refused.status().message().find("set redescribe"),
            std::string::npos);
  EXPECT_NE(refused.status().message().find("bins=15"), std::string::npos);

  // No configuration given: the stored one is used.
  server::ServerOptions stored;
  StartServer(stored);
  EXPECT_EQ(server_->recognition().color.space, ColorSpace::kHsv);
  server_.reset();

  other.redescribe = true;
  StartServer(other);
  MemoryClient client = Client();
  absl::StatusOr<v1::GetMemoryInfoResponse> info = client.GetMemoryInfo();
  EXPECT_EQ(info->config().bins(), 5);
  EXPECT_EQ(info->instance_count(), 2);
  absl::StatusOr<v1::RecognizeResponse> seen =
      client.Recognize(SampleCloud("fork", 0));
  ASSERT_TRUE(seen.ok()) << seen.status();
  EXPECT_EQ(seen->label(), "fork");
  EXPECT_EQ(seen->distance(), 0.0f);  // re-described from the stored cloud
  EXPECT_EQ(client.GetInstance(seen->neighbours(0).instance_id())->shape_size(),
            75);
}

// Each stored instance ids[i] holds what describing views[i] afresh under
// the service defaults gives, and views[i] is recognized as "c<i>" at
// distance 0: what a --redescribe must leave.
void ExpectDescribedAfresh(MemoryClient& client,
                           const std::vector<PointCloud>& views,
                           const std::vector<int64_t>& ids) {
  for (size_t i = 0; i < views.size(); ++i) {
    absl::StatusOr<ObjectView> afresh =
        DescribeObjectView(views[i], ServiceDefaultRecognitionOptions());
    ASSERT_TRUE(afresh.ok());
    absl::StatusOr<v1::Instance> stored = client.GetInstance(ids[i]);
    ASSERT_TRUE(stored.ok()) << stored.status();
    EXPECT_EQ(
        std::vector<float>(stored->shape().begin(), stored->shape().end()),
        afresh->shape);
    EXPECT_EQ(
        std::vector<float>(stored->color().begin(), stored->color().end()),
        afresh->color);
    absl::StatusOr<v1::RecognizeResponse> seen = client.Recognize(views[i]);
    ASSERT_TRUE(seen.ok());
    EXPECT_EQ(seen->label(), absl::StrCat("c", i));
    EXPECT_EQ(seen->distance(), 0.0f);
  }
}

// Issue 14 §3: a memory built before the colour models (its stored
// configuration has no color_model: the paper's per_point) is refused by a
// server configured with the histogram default, and --redescribe converts it
// from the stored clouds to exactly what teaching the views afresh stores.
TEST_F(ObjmemServerTest, APerPointMemoryIsRedescribedToTheDefault) {
  server::ServerOptions paper;
  paper.recognition = ServiceDefaultRecognitionOptions();
  paper.recognition->color.model = ColorModel::kPerPoint;
  StartServer(paper);
  const std::vector<PointCloud> views = {
      SampleCloud("cup", 0), SampleCloud("fork", 0), SampleCloud("plate", 0)};
  std::vector<int64_t> ids;
  for (size_t i = 0; i < views.size(); ++i) {
    absl::StatusOr<int64_t> taught =
        Client().Teach(absl::StrCat("c", i), views[i]);
    ASSERT_TRUE(taught.ok()) << taught.status();
    ids.push_back(*taught);
  }
  EXPECT_EQ(Client().GetInstance(ids[0])->color_size(), 3);
  server_->Shutdown(std::chrono::seconds(5));
  server_.reset();
  {
    absl::StatusOr<std::unique_ptr<storage::SqliteMemoryStore>> store =
        storage::SqliteMemoryStore::Open(dir_.path() + "/data");
    ASSERT_TRUE(store.ok());
    ASSERT_TRUE((*store)
                    ->SetConfiguration(
                        "descriptor=good bins=15 sign_mode=per_axis "
                        "sign_threshold=0.0015 padding=0.02 color_space=hsv "
                        "color_weight=0.9 distance=manhattan")
                    .ok());
  }
  // Started with no configuration, it serves as it was built.
  StartServer({});
  EXPECT_EQ(server_->recognition().color.model, ColorModel::kPerPoint);
  server_.reset();

  ASSERT_NO_FATAL_FAILURE(RedescribeToTheDefaults("color_model=per_point"));
  MemoryClient client = Client();
  EXPECT_EQ(client.GetMemoryInfo()->config().color_model(), "histogram");
  ASSERT_NO_FATAL_FAILURE(ExpectDescribedAfresh(client, views, ids));
  EXPECT_EQ(client.GetInstance(ids[0])->color_size(), 512);
  // And a teach after the conversion stores the same as the re-description.
  absl::StatusOr<int64_t> again = client.Teach("c0", views[0]);
  ASSERT_TRUE(again.ok());
  absl::StatusOr<v1::Instance> taught = client.GetInstance(*again);
  absl::StatusOr<v1::Instance> converted = client.GetInstance(ids[0]);
  EXPECT_EQ(
      std::vector<float>(taught->color().begin(), taught->color().end()),
      std::vector<float>(converted->color().begin(), converted->color().end()));
}

// Issue 24 §1: a memory built with the plain joint histogram serves as
// built when the server is started without a configuration, is refused
// under the default (the centred histogram) without --redescribe, and with
// it holds what teaching the views afresh stores.
TEST_F(ObjmemServerTest, AUniformHistogramMemoryServesAsBuiltUntilRedescribed) {
  server::ServerOptions uniform;
  uniform.recognition = ServiceDefaultRecognitionOptions();
  uniform.recognition->color.model = ColorModel::kUniformHistogram;
  StartServer(uniform);
  const std::vector<PointCloud> views = {SampleCloud("cup", 0),
                                         SampleCloud("fork", 0)};
  std::vector<int64_t> ids;
  for (size_t i = 0; i < views.size(); ++i) {
    absl::StatusOr<int64_t> taught =
        Client().Teach(absl::StrCat("c", i), views[i]);
    ASSERT_TRUE(taught.ok()) << taught.status();
    ids.push_back(*taught);
  }
  const v1::Instance uniform_cup = *Client().GetInstance(ids[0]);
  const std::vector<float> uniform_colour(uniform_cup.color().begin(),
                                          uniform_cup.color().end());
  server_.reset();

  StartServer({});
  EXPECT_EQ(server_->recognition().color.model, ColorModel::kUniformHistogram);
  absl::StatusOr<v1::RecognizeResponse> seen = Client().Recognize(views[1]);
  ASSERT_TRUE(seen.ok()) << seen.status();
  EXPECT_EQ(seen->label(), "c1");
  EXPECT_EQ(seen->distance(), 0.0f);
  EXPECT_EQ(Client().GetMemoryInfo()->config().color_model(),
            "uniform_histogram");
  server_.reset();

  ASSERT_NO_FATAL_FAILURE(
      RedescribeToTheDefaults("color_model=uniform_histogram"));
  MemoryClient client = Client();
  ASSERT_NO_FATAL_FAILURE(ExpectDescribedAfresh(client, views, ids));
  // The cup's histogram moved: its darkest points went to the black cell.
  const v1::Instance centred_cup = *client.GetInstance(ids[0]);
  EXPECT_NE(std::vector<float>(centred_cup.color().begin(),
                               centred_cup.color().end()),
            uniform_colour);
}

// The health service says NOT_SERVING while a large memory loads, and
// PerceptualMemory calls are UNAVAILABLE until then.
TEST_F(ObjmemServerTest, HealthGoesFromNotServingToServing) {
  {
    // 20,000 stored instances with small clouds, written straight to storage.
    absl::StatusOr<std::unique_ptr<storage::SqliteMemoryStore>> store =
        storage::SqliteMemoryStore::Open(dir_.path() + "/data");
    ASSERT_TRUE(store.ok());
    ASSERT_TRUE(
        (*store)->SetConfiguration(DescribeRecognitionOptions({})).ok());
    std::vector<Instance> instances(20000);
    PointCloud cloud = SampleCloud("fork", 0);
    std::vector<storage::Insertion> insertions;
    for (size_t i = 0; i < instances.size(); ++i) {
      instances[i].label = absl::StrCat("c", i % 20);
      instances[i].view.shape.assign(675, 1.0f / 675);
      instances[i].view.shape[i % 675] += 0.5f;
      insertions.push_back({&instances[i], &cloud});
    }
    ASSERT_TRUE((*store)->CommitInserts(insertions).ok());
  }
  StartServer({}, /*wait=*/false);
  MemoryClient client = Client();
  auto health = grpc::health::v1::Health::NewStub(client.channel());
  bool saw_not_serving = false, saw_serving = false, saw_unavailable = false;
  // Until it serves, however long the load takes (seconds under ASan).
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!saw_serving && std::chrono::steady_clock::now() < deadline) {
    grpc::ClientContext context;
    grpc::health::v1::HealthCheckRequest request;
    request.set_service("objmem.v1.PerceptualMemory");
    grpc::health::v1::HealthCheckResponse response;
    if (!health->Check(&context, request, &response).ok()) continue;
    if (response.status() ==
        grpc::health::v1::HealthCheckResponse::NOT_SERVING) {
      saw_not_serving = true;
      saw_unavailable =
          saw_unavailable || client.ListCategories().status().code() ==
                                 absl::StatusCode::kUnavailable;
    }
    saw_serving =
        response.status() == grpc::health::v1::HealthCheckResponse::SERVING;
  }
  EXPECT_TRUE(saw_not_serving);
  EXPECT_TRUE(saw_unavailable);
  EXPECT_TRUE(saw_serving);
  ASSERT_TRUE(server_->WaitUntilLoaded().ok());
  EXPECT_EQ(client.GetMemoryInfo()->instance_count(), 20000);
  // New ids continue after the stored ones.
  EXPECT_EQ(*client.Teach("cup", SampleCloud("cup", 0)), 20001);
}

TEST_F(ObjmemServerTest, ABusyPortIsRefused) {
  StartServer();
  TempDir other;
  server::ServerOptions second;
  second.listen = absl::StrCat("127.0.0.1:", server_->port());
  second.storage.data_dir = other.path() + "/data";
  absl::StatusOr<std::unique_ptr<server::ObjmemServer>> started =
      server::ObjmemServer::Start(second);
  ASSERT_FALSE(started.ok());
  EXPECT_EQ(started.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_NE(started.status().message().find("cannot listen"),
            std::string::npos);
}

TEST_F(ObjmemServerTest, CorruptDatabaseIsAClearStartupError) {
  std::filesystem::create_directories(dir_.path() + "/data");
  std::ofstream(dir_.path() + "/data/objmem.db") << std::string(8192, 'x');
  absl::StatusOr<std::unique_ptr<server::ObjmemServer>> started = TryStart({});
  ASSERT_FALSE(started.ok());
  EXPECT_EQ(started.status().code(), absl::StatusCode::kFailedPrecondition)
      << started.status();
}

// Abseil, as Debian builds it, checks the lock order of every absl::Mutex
// (gRPC's locks) until the server's start turns the check off: two locks
// taken in both orders abort a process before, and pass after. Each half
// runs in a child of its own, so this process keeps its own setting.
TEST(TuneProcessForServingTest, TurnsOffAbseilsLockOrderCheck) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const auto both_orders = [] {
    absl::Mutex first, second;
    {
      absl::MutexLock a(&first);
      absl::MutexLock b(&second);
    }
    {
      absl::MutexLock b(&second);
      absl::MutexLock a(&first);
    }
  };
  EXPECT_DEATH(both_orders(), "potential deadlock");
  EXPECT_EXIT(
      {
        server::TuneProcessForServing();
        both_orders();
        std::exit(0);
      },
      ::testing::ExitedWithCode(0), "");
}

}  // namespace
}  // namespace objmem
