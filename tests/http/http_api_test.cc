// Issue 12 §1: the JSON API beside gRPC, on a real server over loopback.
#include <gtest/gtest.h>
#include <httplib.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <thread>
#include <tuple>

#include "absl/strings/str_cat.h"
#include "cloud_io/cloud_io.h"
#include "server/objmem_server.h"
#include "storage/storage.h"
#include "tests/server/server_test_support.h"
#include "tests/test_data.h"

namespace objmem {
namespace {

using nlohmann::json;
using testing::ReadTextFile;
using testing::SampleCloud;
using testing::TempDir;

std::string SamplePath(const std::string& category, int index) {
  return absl::StrCat(testing::SampleDataDir(), "/", category, "/", category,
                      "_", index, ".pcd");
}

json CloudJson(const PointCloud& cloud) {
  json rgb = json::array();
  for (uint8_t channel : cloud.rgb) rgb.push_back(channel);
  return {{"xyz", cloud.xyz}, {"rgb", rgb}};
}

// A server with its HTTP front door on loopback.
class HttpApiTest : public ::testing::Test {
 protected:
  void Start(bool auth = false, int max_message_bytes = 1 << 20,
             http::CrossSiteOptions cross_site = {}) {
    server::ServerOptions options;
    options.listen = "127.0.0.1:0";
    options.http_listen = "127.0.0.1:0";
    options.storage.data_dir = dir_.path() + "/data";
    options.limits.max_points = 5000;
    options.limits.max_message_bytes = max_message_bytes;
    options.auth =
        auth ? server::AuthMode::kOn : server::AuthMode::kOnceAnyToken;
    options.http_cross_site = std::move(cross_site);
    absl::StatusOr<std::unique_ptr<server::ObjmemServer>> started =
        server::ObjmemServer::Start(options);
    ASSERT_TRUE(started.ok()) << started.status();
    server_ = *std::move(started);
    ASSERT_TRUE(server_->WaitUntilLoaded().ok());
    // A documented client: it names itself (X-Objmem-Client), as the
    // console does; CrossSiteRequestsAreRefused speaks without it.
    http_ =
        std::make_unique<httplib::Client>("127.0.0.1", server_->http_port());
    http_->set_default_headers({{"X-Objmem-Client", "http-api-test"}});
    // A VGA frame answered as JSON (11.9 MB of numbers) can take longer
    // than httplib's default 5 s to arrive under the sanitizers on two busy
    // cores; a refusal or a dropped connection still shows at once.
    http_->set_read_timeout(std::chrono::seconds(60));
    grpc_ = std::make_unique<client::MemoryClient>(
        absl::StrCat("127.0.0.1:", server_->port()), "grpc-robot");
  }

  // A token of the memory's (created before Start, as the CLI does).
  std::string AddToken(const std::string& robot, const std::string& role) {
    storage::StorageLocation location;
    location.data_dir = dir_.path() + "/data";
    absl::StatusOr<storage::Storage> opened = storage::OpenStorage(location);
    EXPECT_TRUE(opened.ok()) << opened.status();
    absl::StatusOr<storage::NewToken> token =
        opened->tokens->Add(robot, role, 0, {}, storage::LocalOperator());
    EXPECT_TRUE(token.ok()) << token.status();
    return token->secret;
  }

  httplib::Result PostFile(const std::string& path, const std::string& file) {
    return http_->Post(path, ReadTextFile(file), "application/octet-stream");
  }

  static json Body(const httplib::Result& result) {
    EXPECT_TRUE(result);
    if (!result) return json();
    return json::parse(result->body, nullptr, false);
  }

  int64_t InstanceCount() { return grpc_->GetMemoryInfo()->instance_count(); }

