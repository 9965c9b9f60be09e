// The Prometheus endpoint of a real server, scraped over HTTP on loopback
// (the HTTP front door's /metrics).
#include <gtest/gtest.h>
#include <httplib.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "evaluation/synthetic_scene.h"
#include "memory/row_blocks.h"
#include "objmem/cloud_proto.h"
#include "objmem/status_conversion.h"
#include "server/objmem_server.h"
#include "tests/server/server_test_support.h"
#include "tests/test_data.h"

namespace objmem {
namespace {

using client::MemoryClient;
using testing::SampleCloud;

// A GET to the server's HTTP front door.
httplib::Result Get(int port, const std::string& path) {
  httplib::Client http("127.0.0.1", port);
  return http.Get(path);
}

// Without promtool: a skip, or a failure where CI requires it.
#define OBJMEM_SKIP_WITHOUT_PROMTOOL()                                        \
  do {                                                                        \
    const char* required = std::getenv("OBJMEM_REQUIRE_PROMTOOL");            \
    if (required != nullptr && std::string(required) == "1") {                \
      FAIL() << "promtool required (OBJMEM_REQUIRE_PROMTOOL=1) but absent";   \
    }                                                                         \
    GTEST_SKIP() << "promtool (Debian package prometheus) is not installed; " \
                    "the text was checked by the assertions above only";      \
  } while (false)

// Exit code of `promtool check metrics` on the text, or -1 without promtool
// (which fails the test where OBJMEM_REQUIRE_PROMTOOL=1, as in CI).
int PromtoolCheck(const std::string& text, std::string& lint) {
  if (::objmem::testing::RunCommand("command -v promtool", lint) != 0) {
    return -1;
  }
  ::objmem::testing::TempDir dir;
  const std::string file = dir.path() + "/metrics.txt";
  std::ofstream(file) << text;
  return ::objmem::testing::RunCommand(
      "promtool check metrics < " + file + " 2>&1", lint);
}

// The value of the sample line starting with `series` (e.g.
// 'objmem_requests_total{rpc="Teach",code="OK"}'), or -1.
double Sample(const std::string& text, const std::string& series) {
  const size_t at = text.find("\n" + series + " ");
  if (at == std::string::npos) return -1;
  return std::stod(text.substr(at + series.size() + 2));
}

// A server's options on loopback ports the OS chooses, gRPC and HTTP, over
// a memory in `dir`.
server::ServerOptions LoopbackOptions(const testing::TempDir& dir) {
  server::ServerOptions options;
  options.listen = "127.0.0.1:0";
  options.storage.data_dir = dir.path() + "/data";
  options.http_listen = "127.0.0.1:0";
  return options;
}

// A server started and loaded, or null (with the failure reported).
std::unique_ptr<server::ObjmemServer> StartLoaded(
    const server::ServerOptions& options) {
  absl::StatusOr<std::unique_ptr<server::ObjmemServer>> server =
      server::ObjmemServer::Start(options);
  EXPECT_TRUE(server.ok()) << server.status();
  if (!server.ok()) return nullptr;
  const absl::Status loaded = (*server)->WaitUntilLoaded();
  EXPECT_TRUE(loaded.ok()) << loaded;
  return loaded.ok() ? *std::move(server) : nullptr;
}

TEST(ServerMetricsTest, CountersMoveWithTheCalls) {
  testing::TempDir dir;
  server::ServerOptions options = LoopbackOptions(dir);
  std::unique_ptr<server::ObjmemServer> server = StartLoaded(options);
  ASSERT_NE(server, nullptr);
  const int port = server->http_port();
  ASSERT_GT(port, 0);
  MemoryClient client(absl::StrCat("127.0.0.1:", server->port()), "metered");

  httplib::Result scraped = Get(port, "/metrics");
  ASSERT_TRUE(scraped);
  ASSERT_EQ(scraped->status, 200);
  EXPECT_EQ(scraped->get_header_value("Content-Type"),
            "text/plain; version=0.0.4");
  const std::string before = scraped->body;
  EXPECT_EQ(Sample(before, "objmem_memory_instances"), 0);
  EXPECT_EQ(Sample(before, "objmem_storage_commit_seconds_count"), 0);

  ASSERT_TRUE(client.Teach("cup", SampleCloud("cup", 0)).ok());
  ASSERT_TRUE(client.Teach("fork", SampleCloud("fork", 0)).ok());
  EXPECT_FALSE(client.Teach("", SampleCloud("fork", 1)).ok());
  absl::StatusOr<v1::RecognizeResponse> seen =
      client.Recognize(SampleCloud("cup", 1));
  ASSERT_TRUE(seen.ok());
  ASSERT_TRUE(client.CorrectById("mug", seen->recognition_id()).ok());
  EXPECT_FALSE(client.CorrectById("mug", "no-such-id").ok());

  scraped = Get(port, "/metrics");
  ASSERT_TRUE(scraped);
  const std::string after = scraped->body;
  EXPECT_EQ(Sample(after, "objmem_requests_total{rpc=\"Teach\",code=\"OK\"}"),
            2)
      << after;
  EXPECT_EQ(
      Sample(after,
             "objmem_requests_total{rpc=\"Teach\",code=\"INVALID_ARGUMENT\"}"),
      1);
  EXPECT_EQ(
      Sample(after, "objmem_requests_total{rpc=\"Recognize\",code=\"OK\"}"), 1);
  EXPECT_EQ(Sample(after,
                   "objmem_requests_total{rpc=\"Correct\",code=\"NOT_FOUND\"}"),
            1);
  EXPECT_EQ(Sample(after, "objmem_request_seconds_count{rpc=\"Recognize\"}"),
            1);
  // The one recognition passed each stage once, and its stages took no
  // longer than the call.
  double stages = 0;
  for (const char* stage : {"describe", "search", "respond"}) {
    EXPECT_EQ(Sample(after, absl::StrCat("objmem_recognize_stage_seconds_count{"
                                         "stage=\"",
                                         stage, "\"}")),
              1)
        << stage;
    const double seconds = Sample(
        after, absl::StrCat("objmem_recognize_stage_seconds_sum{stage=\"",
                            stage, "\"}"));
    EXPECT_GT(seconds, 0) << stage;
    stages += seconds;
  }
  EXPECT_LE(stages,
            Sample(after, "objmem_request_seconds_sum{rpc=\"Recognize\"}"));
  EXPECT_EQ(
      Sample(after, "objmem_request_seconds_bucket{rpc=\"Teach\",le=\"+Inf\"}"),
      3);
  EXPECT_EQ(Sample(after, "objmem_correct_by_id_total{result=\"hit\"}"), 1);
  EXPECT_EQ(Sample(after, "objmem_correct_by_id_total{result=\"miss\"}"), 1);
  EXPECT_GE(Sample(after, "objmem_storage_commit_seconds_count"), 1);
  EXPECT_EQ(Sample(after, "objmem_memory_instances"), 3);
  EXPECT_EQ(Sample(after, "objmem_memory_categories"), 3);
  // Per row under the default configuration, all in the byte indexes: 704
  // (675 padded to 32) and 512 codes, one float error and one form byte
  // each, 96 and 64 coarse codes (sums of 8 values: 85 and 64) and their
  // float errors, the three projections' and the histogram's totals, and
  // 338 + 256 bytes of 4-bit count differences, held for the first block's
  // rows (RowBlocks); and the one ball of three rows: the first block of
  // centers (1,187 floats each, and the same codes, errors, forms, totals
  // and differences as a row but for the coarse codes) and of the row map,
  // and a few dozen bytes of shell and members. The sample views have a few
  // thousand points, so their counts take the 4-bit form.
  constexpr double kBlock = RowBlocks<float>::kFirstBlockRows;
  const double codes = 704 + 512 + 2 * 4 + 2 * 1 + 4 * 4 + 338 + 256;
  const double rows = kBlock * (codes + 96 + 64 + 2 * 4);
  const double ball = kBlock * ((675 + 512) * 4 + codes + 4);
  EXPECT_GE(Sample(after, "objmem_memory_descriptor_bytes"), rows + ball);
  EXPECT_LE(Sample(after, "objmem_memory_descriptor_bytes"), rows + ball + 128);
  EXPECT_EQ(Sample(after, "objmem_memory_balls"), 1);
  EXPECT_EQ(Sample(after, "objmem_memory_regroupings_total"), 0);
  EXPECT_EQ(Sample(after, "objmem_memory_renumberings_total"), 0);
  EXPECT_EQ(Get(port, "/other")->status, 404);

  // The live scrape, not just the renderer, is what Prometheus reads.
  std::string lint;
  const int checked = PromtoolCheck(after, lint);
  if (checked < 0) {
    OBJMEM_SKIP_WITHOUT_PROMTOOL();
  }
  EXPECT_EQ(checked, 0) << lint;
}

TEST(ServerMetricsTest, PlaintextHttpIsLoopbackOnly) {
  testing::TempDir dir;
  server::ServerOptions options;
  options.listen = "127.0.0.1:0";
  options.storage.data_dir = dir.path() + "/data";
  options.http_listen = "0.0.0.0:0";
  absl::StatusOr<std::unique_ptr<server::ObjmemServer>> server =
      server::ObjmemServer::Start(options);
  ASSERT_FALSE(server.ok());
  EXPECT_EQ(server.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(server.status().message().find("loopback"), std::string::npos);
}

}  // namespace
}  // namespace objmem

namespace objmem::server {
namespace {

// The text itself, rendered without a server, and checked by Prometheus's
// own linter where it is installed.
TEST(ServerMetricsRenderTest, TextIsValidExpositionFormat) {
  ServerMetrics metrics(
      [] { return ServerMetrics::MemoryGauges{7, 3, 1260, 2, 1, 3}; });
  metrics.RecordCall(ServerMetrics::kTeach, absl::StatusCode::kOk, 0.002);
  metrics.RecordCall(ServerMetrics::kTeach, absl::StatusCode::kOk, 0.0002);
  metrics.RecordCall(ServerMetrics::kRecognize,
                     absl::StatusCode::kInvalidArgument, 0.3);
  metrics.RecordCorrectById(true);
  metrics.RecordCorrectById(false);
  metrics.RecordCorrectById(false);
  metrics.RecordCommit(0.004);
  metrics.RecordStage(ServerMetrics::kDescribe, 0.000041);
  metrics.RecordStage(ServerMetrics::kDescribe, 0.000059);
  metrics.RecordStage(ServerMetrics::kSearch, 0.0003);
  const std::string text = metrics.Render();
  // Sums keep nanoseconds: a stage of tens of microseconds adds up exactly.
  EXPECT_DOUBLE_EQ(
      Sample(text, "objmem_recognize_stage_seconds_sum{stage=\"describe\"}"),
      0.0001);
  EXPECT_EQ(
      Sample(text, "objmem_recognize_stage_seconds_count{stage=\"search\"}"),
      1);
  EXPECT_EQ(
      Sample(text, "objmem_recognize_stage_seconds_count{stage=\"respond\"}"),
      0);
  EXPECT_EQ(Sample(text, "objmem_requests_total{rpc=\"Teach\",code=\"OK\"}"),
            2);
  EXPECT_EQ(Sample(text,
                   "objmem_requests_total{rpc=\"Recognize\",code="
                   "\"INVALID_ARGUMENT\"}"),
            1);
  EXPECT_EQ(Sample(text, "objmem_correct_by_id_total{result=\"miss\"}"), 2);
  EXPECT_EQ(Sample(text, "objmem_memory_instances"), 7);
  EXPECT_EQ(Sample(text, "objmem_memory_descriptor_bytes"), 1260);
  EXPECT_EQ(Sample(text, "objmem_memory_balls"), 2);
  EXPECT_EQ(Sample(text, "objmem_memory_regroupings_total"), 1);
  EXPECT_EQ(Sample(text, "objmem_memory_renumberings_total"), 3);
  // Histogram buckets are cumulative and end in +Inf = _count.
  EXPECT_EQ(Sample(text,
                   "objmem_request_seconds_bucket{rpc="
                   "\"Teach\",le=\"0.00025\"}"),
            1);
  EXPECT_EQ(Sample(text,
                   "objmem_request_seconds_bucket{rpc="
                   "\"Teach\",le=\"+Inf\"}"),
            2);
  EXPECT_EQ(Sample(text,
                   "objmem_request_seconds_count{rpc="
                   "\"Teach\"}"),
            2);

  std::string lint;
  const int checked = PromtoolCheck(text, lint);
  if (checked < 0) {
    OBJMEM_SKIP_WITHOUT_PROMTOOL();
  }
  EXPECT_EQ(checked, 0) << lint;
}

// Issue 45 §2: one robot's backlog of scenes waits behind its own calls,
// not in front of another robot's. With one slot, a robot's six scenes
// fill the fair queue (read from /metrics' objmem_fair_queue_waiting);
// another robot's Recognize asked then is answered before the flood's
// third scene ends (the robots take turns), and the teaching of a third
// robot too.
// A server whose fair queue has one slot, a cup taught by `teacher`, and a
// synthetic frame of five views whose scenes keep that slot busy.
class OneSlotTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server::ServerOptions options = LoopbackOptions(dir_);
    options.limits.admission.recognition_slots = 1;
    server_ = StartLoaded(options);
    ASSERT_NE(server_, nullptr);
    address_ = absl::StrCat("127.0.0.1:", server_->port());
    port_ = server_->http_port();
    ASSERT_TRUE(MemoryClient(address_, teacher_).Teach("cup", cup_).ok());
    std::vector<PointCloud> clouds;
    for (const char* category : {"cup", "fork", "pepsi", "cocacola", "plate"}) {
      clouds.push_back(SampleCloud(category, 1));
    }
    std::vector<const PointCloud*> views;
    for (const PointCloud& cloud : clouds) views.push_back(&cloud);
    absl::StatusOr<SyntheticScene> frame =
        RenderSyntheticScene(views, SyntheticSceneOptions{});
    ASSERT_TRUE(frame.ok()) << frame.status();
    frame_ = frame->cloud;
  }

