// JsonApi and json_mapping without objmem's server: every route against a
// stand-in service (a gRPC service that records the message it got and
// answers a fixed one), so each route's mapping is checked both ways: query,
// path and body -> the request message; the response message -> JSON. And
// the caller's metadata, the service's status codes, the bodies' errors.
#include "http/json_api.h"

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <mutex>
#include <nlohmann/json.hpp>

#include "http/json_mapping.h"

namespace objmem::http {
namespace {

using nlohmann::json;

class StandInService final : public v1::PerceptualMemory::Service {
 public:
  // The last call: its request as text, its metadata.
  std::string last;
  std::string authorization, robot;
  grpc::Status answer = grpc::Status::OK;

  grpc::Status GetMemoryInfo(grpc::ServerContext* c,
                             const v1::GetMemoryInfoRequest* r,
                             v1::GetMemoryInfoResponse* out) override {
    Record(c, "GetMemoryInfo", *r);
    out->set_instance_count(12);
    out->set_category_count(3);
    out->set_max_points(100000);
    out->set_replica_id("abc");
    out->mutable_config()->set_shape_descriptor("good");
    out->mutable_config()->set_bins(15);
    return answer;
  }
  grpc::Status ListCategories(grpc::ServerContext* c,
                              const v1::ListCategoriesRequest* r,
                              v1::ListCategoriesResponse* out) override {
    Record(c, "ListCategories", *r);
    v1::Category* mug = out->add_categories();
    mug->set_name("mug");
    mug->set_instance_count(4);
    mug->add_robot_ids("arm-1");
    mug->add_robot_ids("arm-2");
    return answer;
  }
  grpc::Status ForgetCategory(grpc::ServerContext* c,
                              const v1::ForgetCategoryRequest* r,
                              v1::ForgetCategoryResponse* out) override {
    Record(c, "ForgetCategory", *r);
    out->set_deleted_count(4);
    out->set_memory_version(9);
    return answer;
  }
  grpc::Status ListInstances(grpc::ServerContext* c,
                             const v1::ListInstancesRequest* r,
                             v1::ListInstancesResponse* out) override {
    Record(c, "ListInstances", *r);
    v1::Instance* one = out->add_instances();
    one->set_instance_id(5);
    one->set_label("mug");
    one->set_robot_id("arm-1");
    one->set_created_unix_micros(1000);
    one->set_event(v1::LEARNING_EVENT_CORRECT);
    one->set_point_count(3);
    out->set_next_page_token("5");
    return answer;
  }
  grpc::Status GetInstance(grpc::ServerContext* c,
                           const v1::GetInstanceRequest* r,
                           v1::Instance* out) override {
    Record(c, "GetInstance", *r);
    out->set_instance_id(r->instance_id());
    out->set_label("cup");
    out->set_event(v1::LEARNING_EVENT_TEACH);
    out->add_shape(0.5f);
    out->add_color(0.25f);
    out->mutable_cloud()->add_xyz(1);
    out->mutable_cloud()->add_xyz(2);
    out->mutable_cloud()->add_xyz(3);
    out->mutable_cloud()->set_rgb(std::string("\x01\x02\x03", 3));
    return answer;
  }
  grpc::Status DeleteInstance(grpc::ServerContext* c,
                              const v1::DeleteInstanceRequest* r,
                              v1::DeleteInstanceResponse* out) override {
    Record(c, "DeleteInstance", *r);
    out->set_memory_version(10);
    return answer;
  }
  grpc::Status Recognize(grpc::ServerContext* c, const v1::RecognizeRequest* r,
                         v1::RecognizeResponse* out) override {
    Record(c, "Recognize", *r);
    out->set_known(true);
    out->set_label("mug");
    out->set_distance(0.25f);
    out->set_recognition_id("abc.01");
    v1::Neighbour* n = out->add_neighbours();
    n->set_instance_id(5);
    n->set_label("mug");
    n->set_distance(0.25f);
    return answer;
  }
  grpc::Status Teach(grpc::ServerContext* c, const v1::TeachRequest* r,
                     v1::TeachResponse* out) override {
    Record(c, "Teach", *r);
    out->set_instance_id(6);
    out->set_memory_version(11);
    return answer;
  }
  grpc::Status Correct(grpc::ServerContext* c, const v1::CorrectRequest* r,
                       v1::CorrectResponse* out) override {
    Record(c, "Correct", *r);
    out->set_instance_id(7);
    out->set_memory_version(12);
    return answer;
  }

 private:
  void Record(grpc::ServerContext* context, const char* rpc,
              const google::protobuf::Message& request) {
    const auto header = [&](const char* name) {
      auto it = context->client_metadata().find(name);
      return it == context->client_metadata().end()
                 ? std::string()
                 : std::string(it->second.data(), it->second.size());
    };
    last = std::string(rpc) + " " + request.ShortDebugString();
    authorization = header("authorization");
    robot = header("x-robot-id");
  }
};

class JsonApiTest : public ::testing::Test {
 protected:
  void SetUp() override {
    grpc::ServerBuilder builder;
    builder.RegisterService(&service_);
    server_ = builder.BuildAndStart();
    api_ = std::make_unique<JsonApi>(
        server_->InProcessChannel(grpc::ChannelArguments()),
        std::chrono::seconds(10), nullptr);
  }
  void TearDown() override { server_->Shutdown(); }