  TempDir dir_;
  std::unique_ptr<server::ObjmemServer> server_;
  std::unique_ptr<httplib::Client> http_;
  std::unique_ptr<client::MemoryClient> grpc_;
};

TEST_F(HttpApiTest, TeachRecognizeCorrectListAndForget) {
  Start();
  // Teach over HTTP (a PCD body) and over gRPC; both show up everywhere.
  httplib::Result taught =
      PostFile("/v1/teach?label=cup", SamplePath("cup", 0));
  ASSERT_EQ(taught->status, 200) << taught->body;
  const int64_t cup = Body(taught)["instance_id"];
  EXPECT_EQ(Body(taught)["memory_version"], 1);
  ASSERT_TRUE(grpc_->Teach("fork", SampleCloud("fork", 0)).ok());
  httplib::Headers robot = {{"X-Robot-Id", "arm-3"}};
  ASSERT_EQ(
      http_
          ->Post("/v1/teach?label=fork", robot,
                 CloudJson(SampleCloud("fork", 1)).dump(), "application/json")
          ->status,
      200);

  json categories = Body(http_->Get("/v1/categories"))["categories"];
  ASSERT_EQ(categories.size(), 2u);
  EXPECT_EQ(categories[0]["name"], "cup");
  EXPECT_EQ(categories[0]["instance_count"], 1);
  EXPECT_EQ(categories[0]["robots"], json({"console"}));
  EXPECT_EQ(categories[1]["robots"], json({"arm-3", "grpc-robot"}));

  // The same view as a file and as JSON: the same answer.
  httplib::Result as_file =
      PostFile("/v1/recognize?top_k=3", SamplePath("cup", 1));
  ASSERT_EQ(as_file->status, 200) << as_file->body;
  const json by_file = Body(as_file);
  const json by_json = Body(http_->Post("/v1/recognize?top_k=3",
                                        CloudJson(SampleCloud("cup", 1)).dump(),
                                        "application/json"));
  EXPECT_EQ(by_file["label"], "cup");
  EXPECT_TRUE(by_file["known"]);
  EXPECT_EQ(by_file["distance"], by_json["distance"]);
  EXPECT_EQ(by_file["neighbours"].size(), 3u);
  EXPECT_EQ(by_file["neighbours"][0]["instance_id"], cup);
  EXPECT_EQ(by_file["distance"].get<float>(),
            grpc_->Recognize(SampleCloud("cup", 1))->distance());

  // Correct by recognition id: stored as a correction (checked over gRPC).
  const std::string id = by_file["recognition_id"];
  httplib::Result corrected = http_->Post(
      absl::StrCat("/v1/correct?label=mug&recognition_id=", id), "", "");
  ASSERT_EQ(corrected->status, 200) << corrected->body;
  const int64_t mug = Body(corrected)["instance_id"];
  absl::StatusOr<v1::Instance> stored = grpc_->GetInstance(mug);
  ASSERT_TRUE(stored.ok()) << stored.status();
  EXPECT_EQ(stored->label(), "mug");
  EXPECT_EQ(stored->event(), v1::LEARNING_EVENT_CORRECT);
  // Or with the cloud itself.
  EXPECT_EQ(PostFile("/v1/correct?label=mug", SamplePath("cup", 0))->status,
            200);

  // Instances: paged, filtered, with provenance.
  json page = Body(http_->Get("/v1/instances?page_size=2"));
  ASSERT_EQ(page["instances"].size(), 2u);
  EXPECT_EQ(page["instances"][0]["label"], "cup");
  EXPECT_EQ(page["instances"][0]["event"], "teach");
  EXPECT_EQ(page["instances"][0]["robot_id"], "console");
  EXPECT_EQ(page["instances"][0]["point_count"], 701);
  const std::string next = page["next_page_token"];
  ASSERT_FALSE(next.empty());
  json rest = Body(http_->Get(absl::StrCat("/v1/instances?page_token=", next)));
  EXPECT_EQ(rest["instances"].size(), 3u);
  EXPECT_EQ(rest["next_page_token"], "");
  json mugs = Body(http_->Get("/v1/instances?category=mug"));
  ASSERT_EQ(mugs["instances"].size(), 2u);
  EXPECT_EQ(mugs["instances"][0]["event"], "correct");
  EXPECT_EQ(Body(http_->Get("/v1/instances?robot=arm-3"))["instances"].size(),
            1u);

  // One instance: its stored points and colours, as received.
  json one = Body(http_->Get(absl::StrCat("/v1/instances/", cup)));
  const PointCloud file = *LoadPointCloudFile(SamplePath("cup", 0));
  EXPECT_EQ(one["cloud"]["xyz"].get<std::vector<float>>(), file.xyz);
  EXPECT_EQ(one["cloud"]["rgb"].get<std::vector<uint8_t>>(), file.rgb);
  EXPECT_EQ(one["point_count"], 701);
  EXPECT_EQ(one["shape"].size(), 675u);

  // Delete and forget.
  json deleted = Body(http_->Delete(absl::StrCat("/v1/instances/", cup)));
  EXPECT_GT(deleted["memory_version"], 0);
  EXPECT_EQ(http_->Get(absl::StrCat("/v1/instances/", cup))->status, 404);
  json forgotten = Body(http_->Delete("/v1/categories/mug"));
  EXPECT_EQ(forgotten["deleted_count"], 2);
  EXPECT_EQ(InstanceCount(), 2);

  // The info the console shows.
  auto raw_info = http_->Get("/v1/info");
  ASSERT_TRUE(raw_info);
  // Floats as written (issue 24 §2), not as the doubles they widen to.
  EXPECT_NE(raw_info->body.find("\"color_weight\":0.9,"), std::string::npos)
      << raw_info->body;
  json info = Body(http_->Get("/v1/info"));
  EXPECT_EQ(info["instance_count"], 2);
  EXPECT_EQ(info["config"]["shape_descriptor"], "good");
  EXPECT_EQ(info["config"]["color_model"], "histogram");
  EXPECT_EQ(info["config"]["color_bins"], "8");
  EXPECT_EQ(info["config"]["description"],
            DescribeRecognitionOptions(ServiceDefaultRecognitionOptions()));
  EXPECT_EQ(info["max_points"], 5000);

  // A decoded upload, for the console's 3D view.
  json decoded = Body(PostFile("/v1/decode", SamplePath("pepsi", 0)));
  EXPECT_EQ(decoded["point_count"],
            LoadPointCloudFile(SamplePath("pepsi", 0))->size());
  EXPECT_EQ(InstanceCount(), 2);
}

// Issue 23 §1: what a foreign web page can send is refused, on every path,
// and stores or deletes nothing; a documented client is unaffected.
TEST_F(HttpApiTest, CrossSiteRequestsAreRefusedAndChangeNothing) {
  Start();
  ASSERT_EQ(PostFile("/v1/teach?label=cup", SamplePath("cup", 0))->status, 200);
  const int64_t before = InstanceCount();
  const std::string cup = ReadTextFile(SamplePath("cup", 1));
  const std::string own = absl::StrCat("127.0.0.1:", server_->http_port());
  const std::string rebound =
      absl::StrCat("evil.example:", server_->http_port());
  httplib::Client page("127.0.0.1",
                       server_->http_port());  // no X-Objmem-Client
  struct Case {
    std::string name, method, path, body, content_type;
    httplib::Headers headers;
    int status;
    std::string message;
  };
  const Case cases[] = {
      {"a no-cors fetch of a PCD as text",
       "POST",
       "/v1/teach?label=evil",
       cup,
       "text/plain;charset=UTF-8",
       {},
       403,
       "X-Objmem-Client"},
      {"a form",
       "POST",
       "/v1/teach?label=evil",
       "a=b",
       "application/x-www-form-urlencoded",
       {},
       403,
       "X-Objmem-Client"},
      {"a multipart form",
       "POST",
       "/v1/teach?label=evil",
       "--x\r\nContent-Disposition: form-data; "
       "name=\"f\"\r\n\r\nhi\r\n--x--\r\n",
       "multipart/form-data; boundary=x",
       {},
       403,
       "X-Objmem-Client"},
      {"a bodiless correct",
       "POST",
       "/v1/correct?label=evil&recognition_id=r",
       "",
       "",
       {},
       403,
       "X-Objmem-Client"},
      {"a foreign Origin",
       "POST",
       "/v1/teach?label=evil",
       cup,
       "application/octet-stream",
       {{"Origin", "http://evil.example"}},
       403,
       "header Origin is 'http://evil.example'"},
      {"a foreign Referer",
       "DELETE",
       "/v1/categories/cup",
       "",
       "",
       {{"Referer", "http://evil.example/attack.html"}},
       403,
       "header Referer is 'http://evil.example'"},
      {"a foreign Origin deleting",
       "DELETE",
       "/v1/categories/cup",
       "",
       "",
       {{"Origin", "http://evil.example"}},
       403,
       "header Origin"},
      {"rebinding: the console",
       "GET",
       "/",
       "",
       "",
       {{"Host", rebound}},
       421,
       "header Host is 'evil.example:"},
      {"rebinding: the API",
       "GET",
       "/v1/info",
       "",
       "",
       {{"Host", rebound}},
       421,
       "header Host"},
      {"rebinding: metrics",
       "GET",
       "/metrics",
       "",
       "",
       {{"Host", rebound}},
       421,
       "header Host"},
      {"rebinding: a delete",
       "DELETE",
       "/v1/categories/cup",
       "",
       "",
       {{"Host", rebound}, {"Origin", "http://" + rebound}},
       421,
       "header Host"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    httplib::Request request;
    request.method = c.method;
    request.path = c.path;
    request.body = c.body;
    request.headers = c.headers;
    if (!c.content_type.empty()) {
      request.set_header("Content-Type", c.content_type);
    }
    httplib::Result result = page.send(request);
    ASSERT_TRUE(result);
    EXPECT_EQ(result->status, c.status) << result->body;
    const json body = json::parse(result->body, nullptr, false);
    ASSERT_TRUE(body.contains("error")) << result->body;
    EXPECT_EQ(body["error"]["http"], c.status);
    EXPECT_NE(body["error"]["message"].get<std::string>().find(c.message),
              std::string::npos)
        << result->body;
    EXPECT_FALSE(result->has_header("Access-Control-Allow-Origin"));
  }
  EXPECT_EQ(InstanceCount(), before);
  EXPECT_EQ(grpc_->ListCategories()->categories_size(), 1);

  // What curl and tools send stays fine: a file's type, or the header, or
  // the server's own origin (the console).
  EXPECT_EQ(page.Post("/v1/recognize", cup, "application/octet-stream")->status,
            200);
  EXPECT_EQ(page.Post("/v1/recognize", {{"X-Objmem-Client", "curl"}}, cup,
                      "application/x-www-form-urlencoded")
                ->status,
            200);
  EXPECT_EQ(page.Post("/v1/teach?label=cup",
                      {{"Origin", "http://" + own}, {"X-Objmem-Client", "c"}},
                      cup, "text/plain")
                ->status,
            200);
  EXPECT_EQ(
      page.Get("/v1/info",
               {{"Host", "localhost:" + std::to_string(server_->http_port())}})
          ->status,
      200);
  // No CORS is granted: a preflight gets no Access-Control-Allow-Origin.
  httplib::Result preflight =
      page.Options("/v1/teach", {{"Origin", "http://evil.example"},
                                 {"Access-Control-Request-Method", "POST"}});
  ASSERT_TRUE(preflight);
  EXPECT_FALSE(preflight->has_header("Access-Control-Allow-Origin"));
}

TEST_F(HttpApiTest, CorsOnlyForTheGrantedOrigin) {
  http::CrossSiteOptions cors;
  cors.cors_origin = "http://dashboard.example:3000";
  Start(false, 1 << 20, cors);
  httplib::Client page("127.0.0.1", server_->http_port());
  httplib::Result preflight = page.Options(
      "/v1/teach", {{"Origin", "http://dashboard.example:3000"},
                    {"Access-Control-Request-Method", "POST"},
                    {"Access-Control-Request-Headers", "x-objmem-client"}});
  ASSERT_TRUE(preflight);
  EXPECT_EQ(preflight->status, 204);
  EXPECT_EQ(preflight->get_header_value("Access-Control-Allow-Origin"),
            "http://dashboard.example:3000");
  EXPECT_NE(preflight->get_header_value("Access-Control-Allow-Headers")
                .find("X-Objmem-Client"),
            std::string::npos);
  httplib::Result taught =
      page.Post("/v1/teach?label=cup",
                {{"Origin", "http://dashboard.example:3000"},
                 {"X-Objmem-Client", "dashboard"}},
                ReadTextFile(SamplePath("cup", 0)), "application/octet-stream");
  ASSERT_TRUE(taught);
  EXPECT_EQ(taught->status, 200) << taught->body;
  EXPECT_EQ(taught->get_header_value("Access-Control-Allow-Origin"),
            "http://dashboard.example:3000");
  httplib::Result other =
      page.Options("/v1/teach", {{"Origin", "http://evil.example"},
                                 {"Access-Control-Request-Method", "POST"}});
  ASSERT_TRUE(other);
  EXPECT_FALSE(other->has_header("Access-Control-Allow-Origin"));
}

// POST /v1/recognize-scene: the real frame as its .pcd file (organized,
// binary_compressed), the options as query parameters; a JSON frame with
// null for the pixels with no point; and the refusals, each named.
// Issue 43 §4: a page that draws the frame asks for it with the answer, in
// one binary body (FrameBody), instead of decoding it as JSON numbers.
TEST_F(HttpApiTest, ASceneAnswersWithItsFrameInBinaryWhenAsked) {
  OBJMEM_REQUIRE_REAL_SCENE(scene);
  Start(false, 32 << 20);
  ASSERT_EQ(PostFile("/v1/teach?label=cup", SamplePath("cup", 0))->status, 200);
  const std::string file = ReadTextFile(*scene);
  const json decoded = Body(PostFile("/v1/decode", *scene));
  const httplib::Headers binary = {{"Accept", "application/x-objmem-frame"}};
  for (const char* path : {"/v1/recognize-scene?top_k=2", "/v1/decode",
                           "/v1/track?session=binary&stamp=1"}) {
    SCOPED_TRACE(path);
    httplib::Result result =
        http_->Post(path, binary, file, "application/octet-stream");
    ASSERT_TRUE(result);
    ASSERT_EQ(result->status, 200) << result->body.substr(0, 300);
    EXPECT_EQ(result->get_header_value("Content-Type"),
              "application/x-objmem-frame");
    const std::string& body = result->body;
    ASSERT_GE(body.size(), 24u);
    EXPECT_EQ(body.substr(0, 4), "OMF1");
    uint32_t header[5];
    std::memcpy(header, body.data() + 4, sizeof(header));
    const auto [points, width, height, rgb_bytes, json_bytes] =
        std::tuple{header[0], header[1], header[2], header[3], header[4]};
    EXPECT_EQ(points, decoded["point_count"].get<uint32_t>());
    if (std::string(path) != "/v1/decode") {
      EXPECT_EQ(width, 640u);
      EXPECT_EQ(height, 480u);
    }
    EXPECT_EQ(rgb_bytes, 3 * points);
    ASSERT_EQ(body.size(), 24 + 12 * size_t{points} + rgb_bytes + json_bytes);
    // The points are the file's, bit for bit (NaN where the camera saw
    // nothing, null in the JSON).
    for (size_t i : {size_t{0}, size_t{points} / 2, size_t{points} - 1}) {
      for (size_t k = 0; k < 3; ++k) {
        float value;
        std::memcpy(&value, body.data() + 24 + 4 * (3 * i + k), 4);
        const json& expected = decoded["xyz"][3 * i + k];
        if (expected.is_null()) {
          EXPECT_TRUE(std::isnan(value));
        } else {
          EXPECT_EQ(value, expected.get<float>());
        }
        EXPECT_EQ(
            static_cast<uint8_t>(body[24 + 12 * size_t{points} + 3 * i + k]),
            decoded["rgb"][3 * i + k].get<int>());
      }
    }
    const json answer = json::parse(body.substr(body.size() - json_bytes));
    if (std::string(path) == "/v1/decode") {
      EXPECT_EQ(answer["point_count"], decoded["point_count"]);
    } else {
      ASSERT_EQ(answer["objects"].size(), 1u) << answer.dump().substr(0, 300);
      EXPECT_EQ(answer["objects"][0]["label"], "cup");
    }
  }
  // An error is JSON still.
  httplib::Result refused = http_->Post("/v1/recognize-scene?top_k=0", binary,
                                        file, "application/octet-stream");
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 400);
  EXPECT_NE(refused->body.find("top_k"), std::string::npos) << refused->body;
}

TEST_F(HttpApiTest, RecognizeSceneFromAFileAndFromJson) {
  OBJMEM_REQUIRE_REAL_SCENE(scene);
  Start(false, 32 << 20);
  ASSERT_EQ(PostFile("/v1/teach?label=cup", SamplePath("cup", 0))->status, 200);
  const json answer =
      Body(PostFile("/v1/recognize-scene?top_k=2&include_points=true", *scene));
  ASSERT_TRUE(answer.contains("objects")) << answer.dump().substr(0, 400);
  ASSERT_FALSE(answer["plane"].is_null()) << answer["reason"];
  EXPECT_EQ(answer["plane"]["coefficients"].size(), 4u);
  // The table's spread by range: 10 cm bands to the farthest of its
  // voxels (some 1.2 m), each under a millimetre for the stereo camera.
  EXPECT_EQ(answer["plane"]["noise"]["band"], 0.1);
  ASSERT_GE(answer["plane"]["noise"]["spread"].size(), 8u);
  for (const json& spread : answer["plane"]["noise"]["spread"]) {
    EXPECT_GT(spread.get<double>(), 0.0001);
    EXPECT_LT(spread.get<double>(), 0.001);
  }
  ASSERT_EQ(answer["objects"].size(), 1u);
  const json& mug = answer["objects"][0];
  EXPECT_EQ(mug["label"], "cup");  // the only category taught
  EXPECT_EQ(mug["neighbours"].size(), 1u);
  EXPECT_EQ(mug["point_indices"].size(), mug["point_count"].get<size_t>());
  EXPECT_EQ(mug["box"]["orientation"].size(), 4u);
  EXPECT_FALSE(mug["recognition_id"].get<std::string>().empty());
  // With split_touching (a switch in the query), the memory judges the
  // mug's parts: whatever stands, together it is the mug's points.
  const json cut = Body(PostFile(
      "/v1/recognize-scene?split_touching=true&include_points=true", *scene));
  ASSERT_TRUE(cut.contains("objects")) << cut.dump().substr(0, 400);
  ASSERT_GE(cut["objects"].size(), 1u);
  size_t cut_points = 0;
  for (const json& object : cut["objects"]) {
    cut_points += object["point_count"].get<size_t>();
  }
  EXPECT_EQ(cut_points, mug["point_count"].get<size_t>());
  // Correct by the scene object's id over HTTP.
  const json corrected =
      Body(http_->Post("/v1/correct?label=mug&recognition_id=" +
                           mug["recognition_id"].get<std::string>(),
                       "", ""));
  ASSERT_TRUE(corrected.contains("instance_id")) << corrected.dump();
  EXPECT_EQ(grpc_->GetInstance(corrected["instance_id"])->point_count(),
            mug["point_count"].get<int64_t>());

  // A JSON frame: a 100 × 100 table with a box, organized, NaN as null.
  json xyz = json::array();
  json rgb = json::array();
  for (int v = 0; v < 100; ++v) {
    for (int u = 0; u < 100; ++u) {
      const bool hole = (u * 7 + v * 3) % 13 == 0;
      const bool box = u >= 40 && u < 60 && v >= 40 && v < 60;
      for (double value :
           {-0.3 + 0.006 * u, box ? 0.33 : 0.4, 0.7 + 0.006 * v}) {
        if (hole) {
          xyz.push_back(nullptr);
        } else {
          xyz.push_back(value);
        }
      }
      for (int c = 0; c < 3; ++c) rgb.push_back(box ? 200 : 90);
    }
  }
  json frame = {{"xyz", xyz},
                {"rgb", rgb},
                {"width", 100},
                {"height", 100},
                {"options", {{"min_plane_points", 1000}}}};
  json found = Body(
      http_->Post("/v1/recognize-scene", frame.dump(), "application/json"));
  ASSERT_TRUE(found.contains("objects")) << found.dump().substr(0, 400);
  EXPECT_FALSE(found["plane"].is_null()) << found["reason"];
  EXPECT_EQ(found["objects"].size(), 1u) << found["reason"];

  const int64_t before = InstanceCount();
  struct Case {
    std::string name, path, body, content_type;
    int status;
    std::string message;
  };
  json mismatched = frame;
  mismatched["width"] = 99;
  json bad_option = frame;
  bad_option["options"] = {{"cluster_tolerance", -1}};
  json unknown_option = frame;
  unknown_option["options"] = {{"tolerance", 1}};
  const Case cases[] = {
      {"width × height", "/v1/recognize-scene", mismatched.dump(),
       "application/json", 400, "width × height is 99 × 100"},
      {"bad option in the body", "/v1/recognize-scene", bad_option.dump(),
       "application/json", 400, "cluster_tolerance is -1"},
      {"unknown option", "/v1/recognize-scene", unknown_option.dump(),
       "application/json", 400, "options"},
      {"bad option in the query", "/v1/recognize-scene?max_objects=0",
       frame.dump(), "application/json", 400, "max_objects is 0"},
      {"bad up", "/v1/recognize-scene?up=0,1", frame.dump(), "application/json",
       400, "up is '0,1'"},
      {"zero up", "/v1/recognize-scene?up=0,0,0", frame.dump(),
       "application/json", 400, "up is (0, 0, 0)"},
      {"include_points", "/v1/recognize-scene?include_points=yes", frame.dump(),
       "application/json", 400, "include_points"},
      {"a switch", "/v1/recognize-scene?split_touching=maybe", frame.dump(),
       "application/json", 400, "split_touching"},
      {"unknown parameter", "/v1/recognize-scene?tolerance=1", frame.dump(),
       "application/json", 400, "query parameter 'tolerance' is unknown"},
      {"empty body", "/v1/recognize-scene", "", "", 400, "body is empty"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    httplib::Result result = http_->Post(c.path, c.body, c.content_type);
    ASSERT_TRUE(result);
    EXPECT_EQ(result->status, c.status) << result->body;
    EXPECT_NE(result->body.find(c.message), std::string::npos) << result->body;
  }
  const httplib::Result get = http_->Get("/v1/recognize-scene");
  ASSERT_TRUE(get);
  EXPECT_EQ(get->status, 405);
  EXPECT_EQ(get->get_header_value("Allow"), "POST");
  EXPECT_EQ(InstanceCount(), before);
  // Counted per RPC, as every other.
  const httplib::Result metrics = http_->Get("/metrics");
  ASSERT_TRUE(metrics);
  EXPECT_NE(metrics->body.find(
                "objmem_requests_total{rpc=\"RecognizeScene\",code=\"OK\"} 3"),
            std::string::npos)
      << metrics->body.substr(0, 2000);
  EXPECT_NE(metrics->body.find("objmem_requests_total{rpc=\"RecognizeScene\","
                               "code=\"INVALID_ARGUMENT\"}"),
            std::string::npos);
}

// POST /v1/track: the real frame through a session, as the .pcd file, with
// the camera's pose in the query; the track's id held over frames;
// /v1/correct by session and track_id; and the refusals, each named.
TEST_F(HttpApiTest, TrackFramesAndCorrectATrack) {
  OBJMEM_REQUIRE_REAL_SCENE(scene);
  Start(false, 32 << 20);
  ASSERT_EQ(PostFile("/v1/teach?label=cup", SamplePath("cup", 0))->status, 200);
  int64_t track_id = 0;
  for (int frame = 0; frame < 3; ++frame) {
    const json answer = Body(PostFile(
        absl::StrCat("/v1/track?session=desk&stamp=", frame,
                     "&position=0,0,0&orientation=0,0,0,1&fixed_frame=map"),
        *scene));
    ASSERT_TRUE(answer.contains("objects")) << answer.dump().substr(0, 400);
    EXPECT_EQ(answer["session"], "desk");
    EXPECT_EQ(answer["session_opened"], frame == 0);
    EXPECT_EQ(answer["frame_id"], "map");
    ASSERT_EQ(answer["objects"].size(), 1u) << answer["reason"];
    const json& mug = answer["objects"][0];
    if (frame == 0) track_id = mug["track_id"].get<int64_t>();
    EXPECT_EQ(mug["track_id"].get<int64_t>(), track_id);
    EXPECT_EQ(mug["track_state"], frame == 2 ? "confirmed" : "tentative");
    EXPECT_EQ(mug["fused_label"], "cup");  // the only category taught
    EXPECT_EQ(mug["label"], "cup");
    EXPECT_DOUBLE_EQ(mug["confidence"].get<double>(), 1.0);
  }
  // The open sessions, and this one's latest frame: as JSON, and with its
  // points as a frame body once watched (the next frame's).
  const json sessions = Body(http_->Get("/v1/sessions"));
  ASSERT_EQ(sessions["sessions"].size(), 1u) << sessions.dump();
  const json& desk = sessions["sessions"][0];
  EXPECT_EQ(desk["session"], "desk");
  EXPECT_EQ(desk["frames"].get<int>(), 3);
  EXPECT_EQ(desk["frame_id"], "map");
  const std::string robot = desk["robot_id"].get<std::string>();
  const std::string watch =
      absl::StrCat("/v1/sessions/frame?session=desk&robot=", robot);
  const json latest = Body(http_->Get(watch));
  EXPECT_EQ(latest["session"]["frames"].get<int>(), 3);
  EXPECT_EQ(latest["latest"]["frame"].get<int>(), 2);
  ASSERT_EQ(latest["latest"]["objects"].size(), 1u);
  EXPECT_EQ(latest["latest"]["objects"][0]["track_id"].get<int64_t>(),
            track_id);
  EXPECT_TRUE(Body(http_->Get(watch + "&after_frame=2"))["latest"].is_null());
  const httplib::Headers frame_accepted = {
      {"Accept", "application/x-objmem-frame"}};
  httplib::Result unwatched =
      http_->Get(watch + "&points=true", frame_accepted);
  ASSERT_TRUE(unwatched);
  ASSERT_EQ(unwatched->status, 200) << unwatched->body;
  EXPECT_EQ(unwatched->get_header_value("Content-Type"),
            "application/x-objmem-frame");
  ASSERT_GE(unwatched->body.size(), 24u);
  uint32_t header[6];
  std::memcpy(header, unwatched->body.data(), sizeof(header));
  EXPECT_EQ(header[1], 0u);  // frame 2 came before the watch: no points
  ASSERT_EQ(PostFile("/v1/track?session=desk&stamp=2.5&position=0,0,0&"
                     "orientation=0,0,0,1",
                     *scene)
                ->status,
            200);
  httplib::Result watched =
      http_->Get(watch + "&points=true&after_frame=2", frame_accepted);
  ASSERT_TRUE(watched);
  ASSERT_EQ(watched->status, 200) << watched->body;
  std::memcpy(header, watched->body.data(), sizeof(header));
  EXPECT_GT(header[1], 1000u);  // the points of frame 3
  EXPECT_LE(header[1], 100'000u);
  for (const auto& [query, message] :
       std::vector<std::pair<std::string, std::string>>{
           {"session=nowhere", "session nowhere is not open"},
           {"session=desk&robot=a%20b", "robot_id is 'a b'"},
           {"session=desk&points=yes", "points is 'yes'"},
           {"session=desk&after_frame=-1", "after_frame"},
           {"session=desk&color=1", "query parameter 'color' is unknown"}}) {
    httplib::Result refused = http_->Get("/v1/sessions/frame?" + query);
    ASSERT_TRUE(refused) << query;
    EXPECT_GE(refused->status, 400) << query;
    EXPECT_NE(refused->body.find(message), std::string::npos)
        << query << ": " << refused->body;
  }
  const json corrected = Body(http_->Post(
      absl::StrCat("/v1/correct?label=mug&session=desk&views=2&track_id=",
                   track_id, "&robot=", robot),
      "", ""));
  ASSERT_TRUE(corrected.contains("instance_ids")) << corrected.dump();
  EXPECT_GE(corrected["instance_ids"].size(), 1u);
  // Each view says where it was seen: the session, the track, its frame.
  for (const json& id : corrected["instance_ids"]) {
    const json instance =
        Body(http_->Get(absl::StrCat("/v1/instances/", id.get<int64_t>())));
    ASSERT_TRUE(instance.contains("track")) << instance.dump().substr(0, 400);
    EXPECT_EQ(instance["track"]["session"], "desk");
    EXPECT_EQ(instance["track"]["robot_id"], instance["robot_id"]);
    EXPECT_EQ(instance["track"]["track_id"].get<int64_t>(), track_id);
    const double stamp = instance["track"]["stamp"].get<double>();
    EXPECT_TRUE(stamp == 0 || stamp == 1 || stamp == 2 || stamp == 2.5)
        << stamp;
  }
  const json cups = Body(http_->Get("/v1/instances?category=cup"));
  ASSERT_EQ(cups["instances"].size(), 1u);
  EXPECT_FALSE(cups["instances"][0].contains("track"));
  const json next =
      Body(PostFile("/v1/track?session=desk&stamp=3&position=0,0,"
                    "0&orientation=0,0,0,1",
                    *scene));
  ASSERT_EQ(next["objects"].size(), 1u);
  EXPECT_EQ(next["objects"][0]["fused_label"], "mug");

  // Where the track was last seen: taught mug, in the fixed frame.
  httplib::Result where = http_->Get("/v1/sightings?label=mug&frame=map");
  ASSERT_TRUE(where);
  ASSERT_EQ(where->status, 200) << where->body;
  const json sightings = json::parse(where->body)["sightings"];
  ASSERT_EQ(sightings.size(), 1u) << where->body;
  EXPECT_EQ(sightings[0]["track_id"].get<int64_t>(), track_id);
  EXPECT_EQ(sightings[0]["session"], "desk");
  EXPECT_EQ(sightings[0]["last_stamp"].get<double>(), 3.0);
  EXPECT_EQ(sightings[0]["position"], next["objects"][0]["centroid"]);
  EXPECT_TRUE(
      json::parse(http_->Get("/v1/sightings?label=cup")->body)["sightings"]
          .empty());
  for (const auto& [path, message] :
       std::vector<std::pair<std::string, std::string>>{
           {"/v1/sightings?limit=1001", "limit is 1001"},
           {"/v1/sightings?since=soon", "since is 'soon'; it must be a number"},
           {"/v1/sightings?since=-1", "since is -1"},
           {"/v1/sightings?colour=red", "query parameter 'colour' is unknown"},
       }) {
    httplib::Result refused = http_->Get(path);
    ASSERT_TRUE(refused);
    EXPECT_EQ(refused->status, 400) << path;
    EXPECT_NE(refused->body.find(message), std::string::npos) << refused->body;
  }
  EXPECT_EQ(http_->Post("/v1/sightings", "", "")->status, 405);

  const int64_t before = InstanceCount();
  struct Case {
    std::string name, path;
    std::string message;
  };
  const Case cases[] = {
      {"no session", "/v1/track?stamp=9", "session is 0 bytes"},
      {"position alone", "/v1/track?session=desk&stamp=9&position=0,0,0",
       "give both or neither"},
      {"bad orientation",
       "/v1/track?session=desk&stamp=9&position=0,0,0&orientation=0,0,1",
       "orientation is '0,0,1'; it must be four numbers"},
      {"non-unit orientation",
       "/v1/track?session=desk&stamp=9&position=0,0,0&orientation=0,0,0,3",
       "camera_pose.orientation has norm 3"},
      {"stamp back",
       "/v1/track?session=desk&stamp=1&position=0,0,0&orientation=0,0,0,1",
       "stamp is 1; it must not go back"},
      {"no pose mid-session", "/v1/track?session=desk&stamp=9",
       "camera_pose is unset but session desk's frames are posed"},
      {"bad stamp", "/v1/track?session=desk&stamp=soon", "stamp is 'soon'"},
      {"bad scene option", "/v1/track?session=x&max_objects=0",
       "max_objects is 0"},
      {"correct: track_id alone", "/v1/correct?label=mug&track_id=1",
       "session and track_id"},
      {"correct: no such track",
       "/v1/correct?label=mug&session=desk&track_id=99", "track 99"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    httplib::Result result = c.path.rfind("/v1/track", 0) == 0
                                 ? PostFile(c.path, *scene)
                                 : http_->Post(c.path, "", "");
    ASSERT_TRUE(result);
    EXPECT_GE(result->status, 400) << result->body;
    EXPECT_LT(result->status, 500) << result->body;
    EXPECT_NE(result->body.find(c.message), std::string::npos) << result->body;
  }
  EXPECT_EQ(InstanceCount(), before);
}

// Issue 45 §4: the review queue over HTTP, as over gRPC.
TEST_F(HttpApiTest, TheReviewQueueIsListedShownAndAnsweredOnce) {
  Start();
  for (const char* category : {"cocacola", "pepsi", "cup"}) {
    ASSERT_TRUE(grpc_->Teach(category, SampleCloud(category, 0)).ok());
  }
  ASSERT_EQ(PostFile("/v1/recognize", SamplePath("pepsi", 1))->status, 200);
  json listed;
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < deadline) {
    listed = Body(http_->Get("/v1/review?limit=5"));
    if (!listed["entries"].empty()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_EQ(listed["entries"].size(), 1u) << listed;
  const json& entry = listed["entries"][0];
  EXPECT_EQ(entry["robot_id"], "console");
  EXPECT_EQ(entry["reason"], "small-margin");
  EXPECT_EQ(entry["action"], "pending");
  EXPECT_FALSE(entry.contains("cloud"));
  const std::string path =
      absl::StrCat("/v1/review/", entry["entry_id"].get<int64_t>());
  const json shown = Body(http_->Get(path));
  ASSERT_TRUE(shown.contains("cloud")) << shown;
  EXPECT_EQ(shown["cloud"]["xyz"].size(),
            3 * shown["point_count"].get<size_t>());

  // Bad answers name the problem and change nothing.
  const int64_t before = InstanceCount();
  struct Case {
    std::string method, path;
    int status;
    std::string message;
  };
  for (const Case& c : std::vector<Case>{
           {"POST", path + "?action=maybe", 400, "action"},
           {"POST", path + "?action=confirm&label=cup", 400, "label"},
           {"POST", path + "?action=correct", 400, "label"},
           {"POST", path + "?action=skip&colour=red", 400, "colour"},
           {"POST", "/v1/review/abc?action=skip", 400, "review entry id"},
           {"GET", "/v1/review/98765", 404, "98765"},
           {"DELETE", path, 405, "GET, POST"},
           {"GET", "/v1/review?limit=101", 400, "limit"},
           {"GET", "/v1/review?answered=2", 400, "answered"}}) {
    httplib::Result result = c.method == "GET"    ? http_->Get(c.path)
                             : c.method == "POST" ? http_->Post(c.path, "", "")
                                                  : http_->Delete(c.path);
    ASSERT_TRUE(result) << c.path;
    EXPECT_EQ(result->status, c.status)
        << c.method << " " << c.path << ": " << result->body;
    EXPECT_NE(result->body.find(c.message), std::string::npos)
        << c.method << " " << c.path << ": " << result->body;
  }
  EXPECT_EQ(InstanceCount(), before);

  // Corrected once: its view taught; a second answer refused, saying by
  // whom.
  httplib::Result corrected =
      http_->Post(path + "?action=correct&label=fanta", "", "");
  ASSERT_EQ(corrected->status, 200) << corrected->body;
  const int64_t taught = Body(corrected)["instance_id"];
  EXPECT_EQ(grpc_->GetInstance(taught)->label(), "fanta");
  EXPECT_EQ(InstanceCount(), before + 1);
  httplib::Result again = http_->Post(path + "?action=skip", "", "");
  EXPECT_EQ(Body(again)["error"]["code"], "FAILED_PRECONDITION") << again->body;
  EXPECT_NE(again->body.find("console"), std::string::npos) << again->body;
  const json answered = Body(http_->Get("/v1/review?answered=1"));
  ASSERT_EQ(answered["entries"].size(), 1u);
  EXPECT_EQ(answered["entries"][0]["answered_label"], "fanta");
  EXPECT_EQ(answered["entries"][0]["instance_id"], taught);
}

TEST_F(HttpApiTest, BadRequestsNameTheProblemAndChangeNothing) {
  Start();
  ASSERT_EQ(PostFile("/v1/teach?label=cup", SamplePath("cup", 0))->status, 200);
  const std::string cup = ReadTextFile(SamplePath("cup", 1));
  json many = {{"xyz", std::vector<float>(3 * 5001, 0.5f)}};
  json odd_rgb = CloudJson(SampleCloud("cup", 0));
  odd_rgb["rgb"].push_back(7);
  struct Case {
    std::string name, method, path, body, content_type;
    int status;
    std::string message;  // a part of the error message
  };
  const std::vector<Case> cases = {
      {"malformed JSON", "POST", "/v1/recognize", "{\"xyz\": [1, 2",
       "application/json", 400, "not valid JSON"},
      // A number no double holds (the fuzzer's find: it was a crash).
      {"number out of range", "POST", "/v1/teach?label=x",
       R"({"xyz": [1E0337, 0, 0]})", "application/json", 400, "not valid JSON"},
      {"xyz not numbers", "POST", "/v1/recognize", R"({"xyz": [1, 2, "a"]})",
       "application/json", 400, "xyz[2]"},
      {"rgb out of range", "POST", "/v1/recognize",
       R"({"xyz": [1, 2, 3], "rgb": [300, 0, 0]})", "application/json", 400,
       "rgb[0] is 300; every channel must be an integer in [0, 255]"},
      {"unknown field", "POST", "/v1/recognize", R"({"xyz": [], "points": 1})",
       "application/json", 400, "field 'points' is unknown"},
      {"no xyz", "POST", "/v1/recognize", R"({"rgb": []})", "application/json",
       400, "xyz is missing"},
      {"too few points", "POST", "/v1/recognize", R"({"xyz": [1, 2, 3]})",
       "application/json", 400, "at least 10"},
      {"rgb not 3 per point", "POST", "/v1/teach?label=x", odd_rgb.dump(),
       "application/json", 400, "rgb"},
      {"too many points", "POST", "/v1/recognize", many.dump(),
       "application/json", 429, "5000"},
      {"not a cloud", "POST", "/v1/recognize", "hello, world",
       "application/octet-stream", 400, "body:"},
      {"empty body", "POST", "/v1/teach?label=x", "", "", 400, "body is empty"},
      {"unknown parameter", "POST", "/v1/recognize?topk=3", cup, "", 400,
       "query parameter 'topk' is unknown"},
      {"top_k zero", "POST", "/v1/recognize?top_k=0", cup, "", 400,
       "top_k is 0; it must be in [1, 100]"},
      {"top_k text", "POST", "/v1/recognize?top_k=many", cup, "", 400, "top_k"},
      {"label missing", "POST", "/v1/teach", cup, "", 400, "label is missing"},
      {"label bad UTF-8", "POST", "/v1/teach?label=caf%C3", cup, "", 400,
       "UTF-8"},
      {"label too long", "POST",
       absl::StrCat("/v1/teach?label=", std::string(129, 'a')), cup, "", 400,
       "128"},
      {"both id and cloud", "POST", "/v1/correct?label=x&recognition_id=r", cup,
       "", 400, "not both"},
      {"unknown recognition", "POST", "/v1/correct?label=x&recognition_id=r",
       "", "", 404, "unknown or expired"},
      {"page_size", "GET", "/v1/instances?page_size=5000", "", "", 400,
       "page_size is 5000; it must be in [0, 1000]"},
      {"bad page token", "GET", "/v1/instances?page_token=zz", "", "", 400,
       "page_token"},
      {"bad id", "GET", "/v1/instances/abc", "", "", 400,
       "instance id 'abc' in the path must be a positive integer"},
      {"no such instance", "DELETE", "/v1/instances/999", "", "", 404, "999"},
      {"no such category", "DELETE", "/v1/categories/plate", "", "", 404,
       "plate"},
      {"wrong method", "POST", "/v1/info", "", "", 405, "use GET"},
      {"wrong method on a page", "POST", "/", "", "", 405, "use GET"},
      {"unknown path", "GET", "/v1/nothing", "", "", 404, "no such resource"},
      {"unknown page", "GET", "/nothing.html", "", "", 404, "no such page"},
      {"body over the limit", "POST", "/v1/teach?label=x",
       std::string(2 << 20, 'x'), "application/octet-stream", 413,
       "max_message_bytes"},
      {"duplicate parameter", "POST", "/v1/teach?label=a&label=b", cup, "", 400,
       "given twice"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    httplib::Request request;
    request.method = c.method;
    request.path = c.path;
    request.body = c.body;
    if (!c.content_type.empty()) {
      request.set_header("Content-Type", c.content_type);
    }
    httplib::Result result = http_->send(request);
    ASSERT_TRUE(result);
    EXPECT_EQ(result->status, c.status) << result->body;
    const json body = json::parse(result->body, nullptr, false);
    ASSERT_TRUE(body.contains("error")) << result->body;
    EXPECT_EQ(body["error"]["http"], c.status);
    EXPECT_NE(body["error"]["message"].get<std::string>().find(c.message),
              std::string::npos)
        << result->body;
  }
  const httplib::Result wrong = http_->Post("/v1/info", "", "");
  EXPECT_EQ(wrong->get_header_value("Allow"), "GET");
  // Nothing was written, and the server still serves.
  EXPECT_EQ(InstanceCount(), 1);
  EXPECT_EQ(Body(PostFile("/v1/recognize", SamplePath("cup", 1)))["label"],
            "cup");
}

TEST_F(HttpApiTest, TokensAndRolesAsForGrpc) {
  const std::string reader = AddToken("camera-1", "reader");
  const std::string teacher = AddToken("arm-7", "teacher");
  const std::string admin = AddToken("operator", "admin");
  Start(/*auth=*/true);
  const auto as = [](const std::string& token) {
    return httplib::Headers{{"Authorization", "Bearer " + token}};
  };
  const std::string cup = ReadTextFile(SamplePath("cup", 0));

  // The console itself loads without a token; the API does not.
  EXPECT_EQ(http_->Get("/")->status, 200);
  for (const std::string path : {"/v1/categories", "/metrics"}) {
    httplib::Result refused = http_->Get(path);
    EXPECT_EQ(refused->status, 401) << path;
    EXPECT_EQ(refused->get_header_value("WWW-Authenticate"),
              "Bearer realm=\"objmem\"");
    EXPECT_EQ(http_->Get(path, as("objmem_wrong"))->status, 401) << path;
    EXPECT_EQ(http_->Get(path, as(reader))->status, 200) << path;
  }
  EXPECT_EQ(http_->Post("/v1/decode", cup, "application/octet-stream")->status,
            401);
  EXPECT_EQ(
      http_->Post("/v1/decode", as(reader), cup, "application/octet-stream")
          ->status,
      200);

  // Roles: a reader cannot teach, a teacher cannot delete; the message
  // names the role needed. The token names the robot.
  httplib::Result denied =
      http_->Post("/v1/teach?label=cup", as(reader), cup, "");
  EXPECT_EQ(denied->status, 403);
  EXPECT_NE(denied->body.find("needs teacher"), std::string::npos)
      << denied->body;
  httplib::Headers claimed = as(teacher);
  claimed.emplace("X-Robot-Id", "impostor");
  json taught = Body(http_->Post("/v1/teach?label=cup", claimed, cup, ""));
  const int64_t id = taught["instance_id"];
  json listed = Body(http_->Get("/v1/instances", as(reader)));
  EXPECT_EQ(listed["instances"][0]["robot_id"], "arm-7");
  const std::string path = absl::StrCat("/v1/instances/", id);
  httplib::Result not_admin = http_->Delete(path, as(teacher));
  EXPECT_EQ(not_admin->status, 403);
  EXPECT_NE(not_admin->body.find("needs admin"), std::string::npos);
  EXPECT_EQ(http_->Delete(path, as(admin))->status, 200);

  // Tokens, an admin's: added (the secret in this answer only), listed
  // (never a secret), revoked; refused to a teacher with the role needed.
  httplib::Result not_theirs = http_->Get("/v1/tokens", as(teacher));
  EXPECT_EQ(not_theirs->status, 403);
  EXPECT_NE(not_theirs->body.find("ListTokens needs admin"), std::string::npos)
      << not_theirs->body;
  json added = Body(
      http_->Post("/v1/tokens?robot=arm-9&role=reader", as(admin), "", ""));
  const std::string fresh = added["token"];
  EXPECT_EQ(fresh.rfind("objmem_", 0), 0u) << added;
  EXPECT_EQ(added["robot_id"], "arm-9");
  EXPECT_EQ(added["role"], "reader");
  EXPECT_EQ(http_->Get("/v1/categories", as(fresh))->status, 200);
  httplib::Result tokens = http_->Get("/v1/tokens", as(admin));
  ASSERT_EQ(tokens->status, 200) << tokens->body;
  EXPECT_EQ(Body(tokens)["tokens"].size(), 4u) << tokens->body;
  for (const std::string& secret : {reader, teacher, admin, fresh}) {
    EXPECT_EQ(tokens->body.find(secret.substr(7)), std::string::npos);
  }
  httplib::Result bad_role =
      http_->Post("/v1/tokens?robot=arm-9&role=king", as(admin), "", "");
  EXPECT_EQ(bad_role->status, 400);
  EXPECT_NE(bad_role->body.find("reader, teacher or admin"), std::string::npos)
      << bad_role->body;
  EXPECT_EQ(
      http_->Post("/v1/tokens?robot=arm-9&rank=1", as(admin), "", "")->status,
      400);
  httplib::Result bad_expiry =
      http_->Post("/v1/tokens?robot=arm-9&role=reader&expires_in_seconds=-5",
                  as(admin), "", "");
  EXPECT_EQ(bad_expiry->status, 400);
  EXPECT_NE(bad_expiry->body.find("expires_in_seconds must be 0 (never) to"),
            std::string::npos)
      << bad_expiry->body;
  json expiring = Body(
      http_->Post("/v1/tokens?robot=arm-10&role=reader&expires_in_seconds=1",
                  as(admin), "", ""));
  EXPECT_GT(expiring["expires_unix_micros"].get<int64_t>(),
            expiring["created_unix_micros"].get<int64_t>());
  const std::string short_lived = expiring["token"];
  EXPECT_EQ(http_->Get("/v1/categories", as(short_lived))->status, 200);
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  httplib::Result expired = http_->Get("/v1/categories", as(short_lived));
  EXPECT_EQ(expired->status, 401);
  EXPECT_NE(expired->body.find("of robot arm-10 expired at"), std::string::npos)
      << expired->body;
  ASSERT_TRUE(http_->Delete("/v1/tokens/arm-10", as(admin)));
  EXPECT_EQ(http_->Delete("/v1/tokens/nobody", as(admin))->status, 404);
  json revoked = Body(http_->Delete("/v1/tokens/arm-9", as(admin)));
  EXPECT_EQ(revoked["revoked_count"], 1);
  EXPECT_EQ(http_->Get("/v1/categories", as(fresh))->status, 401);
  EXPECT_EQ(http_->Put("/v1/tokens", as(admin), "", "")->status, 405);
  EXPECT_EQ(Body(tokens = http_->Get("/v1/tokens", as(admin)))["tokens"].size(),
            3u);

  // The audit trail, an admin's: who taught, deleted and changed tokens,
  // newest first, each with its token's id (never the token).
  EXPECT_EQ(http_->Get("/v1/audit", as(teacher))->status, 403);
  json audit = Body(http_->Get("/v1/audit", as(admin)));
  std::vector<std::string> actions;
  for (const json& entry : audit["entries"]) actions.push_back(entry["action"]);
  // The first three, made before the server started, by objmem-server.
  EXPECT_EQ(actions,
            (std::vector<std::string>{
                "revoke-token", "revoke-token", "add-token", "add-token",
                "delete", "teach", "add-token", "add-token", "add-token"}))
      << audit;
  EXPECT_EQ(audit["entries"][8]["robot_id"], "objmem-server");
  EXPECT_EQ(audit["entries"][8]["target"], "camera-1");
  const json& teach = audit["entries"][5];
  EXPECT_EQ(teach["robot_id"], "arm-7");  // the token's, not the header's
  EXPECT_EQ(teach["instance_id"], id);
  EXPECT_EQ(teach["target"], "cup");
  std::string teacher_id;
  const json listed_tokens = Body(http_->Get("/v1/tokens", as(admin)));
  for (const json& token : listed_tokens["tokens"]) {
    if (token["robot_id"] == "arm-7") teacher_id = token["sha256_prefix"];
  }
  EXPECT_EQ(teach["token_id"], teacher_id);
  EXPECT_EQ(audit["entries"][4]["robot_id"], "operator");
  for (const std::string& secret : {teacher, admin}) {
    EXPECT_EQ(audit.dump().find(secret.substr(7)), std::string::npos);
  }
  json mine = Body(http_->Get("/v1/audit?robot=arm-7", as(admin)));
  EXPECT_EQ(mine["entries"].size(), 1u) << mine;
  EXPECT_EQ(Body(http_->Get("/v1/audit?since=1h&limit=2", as(admin)))["entries"]
                .size(),
            2u);
  EXPECT_EQ(Body(http_->Get("/v1/audit?since=2999-01-01T00:00:00Z",
                            as(admin)))["entries"]
                .size(),
            0u);
  httplib::Result bad_time = http_->Get("/v1/audit?since=yesterday", as(admin));
  EXPECT_EQ(bad_time->status, 400);
  EXPECT_NE(bad_time->body.find("since is 'yesterday'"), std::string::npos)
      << bad_time->body;
  httplib::Result bad_limit = http_->Get("/v1/audit?limit=5000", as(admin));
  EXPECT_EQ(bad_limit->status, 400);
  EXPECT_NE(bad_limit->body.find("limit is 5000"), std::string::npos)
      << bad_limit->body;
  EXPECT_EQ(http_->Get("/v1/audit?who=me", as(admin))->status, 400);
}

// A token's own limits, set over HTTP: listed, and binding its robot's
// calls (429 with Retry-After, naming the token's limit) while another
// robot's pass; a bad limit is refused by name and adds no token.
TEST_F(HttpApiTest, ATokensOwnLimitsBindItsCalls) {
  const std::string admin = AddToken("operator", "admin");
  Start(/*auth=*/true);
  const auto as = [](const std::string& token) {
    return httplib::Headers{{"Authorization", "Bearer " + token}};
  };
  httplib::Result made = http_->Post(
      "/v1/tokens?robot=slow&role=reader&max_calls_per_second=0.5"
      "&max_calls_in_flight=4",
      as(admin), "", "");
  ASSERT_EQ(made->status, 200) << made->body;
  const json slow = Body(made);
  EXPECT_EQ(slow["max_calls_per_second"], 0.5);
  EXPECT_EQ(slow["max_calls_in_flight"], 4);
  const std::string secret = slow["token"];

  EXPECT_EQ(http_->Get("/v1/categories", as(secret))->status, 200);
  httplib::Result over = http_->Get("/v1/categories", as(secret));
  EXPECT_EQ(over->status, 429) << over->body;
  EXPECT_EQ(over->get_header_value("Retry-After"), "2");  // a token in 2 s
  EXPECT_NE(over->body.find("robot slow is over its rate of 0.5 calls a "
                            "second (its token's max_calls_per_second)"),
            std::string::npos)
      << over->body;
  for (int i = 0; i < 5; ++i) {  // the admin's token sets none: the flags'
    EXPECT_EQ(http_->Get("/v1/categories", as(admin))->status, 200);
  }

  json listed = Body(http_->Get("/v1/tokens", as(admin)))["tokens"];
  ASSERT_EQ(listed.size(), 2u) << listed;
  EXPECT_FALSE(listed[0].contains("max_calls_in_flight"))
      << listed;  // operator
  EXPECT_EQ(listed[1]["max_calls_per_second"], 0.5) << listed;

  for (const auto& [query, message] :
       std::vector<std::pair<std::string, std::string>>{
           {"max_calls_in_flight=-1",
            "max_calls_in_flight must be 0 (no limit) to 100000; got -1"},
           {"max_calls_in_flight=many", "max_calls_in_flight is 'many'"},
           {"max_calls_per_second=2000000",
            "max_calls_per_second must be 0 (no limit) to 1000000"},
           {"max_calls_per_second=fast", "max_calls_per_second is 'fast'"}}) {
    httplib::Result bad = http_->Post(
        "/v1/tokens?robot=bad&role=reader&" + query, as(admin), "", "");
    EXPECT_EQ(bad->status, 400) << query;
    EXPECT_NE(bad->body.find(message), std::string::npos) << bad->body;
  }
  EXPECT_EQ(Body(http_->Get("/v1/tokens", as(admin)))["tokens"].size(), 2u);
}

TEST_F(HttpApiTest, TlsWithTheServersCertificate) {
  const std::string ca = dir_.path() + "/ca";
  std::string out;
  ASSERT_EQ(
      testing::RunCommand(absl::StrCat("bash ", OBJMEM_SOURCE_DIR,
                                       "/deploy/make-test-ca.sh ", ca, " 2>&1"),
                          out),
      0)
      << out;
  server::ServerOptions options;
  options.listen = "127.0.0.1:0";
  options.http_listen = "127.0.0.1:0";
  options.storage.data_dir = dir_.path() + "/data";
  options.tls.cert = ca + "/server.pem";
  options.tls.key = ca + "/server.key";
  absl::StatusOr<std::unique_ptr<server::ObjmemServer>> server =
      server::ObjmemServer::Start(options);
  ASSERT_TRUE(server.ok()) << server.status();
  ASSERT_TRUE((*server)->WaitUntilLoaded().ok());
  httplib::SSLClient https("localhost", (*server)->http_port());
  https.set_ca_cert_path((ca + "/ca.pem").c_str());
  https.enable_server_certificate_verification(true);
  httplib::Result info = https.Get("/v1/info");
  ASSERT_TRUE(info) << httplib::to_string(info.error());
  EXPECT_EQ(info->status, 200);
  // Plaintext to the TLS port gets no answer.
  httplib::Client plain("127.0.0.1", (*server)->http_port());
  plain.set_read_timeout(std::chrono::seconds(3));
  httplib::Result refused = plain.Get("/v1/info");
  EXPECT_TRUE(!refused || refused->status != 200);
}

}  // namespace
}  // namespace objmem
