// The review queue through the real server (127.0.0.1, OS-chosen port, a
// real SQLite file): the fleet's least certain answers are kept with their
// views, most useful first; a reviewer's confirm or correct teaches the view
// once, however many answer at once; bad answers change nothing.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "cloud_io/cloud_io.h"
#include "server/objmem_server.h"
#include "tests/server/server_test_support.h"

namespace objmem {
namespace {

using client::MemoryClient;
using testing::SampleCloud;
using testing::TempDir;

constexpr const char* kCategories[] = {"cocacola", "cup", "fork", "pepsi",
                                       "plate"};

class ReviewTest : public ::testing::Test {
 protected:
  void StartServer(server::ServerOptions options = {}) {
    options.listen = "127.0.0.1:0";
    options.storage.data_dir = dir_.path() + "/data";
    options.review.write_interval = std::chrono::milliseconds(20);
    absl::StatusOr<std::unique_ptr<server::ObjmemServer>> started =
        server::ObjmemServer::Start(options);
    ASSERT_TRUE(started.ok()) << started.status();
    server_ = *std::move(started);
    ASSERT_TRUE(server_->WaitUntilLoaded().ok());
  }

  MemoryClient Client(const std::string& robot) {
    return MemoryClient(absl::StrCat("127.0.0.1:", server_->port()), robot,
                        std::chrono::seconds(20));
  }

  // Teaches every sample's first view, then recognizes every second view.
  void TeachAndRecognize() {
    MemoryClient robot = Client("cam-1");
    for (const char* category : kCategories) {
      ASSERT_TRUE(robot.Teach(category, SampleCloud(category, 0)).ok());
    }
    for (const char* category : kCategories) {
      absl::StatusOr<v1::RecognizeResponse> seen =
          robot.Recognize(SampleCloud(category, 1));
      ASSERT_TRUE(seen.ok()) << seen.status();
      // The caller's top_k, though the server searched more.
      EXPECT_EQ(seen->neighbours_size(), 1);
    }
  }