  ApiResponse Call(std::string method, std::string path,
                   std::multimap<std::string, std::string> query = {},
                   std::string body = "", std::string content_type = "") {
    ApiRequest request;
    request.method = std::move(method);
    request.path = std::move(path);
    request.query = std::move(query);
    request.body = std::move(body);
    request.content_type = std::move(content_type);
    request.authorization = "Bearer objmem_t";
    return api_->Handle(request);
  }

  StandInService service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<JsonApi> api_;
};

const char* const kCloud =
    R"({"xyz": [0, 0, 1, 0.5, -0.5, 2], "rgb": [1, 2, 3, 4, 5, 6]})";

TEST_F(JsonApiTest, EveryRouteMapsBothWays) {
  struct Case {
    const char* method;
    const char* path;
    std::multimap<std::string, std::string> query;
    std::string body;
    std::string request;   // the message the service got, as text
    std::string response;  // the JSON answered (a subset checked)
  };
  const std::string cloud =
      "cloud { xyz: 0 xyz: 0 xyz: 1 xyz: 0.5 xyz: -0.5 xyz: 2 "
      "rgb: \"\\001\\002\\003\\004\\005\\006\" }";
  const Case cases[] = {
      {"GET",
       "/v1/info",
       {},
       "",
       "GetMemoryInfo ",
       R"({"instance_count": 12, "category_count": 3, "max_points": 100000,
           "replica_id": "abc", "config": {"shape_descriptor": "good",
           "bins": 15}})"},
      {"GET",
       "/v1/categories",
       {{"min_memory_version", "4"}},
       "",
       "ListCategories min_memory_version: 4",
       R"({"categories": [{"name": "mug", "instance_count": 4,
           "robots": ["arm-1", "arm-2"]}]})"},
      {"DELETE",
       "/v1/categories/mug",
       {},
       "",
       "ForgetCategory name: \"mug\"",
       R"({"deleted_count": 4, "memory_version": 9})"},
      {"GET",
       "/v1/instances",
       {{"category", "mug"},
        {"robot", "arm-1"},
        {"page_size", "2"},
        {"page_token", "3"}},
       "",
       "ListInstances page_size: 2 page_token: \"3\" category: \"mug\" "
       "robot_id: \"arm-1\"",
       R"({"instances": [{"instance_id": 5, "label": "mug",
           "robot_id": "arm-1", "created_unix_micros": 1000,
           "event": "correct", "point_count": 3}], "next_page_token": "5"})"},
      {"GET",
       "/v1/instances/5",
       {},
       "",
       "GetInstance instance_id: 5 include_cloud: true",
       R"({"instance_id": 5, "label": "cup", "event": "teach",
           "shape": [0.5], "color": [0.25],
           "cloud": {"xyz": [1, 2, 3], "rgb": [1, 2, 3]}})"},
      {"DELETE",
       "/v1/instances/5",
       {},
       "",
       "DeleteInstance instance_id: 5",
       R"({"memory_version": 10})"},
      {"POST",
       "/v1/recognize",
       {{"top_k", "3"}},
       kCloud,
       "Recognize " + cloud + " top_k: 3",
       R"({"known": true, "label": "mug", "distance": 0.25,
           "recognition_id": "abc.01", "neighbours": [{"instance_id": 5,
           "label": "mug", "distance": 0.25}]})"},
      {"POST",
       "/v1/teach",
       {{"label", "mug"}},
       kCloud,
       "Teach label: \"mug\" " + cloud,
       R"({"instance_id": 6, "memory_version": 11})"},
      {"POST",
       "/v1/correct",
       {{"label", "cup"}, {"recognition_id", "abc.01"}},
       "",
       "Correct label: \"cup\" recognition_id: \"abc.01\"",
       R"({"instance_id": 7, "memory_version": 12})"},
      {"POST",
       "/v1/correct",
       {{"label", "cup"}},
       kCloud,
       "Correct label: \"cup\" " + cloud,
       R"({"instance_id": 7, "memory_version": 12})"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(std::string(c.method) + " " + c.path);
    service_.last.clear();
    const ApiResponse response =
        Call(c.method, c.path, c.query, c.body, "application/json");
    ASSERT_EQ(response.status, 200) << response.body;
    EXPECT_EQ(service_.last, c.request);
    EXPECT_EQ(service_.authorization, "Bearer objmem_t");
    EXPECT_EQ(service_.robot, "console");  // no X-Robot-Id given
    const json body = json::parse(response.body);
    const json want = json::parse(c.response);
    for (const auto& [key, value] : want.items()) {
      if (value.is_object()) {
        for (const auto& [inner, v] : value.items()) {
          EXPECT_EQ(body[key][inner], v) << key << "." << inner;
        }
      } else {
        EXPECT_EQ(body[key], value) << key;
      }
    }
  }
}