  testing::TempDir dir_;
  std::unique_ptr<server::ObjmemServer> server_;
  std::string address_;
  int port_ = 0;
  std::string teacher_ = "teacher";
  const PointCloud cup_ = SampleCloud("cup", 0);
  SceneCloud frame_;
};

TEST_F(OneSlotTest, ARobotsBacklogWaitsBehindItsOwnCalls) {
  const std::string& address = address_;
  const int port = port_;
  const PointCloud& cup = cup_;
  const std::string waiting = "objmem_fair_queue_waiting";
  EXPECT_EQ(Sample(Get(port, "/metrics")->body, waiting), 0);
  EXPECT_EQ(Sample(Get(port, "/metrics")->body, "objmem_fair_queue_slots"), 1);

  std::mutex mutex;
  std::vector<std::string> ended;  // who, in the order the answers came
  const auto record = [&](const std::string& who) {
    std::lock_guard lock(mutex);
    ended.push_back(who);
  };
  // Twelve scenes of one robot over its one connection: however slowly a
  // busy machine parses them, a backlog of four or more forms behind the
  // one running.
  constexpr int kFlood = 12;
  constexpr int kBacklog = 4;
  // The two others connected first, so that each call is sent the moment
  // its thread starts.
  MemoryClient polite_client(address, "polite");
  MemoryClient teacher_client(address, "teacher");
  ASSERT_TRUE(polite_client.WaitUntilServing(std::chrono::seconds(10)).ok());
  ASSERT_TRUE(teacher_client.WaitUntilServing(std::chrono::seconds(10)).ok());
  std::vector<std::thread> flood;
  for (int i = 0; i < kFlood; ++i) {
    flood.emplace_back([&, i] {
      MemoryClient client(address, "flood");
      EXPECT_TRUE(client.RecognizeScene(frame_).ok()) << i;
      record("flood");
    });
  }
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::seconds(60);
  double most_waiting = 0;
  while (most_waiting < kBacklog &&
         std::chrono::steady_clock::now() < deadline) {
    most_waiting =
        std::max(most_waiting, Sample(Get(port, "/metrics")->body, waiting));
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_GE(most_waiting, kBacklog)
      << "the flood's scenes never waited their turn";
  std::thread polite([&] {
    EXPECT_TRUE(polite_client.Recognize(cup).ok());
    record("polite");
  });
  std::thread teacher([&] {
    EXPECT_TRUE(teacher_client.Teach("cup", cup).ok());
    record("teacher");
  });
  // When each call reached the queue (admitted: its robot's call in
  // flight, or already answered), how many answers had come: the fair
  // queue's promise starts there. Before it, the call was still being
  // received and parsed beside the flood's frames, which is gRPC's part.
  std::map<std::string, size_t> queued_at;
  while (queued_at.size() < 2 && std::chrono::steady_clock::now() < deadline) {
    const std::string metrics = Get(port, "/metrics")->body;
    for (const std::string who : {"polite", "teacher"}) {
      if (queued_at.count(who)) continue;
      std::lock_guard lock(mutex);
      const bool answered =
          std::find(ended.begin(), ended.end(), who) != ended.end();
      const std::string in_flight =
          absl::StrCat("objmem_robot_calls_in_flight{robot=\"", who, "\"}");
      if (answered || Sample(metrics, in_flight) >= 1) {
        queued_at[who] = ended.size();
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  polite.join();
  teacher.join();
  for (std::thread& t : flood) t.join();
  ASSERT_EQ(ended.size(), static_cast<size_t>(kFlood + 2));
  ASSERT_EQ(queued_at.size(), 2u) << "a call never reached the queue";
  // Queued behind a backlog of four or more, each ends after at most the
  // scene running and the one in turn (and one more, for a scene that
  // began between the sample and the queue), where first come, first
  // served would put the whole backlog before it.
  for (const std::string who : {"polite", "teacher"}) {
    const size_t at =
        std::find(ended.begin(), ended.end(), who) - ended.begin();
    const size_t from = std::min(queued_at[who], at);
    EXPECT_LE(std::count(ended.begin() + static_cast<long>(from),
                         ended.begin() + static_cast<long>(at), "flood"),
              3)
        << who << " waited behind the flood's backlog";
  }
  EXPECT_EQ(Sample(Get(port, "/metrics")->body, waiting), 0);
}

// A call whose deadline passes while it waits its robot's turn is done
// not at all when its turn comes: a Teach, a Correct with a cloud, a scene
// and a tracked frame behind the same robot's backlog store nothing and
// open no session.
TEST_F(OneSlotTest, ACallWhoseDeadlinePassedInTheQueueIsNotDone) {
  const std::string& address = address_;
  const int port = port_;
  const PointCloud& cup = cup_;
  constexpr int kFlood = 8;
  std::vector<std::thread> flood;
  for (int i = 0; i < kFlood; ++i) {
    flood.emplace_back([&] {
      EXPECT_TRUE(MemoryClient(address, "flood").RecognizeScene(frame_).ok());
    });
  }
  const auto until =
      std::chrono::steady_clock::now() + std::chrono::seconds(30);
  // The frames reach the server one after another (4.9 MB each on the
  // robot's one connection): wait for three of them queued behind the one
  // described.
  double waiting = 0;
  while ((waiting = Sample(Get(port, "/metrics")->body,
                           "objmem_fair_queue_waiting")) < 3 &&
         std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (waiting < 3) {
    for (std::thread& t : flood) t.join();
    FAIL() << "the flood's scenes never queued";
  }
  // Behind the flood's own backlog (three scenes or more, 10 ms or more
  // each), all three at once, with 20 ms to live: they reach the server
  // (between the frames still on the wire) before it, and their turn comes
  // after it.
  MemoryClient hurried(address, "flood", std::chrono::milliseconds(20));
  std::vector<std::thread> late;
  late.emplace_back([&] {
    EXPECT_EQ(hurried.Teach("fork", cup).status().code(),
              absl::StatusCode::kDeadlineExceeded);
  });
  late.emplace_back([&] {
    EXPECT_EQ(hurried.CorrectWithCloud("plate", cup).status().code(),
              absl::StatusCode::kDeadlineExceeded);
  });
  late.emplace_back([&] {
    const v1::TrackFrameRequest track =
        testing::TrackFrameOf(frame_, "late", 0);
    EXPECT_EQ(hurried.TrackFrame(track).status().code(),
              absl::StatusCode::kDeadlineExceeded);
  });
  for (std::thread& t : late) t.join();
  for (std::thread& t : flood) t.join();
  // The queue drained: what waited past its deadline left nothing.
  MemoryClient after(address, "flood");
  absl::StatusOr<v1::GetMemoryInfoResponse> info = after.GetMemoryInfo();
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->instance_count(), 1);
  absl::StatusOr<v1::ListSessionsResponse> sessions = after.ListSessions();
  ASSERT_TRUE(sessions.ok());
  EXPECT_EQ(sessions->sessions_size(), 0);
}

// A robot over its share (here a rate of one call in five seconds) is
// refused RESOURCE_EXHAUSTED naming it and the limit, with gRPC's retry
// push-back and HTTP's Retry-After, while other robots pass; /metrics
// counts it.
TEST(ServerMetricsTest, ARobotOverItsShareIsRefusedWithAPushback) {
  testing::TempDir dir;
  server::ServerOptions options = LoopbackOptions(dir);
  options.limits.admission = {.max_in_flight = 0, .max_rate = 0.2};
  std::unique_ptr<server::ObjmemServer> server = StartLoaded(options);
  ASSERT_NE(server, nullptr);
  const std::string address = absl::StrCat("127.0.0.1:", server->port());
  MemoryClient busy(address, "busy");
  ASSERT_TRUE(busy.ListCategories().ok());  // its one token

  grpc::ClientContext context;
  context.AddMetadata("x-robot-id", "busy");
  v1::ListCategoriesRequest request;
  v1::ListCategoriesResponse response;
  const grpc::Status refused =
      busy.stub().ListCategories(&context, request, &response);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(refused.error_message().find("robot busy is over its rate of 0.2"),
            std::string::npos)
      << refused.error_message();
  EXPECT_NE(refused.error_message().find("--max-calls-per-second"),
            std::string::npos);
  const std::optional<std::chrono::milliseconds> pushback = RetryPushback(
      FromGrpcStatus(refused, context.GetServerTrailingMetadata()));
  ASSERT_TRUE(pushback.has_value());
  EXPECT_GT(pushback->count(), 4000);  // the next token, five seconds on
  EXPECT_LE(pushback->count(), 5000);

  // A stream's messages take the same share: the robot's next view is
  // answered with the same refusal, and the stream goes on.
  std::unique_ptr<grpc::ClientContext> stream_context = busy.NewContext();
  auto stream = busy.stub().RecognizeStream(stream_context.get());
  v1::RecognizeRequest view;
  *view.mutable_cloud() = CloudToProto(SampleCloud("cup", 0));
  ASSERT_TRUE(stream->Write(view));
  stream->WritesDone();
  v1::RecognizeStreamResponse streamed;
  ASSERT_TRUE(stream->Read(&streamed));
  EXPECT_EQ(streamed.code(),
            static_cast<int>(grpc::StatusCode::RESOURCE_EXHAUSTED));
  EXPECT_NE(streamed.message().find("robot busy is over its rate of 0.2"),
            std::string::npos)
      << streamed.message();
  EXPECT_TRUE(stream->Finish().ok());

  MemoryClient polite(address, "polite");
  EXPECT_TRUE(polite.ListCategories().ok());
  httplib::Client http("127.0.0.1", server->http_port());
  httplib::Result over =
      http.Get("/v1/categories", httplib::Headers{{"X-Robot-Id", "busy"}});
  ASSERT_TRUE(over);
  EXPECT_EQ(over->status, 429);
  EXPECT_EQ(over->get_header_value("Retry-After"), "5");
  EXPECT_NE(over->body.find("robot busy is over its rate"), std::string::npos)
      << over->body;

  const std::string text = Get(server->http_port(), "/metrics")->body;
  EXPECT_EQ(
      Sample(text,
             "objmem_robot_calls_total{robot=\"busy\",result=\"refused\"}"),
      3)  // gRPC, the stream's message, HTTP
      << text;
  EXPECT_EQ(
      Sample(text,
             "objmem_robot_calls_total{robot=\"busy\",result=\"admitted\"}"),
      1);
  EXPECT_EQ(
      Sample(text,
             "objmem_robot_calls_total{robot=\"polite\",result=\"admitted\"}"),
      1);
}

}  // namespace
}  // namespace objmem::server
