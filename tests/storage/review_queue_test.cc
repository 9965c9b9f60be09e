// The review queue on a real database: one pending entry per key, the most
// useful kept to the capacity; a Confirm or Correct is marked in the commit
// of the view it teaches, so a second answer to the same entry stores
// nothing; answered entries say who answered, the oldest leaving first.
#include "storage/review_queue.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "memory/instance.h"
#include "tests/storage/storage_backends.h"

namespace objmem::storage {
namespace {

using ReviewQueueTest = StorageBackendTest;

ReviewEntry MakeEntry(const std::string& key, double usefulness,
                      int points = 12) {
  ReviewEntry entry;
  entry.unix_micros = 1'000'000;
  entry.robot_id = "cam-1";
  entry.replica_id = "replica-a";
  entry.reason = ReviewReason::kSmallMargin;
  entry.usefulness = usefulness;
  entry.label = "mug";
  entry.neighbours = {{7, "mug", 0.25f}, {9, "cup", 0.26f}};
  entry.key = key;
  for (int i = 0; i < points; ++i) {
    entry.cloud.xyz.insert(entry.cloud.xyz.end(), {0.01f * i, 0.02f * i, 0.5f});
    entry.cloud.rgb.insert(entry.cloud.rgb.end(),
                           {static_cast<uint8_t>(i), 2, 3});
  }
  return entry;
}

std::vector<std::string> Keys(ReviewQueue& queue, ReviewQuery query = {}) {
  absl::StatusOr<std::vector<ReviewEntry>> entries = queue.List(query);
  EXPECT_TRUE(entries.ok()) << entries.status();
  std::vector<std::string> keys;
  if (!entries.ok()) return keys;
  for (const ReviewEntry& entry : *entries) keys.push_back(entry.key);
  return keys;
}

// A view taught as the answer to `answer`.
absl::StatusOr<Inserted> Teach(MemoryStore& store, const ReviewAnswer& answer,
                               const ReviewEntry& entry) {
  Instance instance;
  instance.label = answer.label;
  instance.view.shape = {0.25f, 0.5f, 0.125f};
  instance.view.color = {0.1f, 0.2f, 0.3f};
  instance.provenance = {answer.requester.robot_id, answer.unix_micros,
                         LearningEvent::kCorrect};
  const Insertion insertion{&instance, &entry.cloud, &answer.requester,
                            &answer};
  return store.CommitInserts({&insertion, 1});
}

int64_t InstanceCount(MemoryStore& store) {
  int64_t count = 0;
  EXPECT_TRUE(store
                  .LoadInstances([&](Instance) {
                    ++count;
                    return absl::OkStatus();
                  })
                  .ok());
  return count;
}

TEST_P(ReviewQueueTest, KeepsTheMostUsefulOnePerKeyUpToItsCapacity) {
  Storage storage = Open();
  ASSERT_NE(storage.review, nullptr);
  ReviewQueue& queue = *storage.review;
  const std::vector<ReviewEntry> first = {
      MakeEntry("a", 0.5), MakeEntry("b", 0.9), MakeEntry("c", 0.7),
      MakeEntry("d", 0.2)};
  absl::StatusOr<double> needed = queue.Offer(first, 3);
  ASSERT_TRUE(needed.ok()) << needed.status();
  // Full: the least useful kept sets the bar.
  EXPECT_DOUBLE_EQ(*needed, 0.5);
  EXPECT_EQ(Keys(queue), (std::vector<std::string>{"b", "c", "a"}));

  // A key already pending: the more useful entry replaces it, the less
  // useful is dropped.
  needed = queue.Offer(
      std::vector<ReviewEntry>{MakeEntry("a", 0.95), MakeEntry("b", 0.1)}, 3);
  ASSERT_TRUE(needed.ok()) << needed.status();
  EXPECT_EQ(Keys(queue), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_DOUBLE_EQ(*needed, 0.7);

  // Not full: anything enters.
  needed = queue.Offer(std::vector<ReviewEntry>{}, 10);
  ASSERT_TRUE(needed.ok());
  EXPECT_DOUBLE_EQ(*needed, 0.0);

  // The entry comes back whole, its cloud only from Get.
  absl::StatusOr<std::vector<ReviewEntry>> listed = queue.List({});
  ASSERT_TRUE(listed.ok());
  const ReviewEntry& top = listed->front();
  EXPECT_TRUE(top.cloud.xyz.empty());
  EXPECT_EQ(top.point_count, 12);
  absl::StatusOr<ReviewEntry> got = queue.Get(top.id);
  ASSERT_TRUE(got.ok()) << got.status();
  const ReviewEntry sent = MakeEntry("a", 0.95);
  EXPECT_EQ(got->cloud.xyz, sent.cloud.xyz);
  EXPECT_EQ(got->cloud.rgb, sent.cloud.rgb);
  EXPECT_EQ(got->robot_id, "cam-1");
  EXPECT_EQ(got->replica_id, "replica-a");
  EXPECT_EQ(got->label, "mug");
  EXPECT_DOUBLE_EQ(got->usefulness, 0.95);
  ASSERT_EQ(got->neighbours.size(), 2u);
  EXPECT_EQ(got->neighbours[1].id, 9);
  EXPECT_EQ(got->neighbours[1].label, "cup");
  EXPECT_FLOAT_EQ(got->neighbours[1].distance, 0.26f);
  EXPECT_EQ(got->action, ReviewAction::kPending);

  // Kept across a reopen.
  storage = Storage{};
  Storage reopened = Open();
  EXPECT_EQ(Keys(*reopened.review), (std::vector<std::string>{"a", "b", "c"}));

  EXPECT_EQ(reopened.review->List({false, 0}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(reopened.review->List({false, kMaxReviewLimit + 1}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(reopened.review->Get(12345).status().code(),
            absl::StatusCode::kNotFound);
}

TEST_P(ReviewQueueTest, AnEntryIsAnsweredOnceAndSaysByWhom) {
  Storage storage = Open();
  ReviewQueue& queue = *storage.review;
  ASSERT_TRUE(queue
                  .Offer(std::vector<ReviewEntry>{MakeEntry("a", 0.9),
                                                  MakeEntry("b", 0.8)},
                         10)
                  .ok());
  absl::StatusOr<std::vector<ReviewEntry>> pending = queue.List({});
  ASSERT_TRUE(pending.ok());
  ASSERT_EQ(pending->size(), 2u);
  const ReviewEntry a = *queue.Get((*pending)[0].id);
  const int64_t b = (*pending)[1].id;

  const ReviewAnswer first{a.id,
                           ReviewAction::kCorrect,
                           "cup",
                           {"reviewer-1", "0123456789ab"},
                           2'000'000};
  absl::StatusOr<Inserted> taught = Teach(*storage.memory, first, a);
  ASSERT_TRUE(taught.ok()) << taught.status();
  // A second reviewer's confirm of the same entry stores nothing.
  const ReviewAnswer second{
      a.id, ReviewAction::kConfirm, "mug", {"reviewer-2", ""}, 2'000'001};
  absl::StatusOr<Inserted> again = Teach(*storage.memory, second, a);
  EXPECT_EQ(again.status().code(), absl::StatusCode::kFailedPrecondition)
      << again.status();
  EXPECT_EQ(InstanceCount(*storage.memory), 1);

  absl::StatusOr<ReviewEntry> answered = queue.Get(a.id);
  ASSERT_TRUE(answered.ok());
  EXPECT_EQ(answered->action, ReviewAction::kCorrect);
  EXPECT_EQ(answered->answered_label, "cup");
  EXPECT_EQ(answered->answered_by.robot_id, "reviewer-1");
  EXPECT_EQ(answered->answered_by.token_id, "0123456789ab");
  EXPECT_EQ(answered->answered_unix_micros, 2'000'000);
  EXPECT_EQ(answered->instance_id, taught->ids[0]);
  const absl::Status told = ReviewQueue::AnsweredAlready(*answered);
  EXPECT_EQ(told.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(told.message().find("reviewer-1"), std::string::npos) << told;
  EXPECT_NE(told.message().find("correct as cup"), std::string::npos) << told;
  // A skip of an answered entry is refused, saying by whom; of a pending
  // one, answered with nothing taught.
  const absl::Status late =
      queue.Skip({a.id, ReviewAction::kSkip, "", {"reviewer-2", ""}, 3});
  EXPECT_EQ(late.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(late.message().find("reviewer-1"), std::string::npos) << late;
  ASSERT_TRUE(
      queue.Skip({b, ReviewAction::kSkip, "", {"reviewer-2", ""}, 4}).ok());
  EXPECT_EQ(queue.Skip({999, ReviewAction::kSkip, "", {"x", ""}, 5}).code(),
            absl::StatusCode::kNotFound);
  EXPECT_EQ(InstanceCount(*storage.memory), 1);

  // No longer pending; answered, the latest answer first.
  EXPECT_TRUE(Keys(queue).empty());
  EXPECT_EQ(Keys(queue, {true, 20}), (std::vector<std::string>{"a", "b"}));
  // An answered key may be asked again.
  ASSERT_TRUE(
      queue.Offer(std::vector<ReviewEntry>{MakeEntry("a", 0.3)}, 10).ok());
  EXPECT_EQ(Keys(queue), (std::vector<std::string>{"a"}));
}

TEST_P(ReviewQueueTest, AnsweredEntriesAreKeptToTheCapacityOldestLeaving) {
  Storage storage = Open();
  ReviewQueue& queue = *storage.review;
  std::vector<ReviewEntry> entries;
  for (int i = 0; i < 4; ++i) {
    entries.push_back(MakeEntry("k" + std::to_string(i), 0.5 + 0.1 * i));
  }
  ASSERT_TRUE(queue.Offer(entries, 4).ok());
  absl::StatusOr<std::vector<ReviewEntry>> pending = queue.List({});
  ASSERT_TRUE(pending.ok());
  ASSERT_EQ(pending->size(), 4u);
  int64_t when = 10;
  for (const ReviewEntry& entry : *pending) {  // k3 answered first
    ASSERT_TRUE(
        queue.Skip({entry.id, ReviewAction::kSkip, "", {"r", ""}, when++})
            .ok());
  }
  // The next offer trims the answered to 2: k1 and k0 answered last stay.
  ASSERT_TRUE(
      queue.Offer(std::vector<ReviewEntry>{MakeEntry("n", 0.1)}, 2).ok());
  EXPECT_EQ(Keys(queue, {true, 20}), (std::vector<std::string>{"k0", "k1"}));
  EXPECT_EQ(Keys(queue), (std::vector<std::string>{"n"}));
}

TEST(ReviewNeighboursTest, BytesThatDoNotParseAreACorruptDatabase) {
  const std::vector<ReviewNeighbour> neighbours = {{7, "mug", 0.25f},
                                                   {-3, "", 1.5f}};
  std::vector<uint8_t> bytes = ReviewQueue::EncodeNeighbours(neighbours);
  absl::StatusOr<std::vector<ReviewNeighbour>> decoded =
      ReviewQueue::DecodeNeighbours(bytes);
  ASSERT_TRUE(decoded.ok()) << decoded.status();
  ASSERT_EQ(decoded->size(), 2u);
  EXPECT_EQ((*decoded)[0].label, "mug");
  EXPECT_EQ((*decoded)[1].id, -3);
  EXPECT_FLOAT_EQ((*decoded)[1].distance, 1.5f);
  bytes.pop_back();
  EXPECT_EQ(ReviewQueue::DecodeNeighbours(bytes).status().code(),
            absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(ReviewQueue::UsefulnessPpm(1.7), 1'000'000);
  EXPECT_EQ(ReviewQueue::UsefulnessPpm(-0.2), 0);
}

OBJMEM_STORAGE_BACKENDS(ReviewQueueTest);

}  // namespace
}  // namespace objmem::storage
