// The objmem-server binary as a separate process: killed with SIGKILL,
// stopped with SIGTERM, driven by the objmem CLI.
#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <thread>

#include "absl/strings/str_cat.h"
#include "tests/server/server_test_support.h"
#include "tests/test_data.h"

namespace objmem {
namespace {

using testing::RunCommand;

using client::MemoryClient;
using testing::SampleCloud;
using testing::ServerProcess;
using testing::TempDir;

TEST(ServerProcessTest, AcknowledgedTeachesSurviveKill9BitIdentical) {
  TempDir dir;
  const std::string data = dir.path() + "/data";
  std::vector<v1::Instance> acknowledged;
  {
    ServerProcess server(data,
                         {"--color-space", "rgb", "--color-weight", "0.3"});
    ASSERT_TRUE(server.WaitForPort(std::chrono::seconds(10)));
    MemoryClient client(server.address(), "killer");
    ASSERT_TRUE(client.WaitUntilServing(std::chrono::seconds(10)).ok());
    for (int i = 0; i < 30; ++i) {
      const std::string category = i % 2 ? "cup" : "plate";
      absl::StatusOr<int64_t> id = client.Teach(absl::StrCat(category, i % 3),
                                                SampleCloud(category, i % 2));
      ASSERT_TRUE(id.ok()) << id.status();
      absl::StatusOr<v1::Instance> instance = client.GetInstance(*id);
      ASSERT_TRUE(instance.ok());
      acknowledged.push_back(*instance);
    }
    EXPECT_EQ(server.Stop(SIGKILL, std::chrono::seconds(10)), 128 + SIGKILL);
  }
  ServerProcess restarted(data);
  ASSERT_TRUE(restarted.WaitForPort(std::chrono::seconds(10)));
  MemoryClient client(restarted.address(), "checker");
  ASSERT_TRUE(client.WaitUntilServing(std::chrono::seconds(10)).ok());
  EXPECT_EQ(client.GetMemoryInfo()->instance_count(), 30);
  EXPECT_EQ(client.GetMemoryInfo()->config().color_space(), "rgb");
  for (const v1::Instance& expected : acknowledged) {
    absl::StatusOr<v1::Instance> found =
        client.GetInstance(expected.instance_id());
    ASSERT_TRUE(found.ok()) << expected.instance_id();
    EXPECT_EQ(found->SerializeAsString(), expected.SerializeAsString())
        << "instance " << expected.instance_id() << " changed across kill -9";
  }
}

TEST(ServerProcessTest, SigtermFinishesInFlightCallsAndExitsZero) {
  TempDir dir;
  const std::string data = dir.path() + "/data";
  auto server = std::make_unique<ServerProcess>(data);
  ASSERT_TRUE(server->WaitForPort(std::chrono::seconds(10)));
  const std::string address = server->address();
  MemoryClient client(address, "steady");
  ASSERT_TRUE(client.WaitUntilServing(std::chrono::seconds(10)).ok());
  std::atomic<bool> stop{false};
  std::atomic<int> acknowledged{0};
  std::thread teacher([&] {
    MemoryClient own(address, "teacher");
    const PointCloud cloud = SampleCloud("cup", 0);
    while (!stop) {
      if (own.Teach("cup", cloud).ok()) ++acknowledged;
    }
  });
  // A server that stops answering fails the test instead of hanging it.
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (acknowledged < 20 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (acknowledged < 20) {
    stop = true;
    teacher.join();
    FAIL() << "fewer than 20 teaches acknowledged within 60 s";
  }
  EXPECT_EQ(server->Stop(SIGTERM, std::chrono::seconds(20)), 0);
  stop = true;
  teacher.join();
  std::ifstream log(server->log_path());
  const std::string text((std::istreambuf_iterator<char>(log)), {});
  EXPECT_NE(text.find("shutting down"), std::string::npos) << text;
  EXPECT_NE(text.find("shut down:"), std::string::npos) << text;

  ServerProcess restarted(data);
  ASSERT_TRUE(restarted.WaitForPort(std::chrono::seconds(10)));
  MemoryClient again(restarted.address(), "checker");
  ASSERT_TRUE(again.WaitUntilServing(std::chrono::seconds(10)).ok());
  EXPECT_GE(again.GetMemoryInfo()->instance_count(), acknowledged.load());
}

TEST(ServerProcessTest, CliScriptsAgainstTheServer) {
  TempDir dir;
  ServerProcess server(dir.path() + "/data");
  ASSERT_TRUE(server.WaitForPort(std::chrono::seconds(10)));
  const std::string cli = std::string(OBJMEM_CLI_BINARY) + " ";
  const std::string at = " --server " + server.address();
  const std::string samples = testing::SampleDataDir();
  std::string out;
  EXPECT_EQ(RunCommand(cli + "info" + at + " --timeout 10", out), 0) << out;
  EXPECT_NE(out.find("instance_count\t0"), std::string::npos) << out;

  EXPECT_EQ(RunCommand(cli + "import --json" + at + " " + samples, out), 0)
      << out;
  EXPECT_EQ(nlohmann::json::parse(out)["imported"], 10);

  EXPECT_EQ(RunCommand(cli + "teach" + at + " --robot r2 --label mug " +
                           samples + "/cup/cup_0.pcd",
                       out),
            0);
  EXPECT_EQ(RunCommand(cli + "categories --json" + at, out), 0);
  const nlohmann::json categories = nlohmann::json::parse(out)["categories"];
  ASSERT_EQ(categories.size(), 6u);
  EXPECT_EQ(categories[0]["name"], "cocacola");
  EXPECT_EQ(categories[0]["instance_count"], 2);

  EXPECT_EQ(RunCommand(cli + "recognize --json" + at + " " + samples +
                           "/fork/fork_1.pcd",
                       out),
            0);
  const nlohmann::json result = nlohmann::json::parse(out)["results"][0];
  EXPECT_EQ(result["label"], "fork");
  EXPECT_EQ(
      RunCommand(cli + "correct" + at + " --label spork --recognition-id " +
                     result["recognition_id"].get<std::string>(),
                 out),
      0);
  EXPECT_EQ(RunCommand(cli + "instances --json --category spork" + at, out), 0);
  EXPECT_EQ(nlohmann::json::parse(out)["instances"][0]["event"], "correct");

  EXPECT_EQ(RunCommand(cli + "delete" + at + " 99999 2>&1", out), 1);
  EXPECT_NE(out.find("NOT_FOUND"), std::string::npos) << out;
  EXPECT_EQ(RunCommand(cli + "forget" + at + " spork", out), 0);
  EXPECT_EQ(out, "1\n");
  EXPECT_EQ(RunCommand(cli + "recognize" + at + " /nonexistent.pcd 2>&1", out),
            1);
  EXPECT_NE(out.find("NOT_FOUND"), std::string::npos) << out;
  EXPECT_EQ(RunCommand(cli + "teach" + at + " 2>&1", out), 2);  // usage
}

// objmem recognize-scene: the real frame, per object a line (label,
// distance, centroid, box, points, recognition id), --json and --points,
// and a bad option refused by the server naming it.
TEST(ServerProcessTest, CliRecognizesTheObjectsOfAScene) {
  OBJMEM_REQUIRE_REAL_SCENE(scene);
  TempDir dir;
  ServerProcess server(dir.path() + "/data");
  ASSERT_TRUE(server.WaitForPort(std::chrono::seconds(10)));
  const std::string cli = std::string(OBJMEM_CLI_BINARY) + " ";
  const std::string at = " --server " + server.address();
  std::string out;
  ASSERT_EQ(
      RunCommand(cli + "import" + at + " " + testing::SampleDataDir(), out), 0)
      << out;
  ASSERT_EQ(RunCommand(cli + "recognize-scene" + at + " " + *scene, out), 0)
      << out;
  EXPECT_NE(out.find("\tplane "), std::string::npos) << out;
  EXPECT_NE(out.find(" mm\t1 objects"), std::string::npos) << out;
  EXPECT_NE(out.find("\tspread 0."), std::string::npos) << out;
  EXPECT_NE(out.find("\tbox "), std::string::npos) << out;
  ASSERT_EQ(RunCommand(cli + "recognize-scene --json --points --top-k 2" + at +
                           " " + *scene,
                       out),
            0)
      << out;
  const nlohmann::json result = nlohmann::json::parse(out)["scenes"][0];
  EXPECT_EQ(result["file"], *scene);
  ASSERT_EQ(result["objects"].size(), 1u);
  EXPECT_EQ(result["objects"][0]["neighbours"].size(), 2u);
  EXPECT_EQ(result["objects"][0]["point_indices"].size(),
            result["objects"][0]["point_count"].get<size_t>());
  // Only the flags given travel: a bad one is the server's refusal.
  EXPECT_EQ(RunCommand(cli + "recognize-scene --cluster-tolerance -1" + at +
                           " " + *scene + " 2>&1",
                       out),
            1);
  EXPECT_NE(out.find("INVALID_ARGUMENT: cluster_tolerance is -1"),
            std::string::npos)
      << out;
  // The flags given reach the server: the plane found is perpendicular to
  // --up, and --max-objects is checked there.
  ASSERT_EQ(RunCommand(cli + "recognize-scene --json --up 0,-2,-1.4" + at +
                           " " + *scene,
                       out),
            0)
      << out;
  const nlohmann::json plane =
      nlohmann::json::parse(out)["scenes"][0]["plane"]["coefficients"];
  ASSERT_EQ(plane.size(), 4u) << out;
  const double up_length = std::sqrt(4 + 1.4 * 1.4);
  const double along_up =
      (plane[0].get<double>() * 0 - plane[1].get<double>() * 2 -
       plane[2].get<double>() * 1.4) /
      up_length;
  EXPECT_GE(along_up, std::cos(15 * M_PI / 180)) << out;
  EXPECT_EQ(RunCommand(cli + "recognize-scene --max-objects 0" + at + " " +
                           *scene + " 2>&1",
                       out),
            1);
  EXPECT_NE(out.find("INVALID_ARGUMENT: max_objects is 0"), std::string::npos)
      << out;
}

// objmem track: frames through a session, one JSON object per frame with
// the track's fields; correct --session --track-id teaches the track, and
// a later run of the same session says the taught label; --poses reads a
// TUM trajectory, and every bad input exits non-zero naming it.
TEST(ServerProcessTest, CliTracksFramesAndTeachesATrack) {
  OBJMEM_REQUIRE_REAL_SCENE(scene);
  TempDir dir;
  ServerProcess server(dir.path() + "/data");
  ASSERT_TRUE(server.WaitForPort(std::chrono::seconds(10)));
  const std::string cli = std::string(OBJMEM_CLI_BINARY) + " ";
  const std::string at = " --server " + server.address();
  std::string out;
  ASSERT_EQ(
      RunCommand(cli + "import" + at + " " + testing::SampleDataDir(), out), 0)
      << out;
  const std::string frames = *scene + " " + *scene + " " + *scene;
  ASSERT_EQ(
      RunCommand(cli + "track --json --session desk" + at + " " + frames, out),
      0)
      << out;
  std::vector<nlohmann::json> lines;
  std::istringstream stream(out);
  for (std::string line; std::getline(stream, line);) {
    lines.push_back(nlohmann::json::parse(line));
  }
  ASSERT_EQ(lines.size(), 3u) << out;
  int64_t track_id = 0;
  for (size_t i = 0; i < lines.size(); ++i) {
    const nlohmann::json& frame = lines[i];
    EXPECT_EQ(frame["session"], "desk");
    EXPECT_EQ(frame["session_opened"], i == 0);
    EXPECT_EQ(frame["file"], *scene);
    EXPECT_TRUE(frame["ended"].empty());
    ASSERT_EQ(frame["objects"].size(), 1u) << frame.dump();
    const nlohmann::json& mug = frame["objects"][0];
    if (i == 0) track_id = mug["track_id"].get<int64_t>();
    EXPECT_EQ(mug["track_id"].get<int64_t>(), track_id);
    EXPECT_EQ(mug["track_state"], i == 2 ? "confirmed" : "tentative");
    EXPECT_EQ(mug["fused_label"], mug["label"]);
    EXPECT_TRUE(mug["distance"].is_number());
    EXPECT_GT(mug["confidence"].get<double>(), 0);
    EXPECT_EQ(mug["centroid"].size(), 3u);
    EXPECT_EQ(mug["camera"]["centroid"], mug["centroid"]);  // no poses
  }
  ASSERT_NE(lines[0]["objects"][0]["fused_label"], "mug");
  // Teach the track two views' worth.
  ASSERT_EQ(
      RunCommand(cli + "correct --json --session desk --track-id " +
                     std::to_string(track_id) + " --label mug --views 2" + at,
                 out),
      0)
      << out;
  const nlohmann::json taught = nlohmann::json::parse(out);
  EXPECT_GE(taught["instance_ids"].size(), 1u);
  EXPECT_LE(taught["instance_ids"].size(), 2u);
  // A later run continues the session (its stamps are now's) and says mug.
  ASSERT_EQ(RunCommand(cli + "track --session desk" + at + " " + *scene, out),
            0)
      << out;
  EXPECT_NE(out.find("\ttrack " + std::to_string(track_id) + "\tnew\tmug 1.00"),
            std::string::npos)
      << out;
  EXPECT_EQ(out.find("session desk opened"), std::string::npos) << out;

  // The confirmed track left its sighting: where the mug was last seen.
  ASSERT_EQ(RunCommand(cli + "where mug --json" + at, out), 0) << out;
  const nlohmann::json where = nlohmann::json::parse(out);
  ASSERT_EQ(where["sightings"].size(), 1u) << out;
  const nlohmann::json& mug = where["sightings"][0];
  EXPECT_EQ(mug["label"], "mug");
  EXPECT_EQ(mug["session"], "desk");
  EXPECT_EQ(mug["track_id"].get<int64_t>(), track_id);
  EXPECT_EQ(mug["frame"], "camera");
  EXPECT_EQ(mug["position"], lines[2]["objects"][0]["centroid"]);
  EXPECT_DOUBLE_EQ(mug["confidence"].get<double>(), 1.0);
  EXPECT_GE(mug["last_seen"].get<double>(), mug["first_seen"].get<double>());
  EXPECT_GT(mug["last_seen"].get<double>(), 1.7e9);  // the server's clock
  for (const char* field : {"robot", "first_stamp", "last_stamp", "box"}) {
    EXPECT_TRUE(mug.contains(field)) << field;
  }
  ASSERT_EQ(RunCommand(cli + "where" + at, out), 0) << out;
  EXPECT_NE(out.find("mug\t1.00\tat "), std::string::npos) << out;
  EXPECT_NE(out.find("desk track " + std::to_string(track_id)),
            std::string::npos)
      << out;
  ASSERT_EQ(RunCommand(cli + "where cup" + at, out), 0) << out;
  EXPECT_NE(out.find("no sightings of cup"), std::string::npos) << out;
  EXPECT_EQ(RunCommand(cli + "where --limit 5000" + at + " 2>&1", out), 1);
  EXPECT_NE(out.find("INVALID_ARGUMENT: limit is 5000"), std::string::npos)
      << out;
  EXPECT_EQ(RunCommand(cli + "where --since 10 --until 5" + at + " 2>&1", out),
            1);
  EXPECT_NE(out.find("until (5) must be after since (10)"), std::string::npos)
      << out;

  // Poses from a TUM trajectory: the geometry is in the fixed frame.
  const std::string poses = dir.path() + "/poses.txt";
  {
    std::ofstream file(poses);
    file << "# stamp tx ty tz qx qy qz qw\n"
         << "10.0 0 0 0 0 0 0 1\n10.1 0.5 0 0 0 0 0 1\n";
  }
  ASSERT_EQ(RunCommand(cli + "track --json --session posed --poses " + poses +
                           at + " " + *scene + " " + *scene,
                       out),
            0)
      << out;
  std::istringstream posed(out);
  std::string first, second;
  ASSERT_TRUE(std::getline(posed, first) && std::getline(posed, second)) << out;
  const nlohmann::json moved = nlohmann::json::parse(second);
  EXPECT_EQ(moved["frame_id"], "map");
  ASSERT_EQ(moved["objects"].size(), 1u);
  EXPECT_NEAR(moved["objects"][0]["centroid"][0].get<double>() -
                  moved["objects"][0]["camera"]["centroid"][0].get<double>(),
              0.5, 1e-4);
  // The camera moved 0.5 m with the mug in the same place in its frame: the
  // mug moved too, so it is a new track.
  EXPECT_NE(moved["objects"][0]["track_id"],
            nlohmann::json::parse(first)["objects"][0]["track_id"]);

  // Bad input, each named.
  {
    std::ofstream file(poses);
    file << "10.0 0 0 0 0 0 1\n";
  }
  EXPECT_EQ(RunCommand(cli + "track --session p2 --poses " + poses + at + " " +
                           *scene + " 2>&1",
                       out),
            1);
  EXPECT_NE(out.find("poses.txt:1: expected `stamp tx ty tz qx qy qz qw`"),
            std::string::npos)
      << out;
  EXPECT_EQ(RunCommand(cli + "track --session p3 --track-confirm-frames 0" +
                           at + " " + *scene + " 2>&1",
                       out),
            1);
  EXPECT_NE(out.find("INVALID_ARGUMENT: confirm_frames is 0"),
            std::string::npos)
      << out;
  EXPECT_EQ(RunCommand(cli +
                           "correct --session desk --track-id 999 --label "
                           "mug" +
                           at + " 2>&1",
                       out),
            1);
  EXPECT_NE(out.find("NOT_FOUND: track 999"), std::string::npos) << out;
  EXPECT_EQ(
      RunCommand(cli + "correct --track-id 3 --label mug" + at + " 2>&1", out),
      2);  // --track-id needs --session
}

TEST(ServerProcessTest, LoadGeneratorIsBoundedAndCountsEveryRequest) {
  TempDir dir;
  ServerProcess server(dir.path() + "/data");
  ASSERT_TRUE(server.WaitForPort(std::chrono::seconds(10)));
  const std::string cli = std::string(OBJMEM_CLI_BINARY) + " ";
  const std::string at = " --server " + server.address();
  std::string out;
  ASSERT_EQ(RunCommand(cli + "info" + at, out), 0);
  ASSERT_EQ(
      RunCommand(cli + "import" + at + " " + testing::SampleDataDir(), out), 0);
  ASSERT_EQ(
      RunCommand(cli +
                     "load --json --robots 4 --requests 60 --duration 30"
                     " --mix recognize=3,teach=1,correct=1,health=1,stream=2 "
                     "--dataset " +
                     testing::SampleDataDir() + at + " 2>/dev/null",
                 out),
      0)
      << out;
  const nlohmann::json result = nlohmann::json::parse(out);
  EXPECT_EQ(result["requests"], 60);
  EXPECT_TRUE(result["errors"].empty()) << out;
  for (const char* kind :
       {"recognize", "teach", "correct", "health", "stream"}) {
    EXPECT_GT(result["by_kind"].value(kind, 0), 0) << kind << ": " << out;
  }
  EXPECT_GT(result["throughput"].get<double>(), 0);
  EXPECT_LE(result["p50_ms"].get<double>(), result["p99_ms"].get<double>());
  // Every call was answered, so both rates agree.
  EXPECT_DOUBLE_EQ(result["answered_per_s"].get<double>(),
                   result["throughput"].get<double>());
  // Requests the server refuses after parsing (top_k 0) succeed never, yet
  // each is answered: the rate of refusals is what a run of them measures.
  ASSERT_EQ(RunCommand(cli +
                           "load --json --robots 2 --requests 30 --duration 30"
                           " --mix recognize=1 --top-k 0 --dataset " +
                           testing::SampleDataDir() + at + " 2>/dev/null",
                       out),
            0)
      << out;
  const nlohmann::json refused = nlohmann::json::parse(out);
  EXPECT_EQ(refused["throughput"].get<double>(), 0) << out;
  EXPECT_EQ(refused["errors"].value("INVALID_ARGUMENT", 0), 30) << out;
  EXPECT_GT(refused["answered_per_s"].get<double>(), 0) << out;
  EXPECT_LE(refused["answered_p50_ms"].get<double>(),
            refused["answered_p99_ms"].get<double>());
  // A time-bounded open-loop run stops by itself, after its duration, having
  // sent no more than its schedule holds (40 requests/s for 1 s).
  ASSERT_EQ(
      RunCommand(
          cli + "load --json --robots 2 --rate 40 --duration 1 --mix health=1" +
              at + " 2>/dev/null",
          out),
      0);
  const nlohmann::json timed = nlohmann::json::parse(out);
  EXPECT_GE(timed["seconds"].get<double>(), 1.0);
  EXPECT_LE(timed["requests"].get<double>(), 40);
  EXPECT_GT(timed["requests"].get<double>(), 0);
  EXPECT_EQ(RunCommand(cli + "load --mix dance=1" + at + " 2>&1", out), 2);
  EXPECT_NE(out.find("dance"), std::string::npos) << out;
  // "delete" removes what the robot stored, so the memory's size moves by
  // exactly teaches − deletes.
  ASSERT_EQ(RunCommand(cli + "info --json" + at, out), 0);
  const int64_t before = nlohmann::json::parse(out)["instance_count"];
  ASSERT_EQ(RunCommand(cli +
                           "load --json --robots 2 --requests 40 --duration 30 "
                           "--mix teach=1,delete=1 --dataset " +
                           testing::SampleDataDir() + at + " 2>/dev/null",
                       out),
            0)
      << out;
  const nlohmann::json churn = nlohmann::json::parse(out);
  EXPECT_TRUE(churn["errors"].empty()) << out;
  EXPECT_GT(churn["by_kind"].value("delete", 0), 0) << out;
  ASSERT_EQ(RunCommand(cli + "info --json" + at, out), 0);
  EXPECT_EQ(
      nlohmann::json::parse(out)["instance_count"].get<int64_t>() - before,
      churn["by_kind"].value("teach", 0) - churn["by_kind"].value("delete", 0));
  // --as-one-robot: every simulated robot sends one robot id; --flood:
  // closed-loop callers of robot "flood" beside them, reported apart.
  ASSERT_EQ(RunCommand(cli +
                           "load --json --robots 3 --duration 1 --mix teach=1 "
                           "--as-one-robot --flood 2 --dataset " +
                           testing::SampleDataDir() + at + " 2>/dev/null",
                       out),
            0)
      << out;
  const nlohmann::json shared = nlohmann::json::parse(out);
  EXPECT_EQ(shared["flood"]["callers"], 2) << out;
  EXPECT_GT(shared["flood"]["by_kind"].value("recognize", 0), 0) << out;
  EXPECT_EQ(shared["by_kind"].value("recognize", 0), 0) << out;
  ASSERT_EQ(RunCommand(cli + "instances --json --taught-by load" + at, out), 0);
  EXPECT_EQ(nlohmann::json::parse(out)["instances"].size(),
            shared["by_kind"].value("teach", 0));
  // Loopback only.
  EXPECT_EQ(
      RunCommand(cli + "load --mix health=1 --server 10.1.2.3:50051 2>&1", out),
      2);
  EXPECT_NE(out.find("not a loopback address"), std::string::npos) << out;
}

TEST(ServerProcessTest, ConfigFileSetsFlags) {
  TempDir dir;
  const std::string config = dir.path() + "/objmem.toml";
  std::ofstream(config)
      << "color-space = \"yuv\"\ncolor-weight = 0.25\nbins = 10\n";
  ServerProcess server(dir.path() + "/data", {"--config", config});
  ASSERT_TRUE(server.WaitForPort(std::chrono::seconds(10)));
  MemoryClient client(server.address(), "config");
  ASSERT_TRUE(client.WaitUntilServing(std::chrono::seconds(10)).ok());
  absl::StatusOr<v1::GetMemoryInfoResponse> info = client.GetMemoryInfo();
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->config().color_space(), "yuv");
  EXPECT_FLOAT_EQ(info->config().color_weight(), 0.25f);
  EXPECT_EQ(info->config().bins(), 10);
  EXPECT_EQ(info->descriptor_size(), 300);
}

// The simulated teacher gives the same experiments in-process and against
// the real service.
TEST(ServerProcessTest, OpenEndedEvaluationIsTheSameOverGrpc) {
  OBJMEM_REQUIRE_DATASET(root);
  TempDir dir;
  ServerProcess server(dir.path() + "/data",
                       {"--color-space", "hsv", "--color-weight", "0.9"});
  ASSERT_TRUE(server.WaitForPort(std::chrono::seconds(10)));
  const std::string evaluate =
      std::string(OBJMEM_LAB_BINARY) +
      " evaluate open-ended --json --runs 2 --seed 5"
      " --color-space hsv --color-weight 0.9 --dataset " +
      *root;
  std::string local, remote;
  ASSERT_EQ(RunCommand(evaluate + " 2>/dev/null", local), 0) << local;
  std::string out;
  ASSERT_EQ(RunCommand(std::string(OBJMEM_CLI_BINARY) + " info --server " +
                           server.address(),
                       out),
            0);
  ASSERT_EQ(
      RunCommand(evaluate + " --server " + server.address() + " 2>/dev/null",
                 remote),
      0)
      << remote;
  const nlohmann::json a = nlohmann::json::parse(local);
  const nlohmann::json b = nlohmann::json::parse(remote);
  ASSERT_EQ(a["experiments"].size(), 2u);
  EXPECT_EQ(a["experiments"], b["experiments"]);
  EXPECT_GT(a["qci"]["mean"].get<double>(), 20);
}

// Issue 24 §2: both binaries name the version, the commit, the build type
// and the SIMD level their kernels run at, and the server's GetMemoryInfo
// (and `objmem info`) say the same.
TEST(ServerProcessTest, BothBinariesAndTheServerSayTheSameVersion) {
  std::string server_says, client_says;
  ASSERT_EQ(
      RunCommand(std::string(OBJMEM_SERVER_BINARY) + " --version", server_says),
      0);
  ASSERT_EQ(
      RunCommand(std::string(OBJMEM_CLI_BINARY) + " --version", client_says),
      0);
  ASSERT_EQ(server_says.rfind("objmem-server ", 0), 0u) << server_says;
  ASSERT_EQ(client_says.rfind("objmem ", 0), 0u) << client_says;
  const std::string build = server_says.substr(14, server_says.size() - 15);
  EXPECT_EQ(client_says, "objmem " + build + "\n");
  std::smatch parts;
  ASSERT_TRUE(std::regex_match(
      build, parts, std::regex(R"((\S+) \(commit (\S+), (\S+), SIMD (.+)\))")))
      << build;
  EXPECT_EQ(parts[1], OBJMEM_PROJECT_VERSION);
  // The commit is the checkout's, when the source is one.
  std::string head;
  if (RunCommand(absl::StrCat("git -C ", OBJMEM_SOURCE_DIR,
                              " rev-parse HEAD 2>/dev/null"),
                 head) == 0) {
    const std::string commit = parts[2].str().substr(0, 12);
    EXPECT_EQ(head.rfind(commit, 0), 0u)
        << "built from " << parts[2] << ", the checkout is at " << head;
  }
  EXPECT_FALSE(parts[3].str().empty());
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_THREAD__)
  // The level matches what this CPU reports (the kernels' clones).
  const std::string cpu = testing::ReadTextFile("/proc/cpuinfo");
  const auto has = [&](const std::string& flag) {
    return cpu.find(" " + flag + " ") != std::string::npos ||
           cpu.find(" " + flag + "\n") != std::string::npos;
  };
  const bool v4 = has("avx512f") && has("avx512bw") && has("avx512cd") &&
                  has("avx512dq") && has("avx512vl");
  EXPECT_EQ(parts[4], v4 ? "x86-64-v4" : has("avx2") ? "avx2" : "x86-64");
#endif