  // The pending entries once `count` are there (the collector offers them
  // every 20 ms), or what there is after 10 s.
  std::vector<v1::ReviewEntry> Pending(int count) {
    MemoryClient reader = Client("reviewer");
    std::vector<v1::ReviewEntry> entries;
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (std::chrono::steady_clock::now() < deadline) {
      absl::StatusOr<v1::ListReviewResponse> listed =
          reader.ListReview(v1::ListReviewRequest());
      EXPECT_TRUE(listed.ok()) << listed.status();
      if (!listed.ok()) break;
      entries.assign(listed->entries().begin(), listed->entries().end());
      if (static_cast<int>(entries.size()) >= count) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return entries;
  }

  int64_t InstanceCount() {
    absl::StatusOr<v1::GetMemoryInfoResponse> info =
        Client("reader").GetMemoryInfo();
    EXPECT_TRUE(info.ok()) << info.status();
    return info.ok() ? info->instance_count() : -1;
  }

  TempDir dir_;
  std::unique_ptr<server::ObjmemServer> server_;
};

TEST_F(ReviewTest, TheLeastCertainAnswersAreKeptWithTheirViews) {
  StartServer();
  TeachAndRecognize();
  // Five instances of five categories: every answer has a rival, and each
  // asks its own question.
  const std::vector<v1::ReviewEntry> entries = Pending(5);
  ASSERT_EQ(entries.size(), 5u);
  for (size_t i = 0; i < entries.size(); ++i) {
    const v1::ReviewEntry& e = entries[i];
    if (i > 0) {
      EXPECT_LE(e.usefulness(), entries[i - 1].usefulness());
    }
    EXPECT_GT(e.usefulness(), 0.0);
    EXPECT_LE(e.usefulness(), 1.0);
    EXPECT_EQ(e.reason(), "small-margin");
    EXPECT_EQ(e.robot_id(), "cam-1");
    EXPECT_EQ(e.action(), "pending");
    EXPECT_FALSE(e.has_cloud());
    ASSERT_EQ(e.neighbours_size(), 5);
    EXPECT_EQ(e.label(), e.neighbours(0).label());
    // The usefulness is one less the relative margin to the first rival.
    for (const v1::Neighbour& n : e.neighbours()) {
      if (n.label() == e.label()) continue;
      const double margin =
          (n.distance() - e.neighbours(0).distance()) / n.distance();
      EXPECT_NEAR(e.usefulness(), 1.0 - margin, 1e-5);
      break;
    }
  }
  absl::StatusOr<v1::ReviewEntry> top =
      Client("reviewer").GetReviewEntry(entries[0].entry_id());
  ASSERT_TRUE(top.ok()) << top.status();
  ASSERT_TRUE(top->has_cloud());
  EXPECT_EQ(static_cast<int64_t>(top->cloud().xyz_size()) / 3,
            top->point_count());

  // The same views seen again ask the same questions: still five, after
  // ten offer intervals.
  MemoryClient robot = Client("cam-1");
  for (const char* category : kCategories) {
    ASSERT_TRUE(robot.Recognize(SampleCloud(category, 1)).ok());
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(Pending(5).size(), 5u);
}

TEST_F(ReviewTest, AnAnswerTeachesTheViewOnceHoweverManyReviewersAnswer) {
  StartServer();
  TeachAndRecognize();
  const std::vector<v1::ReviewEntry> entries = Pending(5);
  ASSERT_EQ(entries.size(), 5u);
  const int64_t taught = InstanceCount();

  // Confirm: the answer's label, recorded as a correction by the reviewer.
  MemoryClient reviewer = Client("reviewer-1");
  absl::StatusOr<v1::AnswerReviewResponse> confirmed =
      reviewer.AnswerReview(entries[0].entry_id(), v1::REVIEW_ACTION_CONFIRM);
  ASSERT_TRUE(confirmed.ok()) << confirmed.status();
  absl::StatusOr<v1::Instance> instance =
      reviewer.GetInstance(confirmed->instance_id());
  ASSERT_TRUE(instance.ok()) << instance.status();
  EXPECT_EQ(instance->label(), entries[0].label());
  EXPECT_EQ(instance->robot_id(), "reviewer-1");
  EXPECT_EQ(instance->event(), v1::LEARNING_EVENT_CORRECT);
  EXPECT_EQ(instance->point_count(), entries[0].point_count());
  EXPECT_EQ(InstanceCount(), taught + 1);
  // A second answer to it is refused, naming the first reviewer.
  absl::StatusOr<v1::AnswerReviewResponse> late =
      Client("reviewer-2")
          .AnswerReview(entries[0].entry_id(), v1::REVIEW_ACTION_CORRECT,
                        "cup");
  EXPECT_EQ(late.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(late.status().message().find("reviewer-1"), std::string::npos)
      << late.status();

  // Eight reviewers correct the next entry at once: one teaches it.
  std::atomic<int> ok = 0, refused = 0;
  std::vector<std::thread> reviewers;
  for (int r = 0; r < 8; ++r) {
    reviewers.emplace_back([&, r] {
      absl::StatusOr<v1::AnswerReviewResponse> answered =
          Client(absl::StrCat("reviewer-", 10 + r))
              .AnswerReview(entries[1].entry_id(), v1::REVIEW_ACTION_CORRECT,
                            "mug");
      if (answered.ok()) {
        ++ok;
      } else if (answered.status().code() ==
                 absl::StatusCode::kFailedPrecondition) {
        ++refused;
      }
    });
  }
  for (std::thread& t : reviewers) t.join();
  EXPECT_EQ(ok.load(), 1);
  EXPECT_EQ(refused.load(), 7);
  EXPECT_EQ(InstanceCount(), taught + 2);

  // Skip teaches nothing.
  absl::StatusOr<v1::AnswerReviewResponse> skipped =
      reviewer.AnswerReview(entries[2].entry_id(), v1::REVIEW_ACTION_SKIP);
  ASSERT_TRUE(skipped.ok()) << skipped.status();
  EXPECT_EQ(skipped->instance_id(), 0);
  EXPECT_EQ(InstanceCount(), taught + 2);

  // Answered entries leave the pending list and say how and by whom.
  v1::ListReviewRequest answered_request;
  answered_request.set_answered(true);
  absl::StatusOr<v1::ListReviewResponse> answered =
      reviewer.ListReview(answered_request);
  ASSERT_TRUE(answered.ok()) << answered.status();
  ASSERT_EQ(answered->entries_size(), 3);
  EXPECT_EQ(answered->entries(0).action(), "skip");
  EXPECT_EQ(answered->entries(1).action(), "correct");
  EXPECT_EQ(answered->entries(1).answered_label(), "mug");
  EXPECT_EQ(answered->entries(2).action(), "confirm");
  EXPECT_EQ(answered->entries(2).answered_robot_id(), "reviewer-1");
  EXPECT_EQ(answered->entries(2).instance_id(), confirmed->instance_id());
  EXPECT_EQ(Pending(2).size(), 2u);
}

TEST_F(ReviewTest, BadAnswersAreRefusedAndChangeNothing) {
  StartServer();
  TeachAndRecognize();
  const std::vector<v1::ReviewEntry> entries = Pending(5);
  ASSERT_FALSE(entries.empty());
  const int64_t id = entries[0].entry_id();
  const int64_t taught = InstanceCount();
  MemoryClient reviewer = Client("reviewer");
  const auto refused = [&](absl::StatusOr<v1::AnswerReviewResponse> answered,
                           absl::StatusCode code, const std::string& names) {
    EXPECT_EQ(answered.status().code(), code) << answered.status();
    EXPECT_NE(answered.status().message().find(names), std::string::npos)
        << answered.status();
  };
  refused(reviewer.AnswerReview(id, v1::REVIEW_ACTION_UNSPECIFIED),
          absl::StatusCode::kInvalidArgument, "action");
  refused(reviewer.AnswerReview(id, static_cast<v1::ReviewAction>(9)),
          absl::StatusCode::kInvalidArgument, "action");
  refused(reviewer.AnswerReview(id, v1::REVIEW_ACTION_CONFIRM, "cup"),
          absl::StatusCode::kInvalidArgument, "label");
  refused(reviewer.AnswerReview(id, v1::REVIEW_ACTION_SKIP, "cup"),
          absl::StatusCode::kInvalidArgument, "label");
  refused(reviewer.AnswerReview(id, v1::REVIEW_ACTION_CORRECT, ""),
          absl::StatusCode::kInvalidArgument, "label");
  refused(reviewer.AnswerReview(id, v1::REVIEW_ACTION_CORRECT,
                                std::string(129, 'x')),
          absl::StatusCode::kInvalidArgument, "label");
  refused(reviewer.AnswerReview(987654, v1::REVIEW_ACTION_CONFIRM),
          absl::StatusCode::kNotFound, "987654");
  EXPECT_EQ(reviewer.GetReviewEntry(987654).status().code(),
            absl::StatusCode::kNotFound);
  v1::ListReviewRequest too_many;
  too_many.set_limit(101);
  absl::StatusOr<v1::ListReviewResponse> listed = reviewer.ListReview(too_many);
  EXPECT_EQ(listed.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(listed.status().message().find("limit"), std::string::npos);

  EXPECT_EQ(InstanceCount(), taught);
  const std::vector<v1::ReviewEntry> after = Pending(5);
  ASSERT_EQ(after.size(), entries.size());
  for (const v1::ReviewEntry& e : after) EXPECT_EQ(e.action(), "pending");
}

TEST_F(ReviewTest, AnUnknownIsQueuedFirstAndCanOnlyBeCorrected) {
  server::ServerOptions options;
  RecognitionOptions recognition = ServiceDefaultRecognitionOptions();
  recognition.unknown_threshold = 1e-6f;
  options.recognition = recognition;
  StartServer(options);
  MemoryClient robot = Client("cam-1");
  ASSERT_TRUE(robot.Teach("cup", SampleCloud("cup", 0)).ok());
  ASSERT_TRUE(robot.Teach("fork", SampleCloud("fork", 0)).ok());
  absl::StatusOr<v1::RecognizeResponse> seen =
      robot.Recognize(SampleCloud("plate", 1));
  ASSERT_TRUE(seen.ok()) << seen.status();
  ASSERT_FALSE(seen->known());
  const std::vector<v1::ReviewEntry> entries = Pending(1);
  ASSERT_EQ(entries.size(), 1u);
  EXPECT_EQ(entries[0].reason(), "unknown");
  EXPECT_EQ(entries[0].usefulness(), 1.0);
  EXPECT_EQ(entries[0].label(), "");
  MemoryClient reviewer = Client("reviewer");
  absl::StatusOr<v1::AnswerReviewResponse> confirmed =
      reviewer.AnswerReview(entries[0].entry_id(), v1::REVIEW_ACTION_CONFIRM);
  EXPECT_EQ(confirmed.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(confirmed.status().message().find("unknown"), std::string::npos)
      << confirmed.status();
  absl::StatusOr<v1::AnswerReviewResponse> corrected = reviewer.AnswerReview(
      entries[0].entry_id(), v1::REVIEW_ACTION_CORRECT, "plate");
  ASSERT_TRUE(corrected.ok()) << corrected.status();
  absl::StatusOr<v1::RecognizeResponse> again =
      robot.Recognize(SampleCloud("plate", 1));
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->label(), "plate");
}

// A track whose views vote for two categories asks once, however many
// frames see it.
TEST_F(ReviewTest, ATrackWhoseVotesDisagreeIsQueuedOnce) {
  OBJMEM_REQUIRE_REAL_SCENE(scene);
  absl::StatusOr<SceneCloud> frame = LoadSceneFile(*scene);
  ASSERT_TRUE(frame.ok()) << frame.status();
  server::ServerOptions options;
  options.review.capacity = 10;
  StartServer(options);
  MemoryClient robot = Client("cam-1");
  ASSERT_TRUE(robot.Teach("plate", SampleCloud("plate", 0)).ok());
  // The table's one object taught as both a cup and a mug: its views then
  // vote for both alike.
  absl::StatusOr<v1::TrackFrameResponse> first =
      robot.TrackFrame(testing::TrackFrameOf(*frame, "desk", 0));
  ASSERT_TRUE(first.ok()) << first.status();
  ASSERT_EQ(first->objects_size(), 1);
  const std::string seen =
      first->objects(0).object().recognition().recognition_id();
  ASSERT_TRUE(robot.CorrectById("cup", seen).ok());
  ASSERT_TRUE(robot.CorrectById("mug", seen).ok());
  // Its votes disagree (the plate of its first views, the cup and mug of
  // its last): its most doubtful confirmed frame is the one kept.
  double most = 0;
  std::string label;
  for (int f = 1; f < 6; ++f) {
    absl::StatusOr<v1::TrackFrameResponse> tracked =
        robot.TrackFrame(testing::TrackFrameOf(*frame, "desk", f));
    ASSERT_TRUE(tracked.ok()) << tracked.status();
    ASSERT_EQ(tracked->objects_size(), 1);
    const v1::TrackedObject& object = tracked->objects(0);
    if (object.state() != v1::TRACK_STATE_CONFIRMED ||
        object.votes_size() < 2) {
      continue;
    }
    const double doubt =
        object.votes(1).evidence() / object.votes(0).evidence();
    if (doubt > most) {
      most = doubt;
      label = object.fused_label();
    }
  }
  ASSERT_GT(most, 0);
  // One entry for the track, once its frames are offered: its most
  // doubtful state's fused answer and second vote over the first.
  std::vector<v1::ReviewEntry> tracks;
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < deadline) {
    tracks.clear();
    for (const v1::ReviewEntry& e : Pending(1)) {
      if (e.reason() == "track-disagrees") tracks.push_back(e);
    }
    if (tracks.size() == 1 && std::abs(tracks[0].usefulness() - most) < 1e-3) {
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_EQ(tracks.size(), 1u);
  EXPECT_EQ(tracks[0].robot_id(), "cam-1");
  EXPECT_EQ(tracks[0].label(), label);
  EXPECT_NEAR(tracks[0].usefulness(), most, 1e-3);
  EXPECT_GT(tracks[0].point_count(), 100);
  // Answered like any other entry: the track's view taught.
  absl::StatusOr<v1::AnswerReviewResponse> answered =
      Client("reviewer")
          .AnswerReview(tracks[0].entry_id(), v1::REVIEW_ACTION_CORRECT, "mug");
  ASSERT_TRUE(answered.ok()) << answered.status();
}

TEST_F(ReviewTest, ACapacityOfZeroKeepsNothing) {
  server::ServerOptions options;
  options.review.capacity = 0;
  StartServer(options);
  TeachAndRecognize();
  // Ten offer intervals.
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  absl::StatusOr<v1::ListReviewResponse> listed =
      Client("reviewer").ListReview(v1::ListReviewRequest());
  ASSERT_TRUE(listed.ok()) << listed.status();
  EXPECT_EQ(listed->entries_size(), 0);
}

}  // namespace
}  // namespace objmem
