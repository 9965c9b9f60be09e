// WritePipeline over a real store and an in-RAM memory: every acknowledged
// change is durable and visible, ids and versions come from the store,
// refusals come before anything is written, a slow reader waiting for a
// version does not hold up commits, two pipelines sharing one PostgreSQL
// database (two replicas) end with the same memory, and LogFollower brings
// one replica's commits to the other. No gRPC: ThreadSanitizer runs these.
#include "server/write_pipeline.h"

#include <gtest/gtest.h>

#include <future>
#include <set>
#include <thread>

#include "absl/strings/str_cat.h"
#include "server/log_follower.h"
#include "storage/storage.h"
#include "tests/postgres_server.h"
#include "tests/test_data.h"

namespace objmem::server {
namespace {

using testing::TempDir;

RecognitionOptions Options() {
  RecognitionOptions options;
  options.shape.good.bins = 2;  // 12 values
  return options;
}

ObjectView View(float seed) {
  ObjectView view;
  view.shape.assign(12, seed);
  return view;
}

PointCloud Cloud() {
  PointCloud cloud;
  cloud.xyz = {0, 0, 0, 1, 1, 1};
  return cloud;
}

struct Fixture {
  explicit Fixture(std::string database = "", std::string replica_id = "") {
    storage::StorageLocation location;
    location.data_dir = dir.path();
    location.database = std::move(database);
    store = std::move(storage::OpenStorage(location, replica_id)->memory);
  }
  TempDir dir;
  std::unique_ptr<storage::MemoryStore> store;
  std::unique_ptr<PerceptualMemory> memory =
      *PerceptualMemory::Create(Options());
  ServerMetrics metrics{[] { return ServerMetrics::MemoryGauges{}; }};
};

absl::StatusOr<WritePipeline::Written> Write(WritePipeline& pipeline,
                                             std::string label,
                                             ObjectView view) {
  std::promise<absl::StatusOr<WritePipeline::Written>> done;
  pipeline.Insert(
      std::move(label), std::move(view), Cloud(),
      Provenance{"tester", 1, LearningEvent::kTeach}, storage::LocalOperator(),
      [&](absl::StatusOr<WritePipeline::Written> w) { done.set_value(w); });
  return done.get_future().get();
}

absl::StatusOr<InstanceId> InsertAndWait(WritePipeline& pipeline,
                                         std::string label, ObjectView view) {
  absl::StatusOr<WritePipeline::Written> written =
      Write(pipeline, std::move(label), std::move(view));
  if (!written.ok()) return written.status();
  return written->id;
}

absl::StatusOr<WritePipeline::Removed> DeleteAndWait(WritePipeline& pipeline,
                                                     InstanceId id) {
  std::promise<absl::StatusOr<WritePipeline::Removed>> done;
  pipeline.Delete(
      id, storage::LocalOperator(),
      [&](absl::StatusOr<WritePipeline::Removed> r) { done.set_value(r); });
  return done.get_future().get();
}

absl::StatusOr<WritePipeline::Removed> ForgetAndWait(WritePipeline& pipeline,
                                                     std::string label) {
  std::promise<absl::StatusOr<WritePipeline::Removed>> done;
  pipeline.Forget(
      std::move(label), storage::LocalOperator(),
      [&](absl::StatusOr<WritePipeline::Removed> r) { done.set_value(r); });
  return done.get_future().get();
}

TEST(WritePipelineTest, ConcurrentInsertsAreDurableAndVisible) {
  Fixture f;
  std::set<InstanceId> ids;
  {
    WritePipeline pipeline(*f.store, *f.memory, f.metrics);
    std::mutex mutex;
    std::vector<std::thread> robots;
    for (int r = 0; r < 4; ++r) {
      robots.emplace_back([&, r] {
        for (int i = 0; i < 25; ++i) {
          absl::StatusOr<InstanceId> id = InsertAndWait(
              pipeline, absl::StrCat("c", r), View(0.01f * (r * 25 + i)));
          ASSERT_TRUE(id.ok()) << id.status();
          // Acknowledged: the memory has it already.
          EXPECT_TRUE(f.memory->GetInstance(*id).ok());
          std::lock_guard lock(mutex);
          EXPECT_TRUE(ids.insert(*id).second) << "id " << *id << " twice";
        }
      });
    }
    for (std::thread& robot : robots) robot.join();
  }
  EXPECT_EQ(ids.size(), 100u);
  EXPECT_EQ(f.memory->size(), 100u);
  size_t stored = 0;
  ASSERT_TRUE(f.store
                  ->LoadInstances([&](Instance instance) {
                    EXPECT_TRUE(ids.contains(instance.id));
                    ++stored;
                    return absl::OkStatus();
                  })
                  .ok());
  EXPECT_EQ(stored, 100u);
}

TEST(WritePipelineTest, IdsContinueAfterDeletedOnes) {
  Fixture f;
  WritePipeline pipeline(*f.store, *f.memory, f.metrics);
  const InstanceId first = *InsertAndWait(pipeline, "cup", View(0.1f));
  const InstanceId second = *InsertAndWait(pipeline, "cup", View(0.2f));
  absl::StatusOr<WritePipeline::Removed> deleted =
      DeleteAndWait(pipeline, second);
  ASSERT_TRUE(deleted.ok());
  EXPECT_EQ(deleted->version, 3);
  EXPECT_EQ(pipeline.version().applied(), 3);
  const InstanceId third = *InsertAndWait(pipeline, "cup", View(0.3f));
  EXPECT_LT(first, second);
  EXPECT_LT(second, third);
}

absl::StatusOr<std::vector<WritePipeline::Written>> WriteAll(
    WritePipeline& pipeline, std::string label, std::vector<ObjectView> views) {
  std::vector<WritePipeline::NewView> group;
  for (ObjectView& view : views) group.push_back({std::move(view), Cloud()});
  std::promise<absl::StatusOr<std::vector<WritePipeline::Written>>> done;
  pipeline.InsertAll(
      std::move(label), std::move(group),
      Provenance{"tester", 1, LearningEvent::kCorrect},
      storage::LocalOperator(),
      [&](absl::StatusOr<std::vector<WritePipeline::Written>> w) {
        done.set_value(std::move(w));
      });
  return done.get_future().get();
}

TEST(WritePipelineTest, AGroupIsStoredWholeOrNotAtAll) {
  Fixture f;
  WritePipeline pipeline(*f.store, *f.memory, f.metrics);
  absl::StatusOr<std::vector<WritePipeline::Written>> group =
      WriteAll(pipeline, "mug", {View(0.1f), View(0.2f), View(0.3f)});
  ASSERT_TRUE(group.ok()) << group.status();
  ASSERT_EQ(group->size(), 3u);
  EXPECT_LT((*group)[0].id, (*group)[1].id);
  EXPECT_LT((*group)[1].id, (*group)[2].id);
  EXPECT_EQ(pipeline.version().applied(), (*group)[2].version);
  EXPECT_EQ(f.memory->size(), 3u);
  // One bad view refuses the group before anything is written.
  ObjectView short_view;
  short_view.shape.assign(5, 0.f);
  EXPECT_EQ(WriteAll(pipeline, "mug", {View(0.4f), short_view}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(WriteAll(pipeline, "", {View(0.4f)}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(WriteAll(pipeline, "mug", {}).status().code(),
            absl::StatusCode::kInvalidArgument);
  std::vector<ObjectView> many(WritePipeline::kMaxInsertGroup + 1, View(0.5f));
  absl::Status too_many = WriteAll(pipeline, "mug", many).status();
  EXPECT_NE(too_many.message().find("it must be 1 to 512"), std::string::npos)
      << too_many;
  EXPECT_EQ(f.memory->size(), 3u);
  size_t stored = 0;
  ASSERT_TRUE(f.store
                  ->LoadInstances([&](Instance instance) {
                    EXPECT_EQ(instance.label, "mug");
                    EXPECT_EQ(instance.provenance.event,
                              LearningEvent::kCorrect);
                    ++stored;
                    return absl::OkStatus();
                  })
                  .ok());
  EXPECT_EQ(stored, 3u);
  // After Stop, the whole group is refused.
  pipeline.Stop();
  EXPECT_EQ(WriteAll(pipeline, "mug", {View(0.6f)}).status().code(),
            absl::StatusCode::kUnavailable);
}

TEST(WritePipelineTest, RefusalsWriteNothing) {
  Fixture f;
  WritePipeline pipeline(*f.store, *f.memory, f.metrics);
  absl::StatusOr<InstanceId> bad_label = InsertAndWait(pipeline, "", View(0));
  EXPECT_EQ(bad_label.status().code(), absl::StatusCode::kInvalidArgument);
  ObjectView short_view;
  short_view.shape.assign(5, 0.f);
  absl::StatusOr<InstanceId> bad_view =
      InsertAndWait(pipeline, "cup", short_view);
  EXPECT_EQ(bad_view.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(DeleteAndWait(pipeline, 42).status().code(),
            absl::StatusCode::kNotFound);
  EXPECT_EQ(ForgetAndWait(pipeline, "ghost").status().code(),
            absl::StatusCode::kNotFound);
  EXPECT_EQ(pipeline.version().applied(), 0);
  EXPECT_TRUE(f.store->List({}, 0, 10)->empty());
  EXPECT_EQ(f.memory->size(), 0u);
}

TEST(WritePipelineTest, ForgetRemovesACategoryEverywhere) {
  Fixture f;
  WritePipeline pipeline(*f.store, *f.memory, f.metrics);
  ASSERT_TRUE(InsertAndWait(pipeline, "cup", View(0.1f)).ok());
  ASSERT_TRUE(InsertAndWait(pipeline, "cup", View(0.2f)).ok());
  ASSERT_TRUE(InsertAndWait(pipeline, "fork", View(0.3f)).ok());
  absl::StatusOr<WritePipeline::Removed> forgotten =
      ForgetAndWait(pipeline, "cup");
  ASSERT_TRUE(forgotten.ok());
  EXPECT_EQ(forgotten->count, 2u);
  EXPECT_EQ(forgotten->version, 4);
  EXPECT_EQ(f.memory->size(), 1u);
  EXPECT_EQ(f.store->List({"cup", "", 0}, 0, 10)->size(), 0u);
  EXPECT_EQ(f.store->List({"fork", "", 0}, 0, 10)->size(), 1u);
}

// A read waiting for a version (a Recognize with min_memory_version) runs
// off the writer's thread: while it is still busy, the next commit is
// acknowledged. (When waiters ran on the writer's thread, this waiter held
// the second commit back until its own wait ran out, and then saw none: its
// 60 s only turn that into a failure instead of a hang.)
TEST(WritePipelineTest, ASlowWaiterDoesNotDelayTheNextCommit) {
  // Declared before the pipeline, whose version's thread runs the waiter.
  std::promise<void> second_acknowledged;
  std::shared_future<void> second = second_acknowledged.get_future().share();
  std::promise<bool> waiter_saw_second;
  Fixture f;
  WritePipeline pipeline(*f.store, *f.memory, f.metrics);
  pipeline.version().WhenApplied(
      1, std::chrono::steady_clock::now() + std::chrono::seconds(60),
      [&](absl::Status status) {
        EXPECT_TRUE(status.ok()) << status;
        waiter_saw_second.set_value(second.wait_for(std::chrono::seconds(60)) ==
                                    std::future_status::ready);
      });
  ASSERT_TRUE(Write(pipeline, "cup", View(0.1f)).ok());
  absl::StatusOr<WritePipeline::Written> next =
      Write(pipeline, "cup", View(0.2f));
  ASSERT_TRUE(next.ok()) << next.status();
  EXPECT_EQ(next->version, 2);
  second_acknowledged.set_value();
  EXPECT_TRUE(waiter_saw_second.get_future().get());
}

TEST(WritePipelineTest, AfterStopChangesAreUnavailable) {
  Fixture f;
  WritePipeline pipeline(*f.store, *f.memory, f.metrics);
  ASSERT_TRUE(InsertAndWait(pipeline, "cup", View(0.1f)).ok());
  pipeline.Stop();
  absl::StatusOr<InstanceId> late = InsertAndWait(pipeline, "cup", View(0.2f));
  EXPECT_EQ(late.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_EQ(f.store->List({}, 0, 10)->size(), 1u);
}

// Two replicas' pipelines on one PostgreSQL database: each answers its own
// writes at once, applies the other's in log order when told to catch up,
// and both end with the same instances, whatever interleaving.
TEST(WritePipelineTest, TwoReplicasConvergeThroughTheLog) {
  OBJMEM_START_POSTGRES(postgres);
  const std::string uri = postgres->Uri();
  Fixture a(uri, "replica-a"), b(uri, "replica-b");
  ASSERT_NE(a.store, nullptr);
  ASSERT_NE(b.store, nullptr);
  WritePipeline left(*a.store, *a.memory, a.metrics);
  WritePipeline right(*b.store, *b.memory, b.metrics);
  std::vector<std::thread> robots;
  for (int r = 0; r < 4; ++r) {
    robots.emplace_back([&, r] {
      WritePipeline& pipeline = r % 2 ? right : left;
      PerceptualMemory& memory = r % 2 ? *b.memory : *a.memory;
      for (int i = 0; i < 30; ++i) {
        absl::StatusOr<WritePipeline::Written> written =
            Write(pipeline, absl::StrCat("c", i % 3), View(0.01f * i + r));
        ASSERT_TRUE(written.ok()) << written.status();
        // Read-your-writes on the replica that took the write.
        EXPECT_TRUE(memory.GetInstance(written->id).ok());
        EXPECT_GE(pipeline.version().applied(), written->version);
      }
    });
  }
  for (std::thread& robot : robots) robot.join();
  // A forget through one replica removes the other's instances too.
  absl::StatusOr<WritePipeline::Removed> forgotten = ForgetAndWait(left, "c0");
  ASSERT_TRUE(forgotten.ok()) << forgotten.status();
  EXPECT_EQ(forgotten->count, 40u);
  ASSERT_TRUE(left.CatchUpAndWait().ok());
  ASSERT_TRUE(right.CatchUpAndWait().ok());
  EXPECT_EQ(left.version().applied(), 121);
  EXPECT_EQ(right.version().applied(), 121);
  ASSERT_EQ(a.memory->size(), 80u);
  ASSERT_EQ(b.memory->size(), 80u);
  for (const CategorySummary& category : a.memory->Categories()) {
    EXPECT_NE(category.name, "c0");
  }
  absl::StatusOr<std::vector<storage::InstanceRecord>> all =
      a.store->List({}, 0, 1000);
  ASSERT_TRUE(all.ok());
  for (const storage::InstanceRecord& record : *all) {
    absl::StatusOr<Instance> mine = a.memory->GetInstance(record.id);
    absl::StatusOr<Instance> theirs = b.memory->GetInstance(record.id);
    ASSERT_TRUE(mine.ok() && theirs.ok()) << record.id;
    EXPECT_EQ(mine->label, theirs->label);
    EXPECT_EQ(mine->view.shape, theirs->view.shape);
  }
}

// The follower applies another replica's commits by itself, woken by each
// commit's notification (its poll is a minute here, so nothing else could
// bring them), and stops promptly.
TEST(LogFollowerTest, AppliesAnotherReplicasCommitsWhenNotified) {
  OBJMEM_START_POSTGRES(postgres);
  const std::string uri = postgres->Uri();
  Fixture a(uri, "replica-a"), b(uri, "replica-b");
  WritePipeline left(*a.store, *a.memory, a.metrics);
  WritePipeline right(*b.store, *b.memory, b.metrics);
  LogFollower follower(
      *b.store, right,
      {std::chrono::milliseconds(100), std::chrono::minutes(1)});
  for (int i = 0; i < 20; ++i) {
    absl::StatusOr<WritePipeline::Written> written =
        Write(left, "cup", View(0.01f * i));
    ASSERT_TRUE(written.ok()) << written.status();
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::seconds(5);
    // The instance is in the memory a moment before the applied version
    // says so (it is applied, then published): wait for both.
    while ((!b.memory->GetInstance(written->id).ok() ||
            right.version().applied() < written->version) &&
           std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ASSERT_TRUE(b.memory->GetInstance(written->id).ok()) << i;
    EXPECT_GE(right.version().applied(), written->version);
  }
  // Stop wakes the follower from its wait for the store's notices (a minute
  // here): were it to sleep on, Stop would not return within it.
  std::future<void> stopped =
      std::async(std::launch::async, [&] { follower.Stop(); });
  ASSERT_EQ(stopped.wait_for(std::chrono::seconds(30)),
            std::future_status::ready)
      << "Stop waited for the follower's poll";
  // Stopped: a later commit stays unapplied there until asked for.
  absl::StatusOr<WritePipeline::Written> late = Write(left, "cup", View(0.9f));
  ASSERT_TRUE(late.ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_FALSE(b.memory->GetInstance(late->id).ok());
  ASSERT_TRUE(right.CatchUpAndWait().ok());
  EXPECT_TRUE(b.memory->GetInstance(late->id).ok());
}

}  // namespace
}  // namespace objmem::server