  TempDir dir;
  ServerProcess server(dir.path() + "/data");
  ASSERT_TRUE(server.WaitForPort(std::chrono::seconds(10)));
  MemoryClient client(server.address(), "version");
  ASSERT_TRUE(client.WaitUntilServing(std::chrono::seconds(10)).ok());
  absl::StatusOr<v1::GetMemoryInfoResponse> info = client.GetMemoryInfo();
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->server_version(), build);
  std::string out;
  ASSERT_EQ(RunCommand(std::string(OBJMEM_CLI_BINARY) + " info --server " +
                           server.address(),
                       out),
            0);
  EXPECT_NE(out.find("server_version\t" + build + "\n"), std::string::npos)
      << out;
  // Floats as written (issue 24 §2).
  EXPECT_NE(out.find("color_weight\t0.9\n"), std::string::npos) << out;
}

TEST(ServerProcessTest, InfoFailsWhenNoServerAnswers) {
  std::string out;
  EXPECT_EQ(RunCommand(std::string(OBJMEM_CLI_BINARY) +
                           " info --server 127.0.0.1:1 --timeout 1 2>&1",
                       out),
            1);
  EXPECT_NE(out.find("DEADLINE_EXCEEDED"), std::string::npos) << out;
}

TEST(ServerProcessTest, UnusableStartIsANonZeroExit) {
  TempDir dir;
  std::filesystem::create_directories(dir.path() + "/data");
  std::ofstream(dir.path() + "/data/objmem.db") << std::string(8192, 'x');
  ServerProcess corrupt(dir.path() + "/data");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_EQ(corrupt.Stop(0, std::chrono::seconds(10)), 1);
  std::string out;
  EXPECT_EQ(
      RunCommand(std::string(OBJMEM_SERVER_BINARY) + " --bins 0 2>&1", out), 2);
  EXPECT_NE(out.find("good.bins"), std::string::npos) << out;
}

}  // namespace
}  // namespace objmem
