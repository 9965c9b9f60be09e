// objmem-server replicas (the real binary) sharing one memory in a real
// PostgreSQL 15 that the test starts: robots teach and recognize through
// gRPC's round_robin over every replica, replicas are killed with SIGKILL and
// the database is stopped in the middle of it, and in the end every replica
// holds exactly what was acknowledged.
#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "client/memory_client.h"
#include "cloud_io/cloud_io.h"
#include "storage/token_store.h"
#include "tests/postgres_server.h"
#include "tests/server/replica_cluster.h"

namespace objmem::testing {
namespace {

using client::MemoryClient;
using std::chrono::milliseconds;
using std::chrono::seconds;

// §5.1 and §5.4: three replicas, eight robots; a fourth, empty replica
// joins while writes flow.
TEST(ReplicationTest, RobotsReadTheirWritesOnEveryReplica) {
  OBJMEM_START_POSTGRES(postgres);
  Cluster cluster(*postgres);
  for (size_t i = 0; i < 3; ++i) ASSERT_NO_FATAL_FAILURE(cluster.Start(i));
  Acknowledged acked;
  Storm storm;
  storm.Start(cluster.Target(), 8, acked);
  ASSERT_TRUE(Eventually([&] { return storm.teaches >= 50; }));
  ASSERT_NO_FATAL_FAILURE(cluster.Start(3));  // joins mid-storm
  // Writes go on while it catches up, and some reach it after it joined.
  const int joined = storm.teaches;
  ASSERT_TRUE(Eventually([&] { return storm.teaches >= joined + 50; }));
  storm.Stop();
  EXPECT_EQ(storm.not_found, 0) << "of " << storm.recognitions;
  EXPECT_EQ(storm.recognition_failures, 0);
  EXPECT_EQ(storm.teach_unavailable + storm.teach_other, 0);
  ExpectIdenticalMemories(cluster, acked);
}

// §5.2: SIGKILL one replica in the middle of the storm, 20 times; the others
// keep answering, the restarted one catches up, nothing acknowledged is lost.
TEST(ReplicationTest, AKilledReplicaCatchesUpAndLosesNothing) {
  OBJMEM_START_POSTGRES(postgres);
  Cluster cluster(*postgres);
  for (size_t i = 0; i < 3; ++i) ASSERT_NO_FATAL_FAILURE(cluster.Start(i));
  Acknowledged acked;
  Storm storm;
  // Recognitions go through the two replicas that stay up; teaches through
  // all three (one call in flight on the killed one may fail).
  storm.Start("ipv4:" + cluster.replica(0).address() + "," +
                  cluster.replica(1).address(),
              4, acked);
  Storm killed_side;
  killed_side.Start(cluster.replica(2).address(), 2, acked,
                    /*recognize_after_teach=*/false);
  // Each round, the replica is killed only once both sides have taught
  // since its restart: it dies in the middle of writes, and writes go on.
  for (int round = 0; round <= 20; ++round) {
    const int before = storm.teaches, killed_before = killed_side.teaches;
    ASSERT_TRUE(Eventually([&] {
      return storm.teaches >= before + 5 && killed_side.teaches > killed_before;
    })) << "round "
        << round << ": teaches stopped";
    if (round == 20) break;
    cluster.replica(2).Stop(SIGKILL, seconds(10));
    ASSERT_NO_FATAL_FAILURE(cluster.Start(2));
  }
  killed_side.stop = true;
  storm.Stop();
  killed_side.Stop();
  EXPECT_EQ(storm.recognition_failures, 0);
  EXPECT_EQ(storm.not_found, 0);
  EXPECT_EQ(storm.teach_unavailable + storm.teach_other, 0)
      << "the replicas that stayed up refused teaches";
  ExpectIdenticalMemories(cluster, acked, killed_side.teach_unavailable);
}

// §5.3: PostgreSQL stopped with -m immediate and started again during the
// storm: teaches in between fail UNAVAILABLE, recognitions never fail, and
// afterwards every acknowledged write is on every replica.
TEST(ReplicationTest, ADatabaseOutageFailsWritesOnlyAndHeals) {
  OBJMEM_START_POSTGRES(postgres);
  Cluster cluster(*postgres);
  for (size_t i = 0; i < 3; ++i) ASSERT_NO_FATAL_FAILURE(cluster.Start(i));
  Acknowledged acked;
  // Teachers (a failed teach is retried), and watchers that only recognize
  // views taught before the outage.
  Storm teachers;
  teachers.Start(cluster.Target(), 4, acked, /*recognize_after_teach=*/false);
  ASSERT_TRUE(Eventually([&] { return teachers.teaches >= 20; }));
  Watchers watchers;
  watchers.Start(cluster.Target(), 2, {DistinctView(0), DistinctView(1)});
  ASSERT_TRUE(Eventually([&] { return watchers.watched >= 10; }));
  ASSERT_TRUE(postgres->Stop("immediate"));
  // Teaches fail, and recognitions go on, while the database is down.
  ASSERT_TRUE(Eventually([&] { return teachers.teach_unavailable > 0; }))
      << "teaches went on without the database";
  const int watched_at_outage = watchers.watched;
  ASSERT_TRUE(Eventually([&] {
    return watchers.watched >= watched_at_outage + 50;
  })) << "recognitions stopped with the database";
  ASSERT_TRUE(postgres->Restart());
  // And teaches heal by themselves.
  const int taught_at_restart = teachers.teaches;
  ASSERT_TRUE(Eventually([&] {
    return teachers.teaches >= taught_at_restart + 20;
  })) << "teaches did not heal";
  teachers.Stop();
  watchers.Stop();
  EXPECT_EQ(teachers.teach_other, 0);
  EXPECT_EQ(watchers.failures, 0);
  // Teaches succeed again without a restart of any replica.
  MemoryClient after(cluster.Target(), "after", seconds(10));
  absl::StatusOr<int64_t> id = after.Teach("after", DistinctView(7));
  ASSERT_TRUE(id.ok()) << id.status();
  acked.Add(*id, "after", after.memory_version());
  ExpectIdenticalMemories(cluster, acked, teachers.teach_unavailable);
  // The replicas said which database they could not reach.
  const std::string log = ReadTextFile(cluster.replica(0).log_path());
  EXPECT_NE(log.find("127.0.0.1:" + std::to_string(postgres->port())),
            std::string::npos);
}

// The token store's promise (storage/token_store.h): through an outage,
// Authenticate goes on with the tokens it last read, so a robot's
// recognitions go on under --auth on; an unknown token is still refused as
// one, and writes fail UNAVAILABLE until the database is back.
TEST(ReplicationTest, TokensLastReadServeThroughADatabaseOutage) {
  OBJMEM_START_POSTGRES(postgres);
  std::string token;
  ASSERT_EQ(
      RunCommand(std::string(OBJMEM_SERVER_BINARY) + " token add --database " +
                     postgres->Uri() + " --robot arm-1 --role teacher",
                 token),
      0)
      << token;
  while (!token.empty() && token.back() == '\n') token.pop_back();
  Cluster cluster(*postgres, {"--auth", "on"});
  ASSERT_NO_FATAL_FAILURE(cluster.Start(0));
  client::ClientCredentials credentials;
  credentials.token = token;
  MemoryClient robot(cluster.replica(0).address(), "arm-1", seconds(10),
                     credentials);
  client::ClientCredentials unknown;
  unknown.token = "objmem_" + std::string(48, '0');
  MemoryClient stranger(cluster.replica(0).address(), "stranger", seconds(10),
                        unknown);
  ASSERT_TRUE(robot.Teach("cup", DistinctView(0)).ok());
  ASSERT_TRUE(robot.Recognize(DistinctView(0)).ok());

  ASSERT_TRUE(postgres->Stop("immediate"));
  for (int i = 0; i < 20; ++i) {
    absl::StatusOr<v1::RecognizeResponse> seen =
        robot.Recognize(DistinctView(0));
    ASSERT_TRUE(seen.ok()) << "call " << i << ": " << seen.status();
    EXPECT_EQ(seen->label(), "cup");
  }
  EXPECT_EQ(stranger.Recognize(DistinctView(0)).status().code(),
            absl::StatusCode::kUnauthenticated);
  EXPECT_EQ(robot.Teach("cup", DistinctView(1)).status().code(),
            absl::StatusCode::kUnavailable);

  ASSERT_TRUE(postgres->Restart());
  // The replica reconnects at a later write: retried, as a robot would.
  absl::StatusOr<int64_t> healed;
  EXPECT_TRUE(Eventually([&] {
    healed = robot.Teach("cup", DistinctView(1));
    return healed.ok() || !absl::IsUnavailable(healed.status());
  }));
  EXPECT_TRUE(healed.ok()) << healed.status();
}

// §5.5: deletes and forgets through one replica reach the others. Issue 45
// §1: a token added through one replica works on every other, and one
// revoked through it (or with `objmem-server token revoke --database`) is
// refused by it at its next call and by every other within the token
// store's refresh (the times are printed).
TEST(ReplicationTest, DeletesForgetsAndRevocationsReachEveryReplica) {
  OBJMEM_START_POSTGRES(postgres);
  const std::string uri = postgres->Uri();
  std::string token, output;
  ASSERT_EQ(
      RunCommand(std::string(OBJMEM_SERVER_BINARY) + " token add --database " +
                     uri + " --robot arm-1 --role admin",
                 token),
      0)
      << token;
  while (!token.empty() && token.back() == '\n') token.pop_back();
  Cluster cluster(*postgres, {"--auth", "on"});
  for (size_t i = 0; i < 3; ++i) ASSERT_NO_FATAL_FAILURE(cluster.Start(i));
  client::ClientCredentials credentials;
  credentials.token = token;
  std::vector<std::unique_ptr<MemoryClient>> direct;
  for (size_t i = 0; i < 3; ++i) {
    direct.push_back(std::make_unique<MemoryClient>(
        cluster.replica(i).address(), "arm-1", seconds(10), credentials));
  }
  std::vector<int64_t> ids;
  for (int i = 0; i < 6; ++i) {
    absl::StatusOr<int64_t> id =
        direct[0]->Teach(i < 3 ? "cup" : "fork", DistinctView(i));
    ASSERT_TRUE(id.ok()) << id.status();
    ids.push_back(*id);
  }
  ASSERT_TRUE(direct[0]->DeleteInstance(ids[3]).ok());
  ASSERT_EQ(*direct[0]->ForgetCategory("cup"), 3);
  for (size_t i = 1; i < 3; ++i) {
    direct[i]->SawMemoryVersion(direct[0]->memory_version());
    absl::StatusOr<v1::ListCategoriesResponse> categories =
        direct[i]->ListCategories();
    ASSERT_TRUE(categories.ok()) << categories.status();
    ASSERT_EQ(categories->categories_size(), 1);
    EXPECT_EQ(categories->categories(0).name(), "fork");
    EXPECT_EQ(categories->categories(0).instance_count(), 2);
    EXPECT_EQ(direct[i]->GetInstance(ids[0]).status().code(),
              absl::StatusCode::kNotFound);
    EXPECT_EQ(direct[i]->GetInstance(ids[3]).status().code(),
              absl::StatusCode::kNotFound);
    EXPECT_TRUE(direct[i]->GetInstance(ids[4]).ok());
  }

  absl::StatusOr<v1::AddTokenResponse> added =
      direct[0]->AddToken("arm-2", "reader");
  ASSERT_TRUE(added.ok()) << added.status();
  client::ClientCredentials reader;
  reader.token = added->token();
  std::vector<std::unique_ptr<MemoryClient>> readers;
  for (size_t i = 0; i < 3; ++i) {
    readers.push_back(std::make_unique<MemoryClient>(
        cluster.replica(i).address(), "arm-2", seconds(10), reader));
    EXPECT_TRUE(Eventually([&] { return readers[i]->ListCategories().ok(); }))
        << "replica " << i << " never took the new token";
  }
  // A token's own limits, set through one replica, bind its robot on every
  // replica (each replica's share of the robot is its own).
  absl::StatusOr<v1::AddTokenResponse> limited = direct[0]->AddToken(
      "arm-3", "reader", 0, {.max_calls_per_second = 0.001});
  ASSERT_TRUE(limited.ok()) << limited.status();
  EXPECT_EQ(limited->info().max_calls_per_second(), 0.001);
  client::ClientCredentials slow;
  slow.token = limited->token();
  for (size_t i = 0; i < 3; ++i) {
    MemoryClient arm3(cluster.replica(i).address(), "arm-3", seconds(10), slow);
    EXPECT_TRUE(Eventually([&] { return arm3.ListCategories().ok(); }))
        << "replica " << i << " never took the limited token";
    const absl::Status over = arm3.ListCategories().status();
    EXPECT_EQ(over.code(), absl::StatusCode::kResourceExhausted)
        << "replica " << i << ": " << over;
    EXPECT_NE(over.message().find("its token's max_calls_per_second"),
              std::string::npos)
        << over;
  }
  // Refused, polled every millisecond: how long each replica took.
  const auto refused_after = [&](MemoryClient& client,
                                 std::chrono::steady_clock::time_point since) {
    const auto bound = since + storage::TokenStore::kRefresh + seconds(1);
    while (std::chrono::steady_clock::now() < bound) {
      if (client.ListCategories().status().code() ==
          absl::StatusCode::kUnauthenticated) {
        return std::chrono::duration_cast<std::chrono::milliseconds>(
            std::chrono::steady_clock::now() - since);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return std::chrono::milliseconds::max();
  };
  ASSERT_EQ(*direct[0]->RevokeToken("arm-2"), 1);
  const auto revoked = std::chrono::steady_clock::now();
  EXPECT_EQ(readers[0]->ListCategories().status().code(),
            absl::StatusCode::kUnauthenticated);
  for (size_t i = 1; i < 3; ++i) {
    const std::chrono::milliseconds took = refused_after(*readers[i], revoked);
    EXPECT_LE(took,
              storage::TokenStore::kRefresh + std::chrono::milliseconds(250))
        << "replica " << i;
    std::printf(
        "a token revoked through replica 0 is refused by replica %zu "
        "after %lld ms\n",
        i, static_cast<long long>(took.count()));
  }

  // Every replica answers for the fleet's audit trail: what replica 0
  // committed, with its id, the robot and its token's.
  const std::string origin = direct[0]->GetMemoryInfo()->replica_id();
  const std::string admin_id =
      direct[0]->ListTokens()->tokens(0).sha256_prefix();
  for (size_t i = 1; i < 3; ++i) {
    absl::StatusOr<v1::ListAuditResponse> audit =
        direct[i]->ListAudit(v1::ListAuditRequest());
    ASSERT_TRUE(audit.ok()) << audit.status();
    std::vector<std::string> actions;
    for (const v1::AuditEntry& entry : audit->entries()) {
      actions.push_back(entry.action());
      if (entry.robot_id() == "arm-1") {
        EXPECT_EQ(entry.replica_id(), origin) << entry.DebugString();
        EXPECT_EQ(entry.token_id(), admin_id) << entry.DebugString();
      }
    }
    EXPECT_EQ(actions, (std::vector<std::string>{
                           "revoke-token", "add-token", "add-token", "forget",
                           "delete", "teach", "teach", "teach", "teach",
                           "teach", "teach", "add-token"}))
        << "replica " << i;
    ASSERT_EQ(audit->entries_size(), 12);
    EXPECT_EQ(audit->entries(1).target(), "arm-3");
    EXPECT_EQ(audit->entries(3).count(), 3);  // the cups
    EXPECT_EQ(audit->entries(4).instance_id(), ids[3]);
    EXPECT_EQ(audit->entries(11).robot_id(), "objmem-server");  // offline
  }

  ASSERT_EQ(RunCommand(std::string(OBJMEM_SERVER_BINARY) +
                           " token revoke --database " + uri + " --robot arm-1",
                       output),
            0)
      << output;
  const auto revoked_offline = std::chrono::steady_clock::now();
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_LE(refused_after(*direct[i], revoked_offline),
              storage::TokenStore::kRefresh + std::chrono::milliseconds(250))
        << "replica " << i << " still takes a revoked token";
  }
}

// §5.6: a robot's Correct by recognition id may reach another replica than
// its Recognize did: it is forwarded to the replica holding the view.
TEST(ReplicationTest, CorrectByRecognitionIdWorksOnAnyReplica) {
  OBJMEM_START_POSTGRES(postgres);
  Cluster cluster(*postgres);
  for (size_t i = 0; i < 2; ++i) ASSERT_NO_FATAL_FAILURE(cluster.Start(i));
  MemoryClient first(cluster.replica(0).address(), "arm-1", seconds(10));
  MemoryClient second(cluster.replica(1).address(), "arm-1", seconds(10));
  ASSERT_TRUE(first.Teach("cup", DistinctView(0)).ok());
  const PointCloud fork = DistinctView(1);
  second.SawMemoryVersion(first.memory_version());
  absl::StatusOr<v1::RecognizeResponse> seen = second.Recognize(fork);
  ASSERT_TRUE(seen.ok()) << seen.status();
  EXPECT_EQ(seen->label(), "cup");
  // The id names the replica that made it.
  absl::StatusOr<v1::GetMemoryInfoResponse> info = second.GetMemoryInfo();
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(seen->recognition_id().rfind(info->replica_id() + ".", 0), 0u)
      << seen->recognition_id();
  // Corrected through the other replica.
  absl::StatusOr<int64_t> corrected =
      first.CorrectById("fork", seen->recognition_id());
  ASSERT_TRUE(corrected.ok()) << corrected.status();
  EXPECT_GT(first.memory_version(), second.memory_version());
  for (MemoryClient* client : {&first, &second}) {
    client->SawMemoryVersion(first.memory_version());
    absl::StatusOr<v1::Instance> instance = client->GetInstance(*corrected);
    ASSERT_TRUE(instance.ok()) << instance.status();
    EXPECT_EQ(instance->label(), "fork");
    EXPECT_EQ(instance->event(), v1::LEARNING_EVENT_CORRECT);
    EXPECT_EQ(instance->robot_id(), "arm-1");
    absl::StatusOr<v1::RecognizeResponse> again = client->Recognize(fork);
    ASSERT_TRUE(again.ok());
    EXPECT_EQ(again->label(), "fork");
    EXPECT_EQ(again->distance(), 0.0f);
  }
  // Ids of a replica that never was, or that restarted, are refused
  // clearly.
  EXPECT_EQ(first.CorrectById("fork", "0123456789ab.00ff").status().code(),
            absl::StatusCode::kNotFound);
  cluster.replica(1).Stop(SIGKILL, seconds(10));
  ASSERT_NO_FATAL_FAILURE(cluster.Start(1));
  absl::StatusOr<int64_t> stale =
      first.CorrectById("fork", seen->recognition_id());
  EXPECT_TRUE(absl::IsNotFound(stale.status()) ||
              absl::IsUnavailable(stale.status()))
      << stale.status();
}

// Issue 43 §3: a track followed on one replica is found on another, which
// answers for the whole fleet from the shared database.
TEST(ReplicationTest, SightingsOfOneReplicasTracksAreFoundOnAnother) {
  OBJMEM_REQUIRE_REAL_SCENE(scene);
  OBJMEM_START_POSTGRES(postgres);
  Cluster cluster(*postgres);
  for (size_t i = 0; i < 2; ++i) ASSERT_NO_FATAL_FAILURE(cluster.Start(i));
  MemoryClient tracker(cluster.replica(0).address(), "arm-1", seconds(10));
  MemoryClient asker(cluster.replica(1).address(), "ops", seconds(10));
  ASSERT_TRUE(tracker.Teach("cup", DistinctView(0)).ok());
  absl::StatusOr<SceneCloud> frame = LoadSceneFile(*scene);
  ASSERT_TRUE(frame.ok()) << frame.status();
  int64_t track_id = 0;
  for (int f = 0; f < 3; ++f) {
    v1::TrackFrameRequest request = TrackFrameOf(*frame, "desk", f);
    request.set_frame_id("head_camera");
    absl::StatusOr<v1::TrackFrameResponse> tracked =
        tracker.TrackFrame(request);
    ASSERT_TRUE(tracked.ok()) << tracked.status();
    ASSERT_EQ(tracked->objects_size(), 1);
    track_id = tracked->objects(0).track_id();
  }
  v1::FindObjectsRequest find;
  find.set_label("cup");
  find.set_robot_id("arm-1");
  v1::FindObjectsResponse found;
  ASSERT_TRUE(Eventually(
      [&] {
        absl::StatusOr<v1::FindObjectsResponse> answer =
            asker.FindObjects(find);
        if (answer.ok()) found = *answer;
        return answer.ok() && found.sightings_size() == 1;
      },
      seconds(10)));
  EXPECT_EQ(found.sightings(0).track_id(), track_id);
  EXPECT_EQ(found.sightings(0).robot_id(), "arm-1");
  EXPECT_EQ(found.sightings(0).frame(), "head_camera");
  EXPECT_EQ(found.sightings(0).last_stamp(), 2.0);
}

// Issue 45 §4: an answer kept for review on one replica is served by
// another from the shared database, and two reviewers answering it on two
// replicas at once teach it once.
TEST(ReplicationTest, AReviewEntryIsServedAndAnsweredOnceOnEveryReplica) {
  OBJMEM_START_POSTGRES(postgres);
  Cluster cluster(*postgres);
  for (size_t i = 0; i < 2; ++i) ASSERT_NO_FATAL_FAILURE(cluster.Start(i));
  MemoryClient robot(cluster.replica(0).address(), "arm-1", seconds(10));
  ASSERT_TRUE(robot.Teach("cup", DistinctView(0)).ok());
  ASSERT_TRUE(robot.Teach("fork", DistinctView(1)).ok());
  ASSERT_TRUE(robot.Recognize(DistinctView(2)).ok());
  absl::StatusOr<v1::GetMemoryInfoResponse> info = robot.GetMemoryInfo();
  ASSERT_TRUE(info.ok());
  MemoryClient other(cluster.replica(1).address(), "ops", seconds(10));
  v1::ReviewEntry entry;
  ASSERT_TRUE(Eventually(
      [&] {
        absl::StatusOr<v1::ListReviewResponse> listed =
            other.ListReview(v1::ListReviewRequest());
        if (!listed.ok() || listed->entries_size() == 0) return false;
        entry = listed->entries(0);
        return true;
      },
      seconds(10)));
  EXPECT_EQ(entry.robot_id(), "arm-1");
  EXPECT_EQ(entry.replica_id(), info->replica_id());
  absl::StatusOr<v1::ReviewEntry> got = other.GetReviewEntry(entry.entry_id());
  ASSERT_TRUE(got.ok()) << got.status();
  EXPECT_EQ(got->cloud().xyz_size(), 3 * got->point_count());

  std::atomic<int> ok = 0, refused = 0;
  std::vector<std::thread> reviewers;
  for (size_t r = 0; r < 2; ++r) {
    reviewers.emplace_back([&, r] {
      MemoryClient reviewer(cluster.replica(r).address(),
                            absl::StrCat("reviewer-", r), seconds(10));
      absl::StatusOr<v1::AnswerReviewResponse> answered = reviewer.AnswerReview(
          entry.entry_id(), v1::REVIEW_ACTION_CORRECT, "plate");
      if (answered.ok()) ++ok;
      if (absl::IsFailedPrecondition(answered.status())) ++refused;
    });
  }
  for (std::thread& t : reviewers) t.join();
  EXPECT_EQ(ok.load(), 1);
  EXPECT_EQ(refused.load(), 1);
  for (size_t r = 0; r < 2; ++r) {
    MemoryClient reader(cluster.replica(r).address(), "reader", seconds(10));
    ASSERT_TRUE(Eventually(
        [&] {
          absl::StatusOr<v1::ListCategoriesResponse> categories =
              reader.ListCategories();
          if (!categories.ok()) return false;
          for (const v1::Category& c : categories->categories()) {
            if (c.name() == "plate") return c.instance_count() == 1;
          }
          return false;
        },
        seconds(10)))
        << "replica " << r;
  }
}

// Issue 43 §1: a session lives in its replica's RAM. When that replica is
// killed, its stream fails UNAVAILABLE at the client, which sends its next
// frame to any replica: there the session opens afresh (session_opened,
// ids from 1), while what the first replica had written stays found.
TEST(ReplicationTest, AStreamOfAKilledReplicaIsReopenedOnAnother) {
  OBJMEM_REQUIRE_REAL_SCENE(scene);
  OBJMEM_START_POSTGRES(postgres);
  Cluster cluster(*postgres);
  for (size_t i = 0; i < 2; ++i) ASSERT_NO_FATAL_FAILURE(cluster.Start(i));
  MemoryClient teacher(cluster.replica(0).address(), "arm-1", seconds(10));
  ASSERT_TRUE(teacher.Teach("cup", DistinctView(0)).ok());
  absl::StatusOr<SceneCloud> frame = LoadSceneFile(*scene);
  ASSERT_TRUE(frame.ok()) << frame.status();
  v1::TrackFrameRequest request = TrackFrameOf(*frame, "desk", 0);
  MemoryClient first(cluster.replica(0).address(), "arm-1", seconds(10));
  grpc::ClientContext context;
  context.AddMetadata("x-robot-id", "arm-1");
  auto stream = first.stub().TrackScenes(&context);
  for (int f = 0; f < 3; ++f) {
    request.set_stamp(f);
    ASSERT_TRUE(stream->Write(request));
    v1::TrackFrameResponse answer;
    ASSERT_TRUE(stream->Read(&answer));
    ASSERT_EQ(answer.code(), 0) << answer.message();
    EXPECT_EQ(answer.session_opened(), f == 0);
  }
  // Its sighting is written within a second; then the replica dies.
  v1::FindObjectsRequest find;
  find.set_robot_id("arm-1");
  MemoryClient other(cluster.replica(1).address(), "arm-1", seconds(10));
  ASSERT_TRUE(Eventually(
      [&] {
        absl::StatusOr<v1::FindObjectsResponse> seen = other.FindObjects(find);
        return seen.ok() && seen->sightings_size() == 1;
      },
      seconds(10)));
  cluster.replica(0).Stop(SIGKILL, seconds(10));
  request.set_stamp(3);
  (void)stream->Write(request);
  v1::TrackFrameResponse lost;
  EXPECT_FALSE(stream->Read(&lost));
  const grpc::Status ended = stream->Finish();
  EXPECT_EQ(ended.error_code(), grpc::StatusCode::UNAVAILABLE)
      << ended.error_message();
  // The client's next frame, to the other replica, opens the session there.
  request.set_stamp(4);
  absl::StatusOr<v1::TrackFrameResponse> reopened = other.TrackFrame(request);
  ASSERT_TRUE(reopened.ok()) << reopened.status();
  EXPECT_TRUE(reopened->session_opened());
  EXPECT_EQ(reopened->frame(), 0u);
  ASSERT_EQ(reopened->objects_size(), 1);
  EXPECT_EQ(reopened->objects(0).track_id(), 1);
  absl::StatusOr<v1::FindObjectsResponse> kept = other.FindObjects(find);
  ASSERT_TRUE(kept.ok()) << kept.status();
  EXPECT_EQ(kept->sightings_size(), 1);  // the old session's, still found
}

// §4 and §5.6 at the command line: bad URIs, an absent database, a
// conflicting configuration, and `objmem-server migrate` from SQLite.
TEST(ReplicationTest, StartUpRefusalsAndMigrationAtTheCommandLine) {
  OBJMEM_START_POSTGRES(postgres);
  // Bounded: a server that wrongly starts must not hang the test.
  const std::string server = std::string("timeout 60 ") + OBJMEM_SERVER_BINARY;
  std::string output;
  // Nothing answers on port 1: exit 1 naming the host, within the timeout.
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(RunCommand(server + " --listen 127.0.0.1:0 --connect-timeout 2 " +
                           "--database postgresql://objmem@127.0.0.1:1/x 2>&1",
                       output),
            1)
      << output;
  EXPECT_LT(std::chrono::steady_clock::now() - start, seconds(8));
  EXPECT_NE(output.find("127.0.0.1:1"), std::string::npos) << output;
  EXPECT_EQ(RunCommand(server + " --listen 127.0.0.1:0 --database " +
                           "'postgresql://objmem@127.0.0.1:x/y' 2>&1",
                       output),
            1)
      << output;
  EXPECT_NE(output.find("port"), std::string::npos) << output;
  // Both stores at once is a usage error.
  EXPECT_EQ(RunCommand(server + " --data-dir /tmp/x --database " +
                           postgres->Uri() + " 2>&1",
                       output),
            2)
      << output;

  // A memory built with one configuration refuses a replica with another.
  const std::string uri = postgres->Uri("configured");
  {
    Cluster first(*postgres, std::vector<std::string>{}, "configured");
    ASSERT_NO_FATAL_FAILURE(first.Start(0));
  }
  EXPECT_EQ(RunCommand(server + " --listen 127.0.0.1:0 --bins 5 --database " +
                           uri + " 2>&1",
                       output),
            1);
  EXPECT_NE(output.find("bins=5"), std::string::npos) << output;
  EXPECT_NE(output.find("bins=15"), std::string::npos) << output;

  // migrate: an SQLite memory taught by a server, copied, served by a
  // replica.
  TempDir dir;
  int64_t taught = 0;
  {
    ServerProcess sqlite(dir.path() + "/data");
    ASSERT_TRUE(sqlite.WaitForPort(seconds(30)));
    MemoryClient client(sqlite.address(), "arm-1", seconds(10));
    ASSERT_TRUE(client.WaitUntilServing(seconds(30)).ok());
    taught = *client.Teach("cup", DistinctView(3));
    EXPECT_EQ(sqlite.Stop(SIGTERM, seconds(30)), 0);
  }
  const std::string target = postgres->Uri("migrated");
  ASSERT_EQ(RunCommand(server + " migrate --from-data-dir " + dir.path() +
                           "/data --database " + target + " 2>&1",
                       output),
            0)
      << output;
  EXPECT_NE(output.find("migrated 1 instances"), std::string::npos) << output;
  EXPECT_NE(RunCommand(server + " migrate --from-data-dir " + dir.path() +
                           "/data --database " + target + " 2>&1",
                       output),
            0);
  EXPECT_NE(output.find("empty database"), std::string::npos) << output;
  ServerProcess replica(dir.path() + "/replica", {"--database", target});
  ASSERT_TRUE(replica.WaitForPort(seconds(30)));
  MemoryClient client(replica.address(), "arm-1", seconds(10));
  ASSERT_TRUE(client.WaitUntilServing(seconds(30)).ok());
  absl::StatusOr<v1::Instance> instance = client.GetInstance(taught);
  ASSERT_TRUE(instance.ok()) << instance.status();
  EXPECT_EQ(instance->label(), "cup");
  absl::StatusOr<v1::RecognizeResponse> seen =
      client.Recognize(DistinctView(3));
  ASSERT_TRUE(seen.ok());
  EXPECT_EQ(seen->distance(), 0.0f);
}

// A read naming a version no replica will reach waits --max-catch-up-ms and
// then says how far behind it is.
TEST(ReplicationTest, AReadAheadOfTheLogIsRefusedAfterTheCatchUpWait) {
  OBJMEM_START_POSTGRES(postgres);
  Cluster cluster(*postgres, {"--max-catch-up-ms", "300"});
  ASSERT_NO_FATAL_FAILURE(cluster.Start(0));
  MemoryClient reader(cluster.replica(0).address(), "reader", seconds(10));
  reader.SawMemoryVersion(1'000'000);
  const auto start = std::chrono::steady_clock::now();
  absl::StatusOr<v1::ListCategoriesResponse> ahead = reader.ListCategories();
  const auto waited = std::chrono::steady_clock::now() - start;
  EXPECT_EQ(ahead.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_NE(ahead.status().message().find(
                "replica behind: applied 0, requested 1000000"),
            std::string::npos)
      << ahead.status();
  // It waited for the catch-up (a lower bound, which noise cannot break);
  // that it gave up by itself, not at the client's 10 s deadline, is the
  // status: UNAVAILABLE with the server's message, not DEADLINE_EXCEEDED.
  EXPECT_GE(waited, milliseconds(250));
}

}  // namespace
}  // namespace objmem::testing
