#include "server/recognition_batcher.h"

#include <gtest/gtest.h>

#include <atomic>
#include <future>
#include <random>
#include <thread>

#include "absl/strings/str_cat.h"

namespace objmem {
namespace {

std::vector<float> RandomHistogram(std::mt19937& rng) {
  std::uniform_real_distribution<float> value(0.0f, 1.0f);
  std::vector<float> h(675);
  for (float& v : h) v = value(rng) < 0.3f ? value(rng) / 70 : 0.0f;
  return h;
}

// Queues one recognition and waits for its answer.
absl::StatusOr<RecognitionResult> Ask(RecognitionBatcher& batcher,
                                      const ObjectView& view, int top_k) {
  std::promise<absl::StatusOr<RecognitionResult>> answer;
  batcher.Recognize(view, top_k, [&](absl::StatusOr<RecognitionResult> r) {
    answer.set_value(std::move(r));
  });
  return answer.get_future().get();
}

// Many robots at once, each asking its own views: every answer is the one
// Recognize gives alone, bad queries fail alone, and writers interleave.
TEST(RecognitionBatcherTest, ConcurrentCallersGetTheirOwnAnswers) {
  std::unique_ptr<PerceptualMemory> memory =
      *PerceptualMemory::Create(RecognitionOptions{});
  std::mt19937 rng(4);
  for (int i = 0; i < 3000; ++i) {
    ASSERT_TRUE(
        memory->Teach(absl::StrCat("c", i % 9), {RandomHistogram(rng), {}}, {})
            .ok());
  }
  std::vector<ObjectView> views;
  for (int i = 0; i < 64; ++i) views.push_back({RandomHistogram(rng), {}});
  // Small batches, so that callers queue behind more than one of them.
  RecognitionBatcher batcher(*memory, {.max_batch = 5});

  std::atomic<int> wrong{0}, rejected{0};
  std::vector<std::thread> robots;
  for (int robot = 0; robot < 8; ++robot) {
    robots.emplace_back([&, robot] {
      for (int round = 0; round < 40; ++round) {
        const ObjectView& view = views[(robot * 13 + round) % views.size()];
        const int top_k = 1 + (robot + round) % 4;
        if (round % 10 == 3) {
          rejected += Ask(batcher, view, 0).status().code() ==
                      absl::StatusCode::kInvalidArgument;
          continue;
        }
        absl::StatusOr<RecognitionResult> got = Ask(batcher, view, top_k);
        // The memory does not change under these readers (the writer below
        // only adds far-away views), so the direct answer is the same.
        absl::StatusOr<RecognitionResult> alone =
            memory->Recognize(view, top_k);
        if (!got.ok() || !alone.ok() ||
            got->neighbours.size() != alone->neighbours.size()) {
          ++wrong;
          continue;
        }
        for (size_t k = 0; k < got->neighbours.size(); ++k) {
          wrong += got->neighbours[k].id != alone->neighbours[k].id ||
                   got->neighbours[k].distance != alone->neighbours[k].distance;
        }
      }
    });
  }
  std::thread writer([&] {
    for (int i = 0; i < 50; ++i) {
      std::vector<float> far(675, 0.0f);
      far[i] = 5.0f;  // L1 ≥ 4 from every stored view: never a neighbour
      (void)memory->Teach("far", {far, {}}, {});
    }
  });
  for (std::thread& robot : robots) robot.join();
  writer.join();
  EXPECT_EQ(wrong.load(), 0);
  EXPECT_EQ(rejected.load(), 8 * 4);
  // Every call went through a search, and eight robots asking at once
  // shared some of them.
  const RecognitionBatcher::Counts counts = batcher.counts();
  EXPECT_EQ(counts.calls, 8u * 40);
  EXPECT_LT(counts.searches, counts.calls);
}

// A lone caller is searched on its own thread, with no hand-off, and its
// slot is free again before its answer runs: a call made from that answer
// is searched on the caller's thread too.
TEST(RecognitionBatcherTest, ALoneCallerIsSearchedOnItsOwnThread) {
  std::unique_ptr<PerceptualMemory> memory =
      *PerceptualMemory::Create(RecognitionOptions{});
  std::mt19937 rng(6);
  for (int i = 0; i < 500; ++i) {
    ASSERT_TRUE(memory->Teach("c", {RandomHistogram(rng), {}}, {}).ok());
  }
  const ObjectView view{RandomHistogram(rng), {}};
  RecognitionBatcher batcher(*memory, {.max_on_callers = 1});
  const std::thread::id caller = std::this_thread::get_id();
  std::thread::id answered_on, again_on;
  batcher.Recognize(view, 1, [&](absl::StatusOr<RecognitionResult> r) {
    EXPECT_TRUE(r.ok());
    answered_on = std::this_thread::get_id();
    batcher.Recognize(view, 1, [&](absl::StatusOr<RecognitionResult> again) {
      EXPECT_TRUE(again.ok());
      again_on = std::this_thread::get_id();
    });
  });
  EXPECT_EQ(answered_on, caller);
  EXPECT_EQ(again_on, caller);
  const RecognitionBatcher::Counts counts = batcher.counts();
  EXPECT_EQ(counts.calls, 2u);
  EXPECT_EQ(counts.on_caller, 2u);
}

// With no callers' searches allowed, every recognition is queued and
// answered on the batcher's thread, exactly as a caller's search would be.
TEST(RecognitionBatcherTest, NoCallersSearchesQueueEveryRecognition) {
  std::unique_ptr<PerceptualMemory> memory =
      *PerceptualMemory::Create(RecognitionOptions{});
  std::mt19937 rng(7);
  for (int i = 0; i < 500; ++i) {
    ASSERT_TRUE(memory->Teach("c", {RandomHistogram(rng), {}}, {}).ok());
  }
  const ObjectView view{RandomHistogram(rng), {}};
  const absl::StatusOr<RecognitionResult> alone = memory->Recognize(view, 3);
  ASSERT_TRUE(alone.ok());
  RecognitionBatcher batcher(*memory, {.max_on_callers = 0});
  std::promise<std::pair<std::thread::id, RecognitionResult>> answer;
  batcher.Recognize(view, 3, [&](absl::StatusOr<RecognitionResult> r) {
    ASSERT_TRUE(r.ok());
    answer.set_value({std::this_thread::get_id(), *std::move(r)});
  });
  const auto [thread, result] = answer.get_future().get();
  EXPECT_NE(thread, std::this_thread::get_id());
  ASSERT_EQ(result.neighbours.size(), alone->neighbours.size());
  for (size_t i = 0; i < result.neighbours.size(); ++i) {
    EXPECT_EQ(result.neighbours[i].id, alone->neighbours[i].id);
    EXPECT_EQ(result.neighbours[i].distance, alone->neighbours[i].distance);
  }
  EXPECT_EQ(batcher.counts().on_caller, 0u);
}

// Destroying the batcher answers what is still queued.
TEST(RecognitionBatcherTest, StoppingAnswersEverythingQueued) {
  std::unique_ptr<PerceptualMemory> memory =
      *PerceptualMemory::Create(RecognitionOptions{});
  std::mt19937 rng(8);
  // Enough rows that the queue is not drained before the batcher stops,
  // loaded in bulk (20,000 Teaches one by one took 20 s under ASan).
  memory->BeginBulkInsert();
  for (int i = 0; i < 20000; ++i) {
    ASSERT_TRUE(memory->Teach("c", {RandomHistogram(rng), {}}, {}).ok());
  }
  memory->EndBulkInsert();
  const ObjectView view{RandomHistogram(rng), {}};
  std::atomic<int> answered{0};
  {
    // The first answer holds the batcher's thread, so the rest queue. The
    // promises outlive the batcher: its thread may still be inside the first
    // answer when the block ends and the batcher is destroyed.
    std::promise<void> started, release;
    std::shared_future<void> released = release.get_future().share();
    RecognitionBatcher batcher(*memory, {.max_batch = 2, .max_on_callers = 0});
    batcher.Recognize(view, 1, [&](absl::StatusOr<RecognitionResult> r) {
      answered += r.ok() && r->known;
      started.set_value();
      released.wait();
    });
    started.get_future().wait();
    for (int i = 0; i < 50; ++i) {
      batcher.Recognize(view, 1, [&](absl::StatusOr<RecognitionResult> r) {
        answered += r.ok() && r->known;
      });
    }
    release.set_value();
    EXPECT_EQ(batcher.counts().on_caller, 0u);
  }
  EXPECT_EQ(answered.load(), 51);
}

}  // namespace
}  // namespace objmem