TEST_F(JsonApiTest, TheServicesStatusBecomesTheHttpStatus) {
  const std::pair<grpc::StatusCode, int> cases[] = {
      {grpc::StatusCode::INVALID_ARGUMENT, 400},
      {grpc::StatusCode::PERMISSION_DENIED, 403},
      {grpc::StatusCode::NOT_FOUND, 404},
      {grpc::StatusCode::RESOURCE_EXHAUSTED, 429},
      {grpc::StatusCode::UNIMPLEMENTED, 501},
      {grpc::StatusCode::UNAVAILABLE, 503},
  };
  for (const auto& [code, http] : cases) {
    service_.answer = grpc::Status(code, "the service said no");
    const ApiResponse response = Call("GET", "/v1/info");
    EXPECT_EQ(response.status, http) << code;
    EXPECT_EQ(json::parse(response.body)["error"]["message"],
              "the service said no");
  }
}

TEST_F(JsonApiTest, RoutingAndQueryErrorsNeverReachTheService) {
  const struct {
    const char* method;
    const char* path;
    std::multimap<std::string, std::string> query;
    std::string body;
    int status;
    const char* fragment;
  } cases[] = {
      {"POST", "/v1/info", {}, "", 405, "use GET"},
      {"PUT", "/v1/instances/5", {}, "", 405, "use GET, DELETE"},
      {"GET", "/v1/categories/mug", {}, "", 405, "use DELETE"},
      {"GET", "/v1/nothing", {}, "", 404, "no such resource"},
      {"GET", "/v1/info", {{"x", "1"}}, "", 400, "'x' is unknown"},
      {"GET", "/v1/instances", {{"page_size", "two"}}, "", 400, "page_size"},
      {"GET",
       "/v1/instances",
       {{"page_size", "99999999999"}},
       "",
       400,
       "page_size"},
      {"GET", "/v1/instances/0", {}, "", 400, "positive integer"},
      {"POST", "/v1/teach", {}, kCloud, 400, "label is missing"},
      {"POST",
       "/v1/correct",
       {{"label", "a"}, {"recognition_id", "r"}},
       kCloud,
       400,
       "not both"},
      {"POST",
       "/v1/recognize",
       {},
       R"({"xyz": [0, 0, 0], "rgb": [300, 0, 0]})",
       400,
       "rgb[0]"},
      {"POST", "/v1/recognize", {}, "{", 400, "JSON"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(std::string(c.method) + " " + c.path);
    service_.last.clear();
    const ApiResponse response =
        Call(c.method, c.path, c.query, c.body, "application/json");
    EXPECT_EQ(response.status, c.status) << response.body;
    EXPECT_NE(response.body.find(c.fragment), std::string::npos)
        << response.body;
    EXPECT_EQ(service_.last, "");
    if (c.status == 405) {
      ASSERT_EQ(response.headers.size(), 1u);
      EXPECT_EQ(response.headers[0].first, "Allow");
    }
  }
}

TEST(JsonMappingTest, ACloudRoundTripsThroughJson) {
  absl::StatusOr<v1::PointCloud> cloud =
      CloudFromBody(R"({"xyz": [1.5, -2, 3], "rgb": [255, 0, 7],
                        "frame_id": "camera"})",
                    "application/json");
  ASSERT_TRUE(cloud.ok()) << cloud.status();
  EXPECT_EQ(cloud->xyz_size(), 3);
  EXPECT_EQ(cloud->xyz(0), 1.5f);
  EXPECT_EQ(cloud->rgb(), std::string("\xff\x00\x07", 3));
  EXPECT_EQ(cloud->frame_id(), "camera");
  const json back = CloudToJson(*cloud);
  EXPECT_EQ(back["xyz"], json::parse("[1.5, -2, 3]"));
  EXPECT_EQ(back["rgb"], json::parse("[255, 0, 7]"));
  EXPECT_EQ(back["frame_id"], "camera");
  // The body's own sniffing: JSON without its content type.
  EXPECT_TRUE(CloudFromBody(R"({"xyz": [0, 0, 0]})", "").ok());
}

TEST(JsonMappingTest, BadCloudsNameTheFieldAndLimit) {
  const std::pair<const char*, const char*> cases[] = {
      {R"({"xyz": "no"})", "xyz"},
      {R"({"xyz": [1, "a", 3]})", "xyz[1]"},
      {R"({"xyz": [0, 0, 0], "rgb": [256, 0, 0]})", "rgb[0]"},
      {R"({"xyz": [0, 0, 0], "rgb": [-1, 0, 0]})", "rgb[0]"},
      {R"({"xyz": [0, 0, 0], "colour": 1})", "colour"},
      {R"([1, 2, 3])", "object"},
  };
  for (const auto& [body, fragment] : cases) {
    absl::StatusOr<v1::PointCloud> cloud =
        CloudFromBody(body, "application/json");
    EXPECT_EQ(cloud.status().code(), absl::StatusCode::kInvalidArgument)
        << body;
    EXPECT_NE(cloud.status().message().find(fragment), std::string::npos)
        << body << ": " << cloud.status();
  }
}

}  // namespace
}  // namespace objmem::http
