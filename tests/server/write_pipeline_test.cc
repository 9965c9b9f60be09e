// WritePipeline over a real SQLite store and an in-RAM memory: every
// acknowledged change is durable and visible, ids come from the memory's one
// allocator, and refusals come before anything is written.
#include "server/write_pipeline.h"

#include <gtest/gtest.h>

#include <future>
#include <set>
#include <thread>

#include "absl/strings/str_cat.h"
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
  TempDir dir;
  std::unique_ptr<storage::MemoryStore> store =
      *storage::MemoryStore::Open(dir.path());
  std::unique_ptr<PerceptualMemory> memory =
      *PerceptualMemory::Create(Options());
  ServerMetrics metrics{[] { return ServerMetrics::MemoryGauges{}; }};
};

absl::StatusOr<InstanceId> InsertAndWait(WritePipeline& pipeline,
                                         std::string label, ObjectView view) {
  std::promise<absl::StatusOr<InstanceId>> done;
  pipeline.Insert(std::move(label), std::move(view), Cloud(),
                  Provenance{"tester", 1, LearningEvent::kTeach},
                  [&](absl::StatusOr<InstanceId> id) { done.set_value(id); });
  return done.get_future().get();
}

TEST(WritePipelineTest, ConcurrentInsertsAreDurableAndVisible) {
  Fixture f;
  f.memory->ReserveIdsBelow(*f.store->NextInstanceId());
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
  // The allocator moves on from the store's high-water mark.
  EXPECT_EQ(f.memory->AllocateId(), *f.store->NextInstanceId());
}

TEST(WritePipelineTest, IdsContinueAfterDeletedOnes) {
  Fixture f;
  WritePipeline pipeline(*f.store, *f.memory, f.metrics);
  const InstanceId first = *InsertAndWait(pipeline, "cup", View(0.1f));
  const InstanceId second = *InsertAndWait(pipeline, "cup", View(0.2f));
  std::promise<absl::Status> deleted;
  pipeline.Delete(second, [&](absl::Status s) { deleted.set_value(s); });
  ASSERT_TRUE(deleted.get_future().get().ok());
  const InstanceId third = *InsertAndWait(pipeline, "cup", View(0.3f));
  EXPECT_LT(first, second);
  EXPECT_LT(second, third);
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
  std::promise<absl::Status> missing;
  pipeline.Delete(42, [&](absl::Status s) { missing.set_value(s); });
  EXPECT_EQ(missing.get_future().get().code(), absl::StatusCode::kNotFound);
  std::promise<absl::StatusOr<size_t>> unknown;
  pipeline.Forget("ghost",
                  [&](absl::StatusOr<size_t> n) { unknown.set_value(n); });
  EXPECT_EQ(unknown.get_future().get().status().code(),
            absl::StatusCode::kNotFound);
  EXPECT_TRUE(f.store->List({}, 0, 10)->empty());
  EXPECT_EQ(f.memory->size(), 0u);
}

TEST(WritePipelineTest, ForgetRemovesACategoryEverywhere) {
  Fixture f;
  WritePipeline pipeline(*f.store, *f.memory, f.metrics);
  ASSERT_TRUE(InsertAndWait(pipeline, "cup", View(0.1f)).ok());
  ASSERT_TRUE(InsertAndWait(pipeline, "cup", View(0.2f)).ok());
  ASSERT_TRUE(InsertAndWait(pipeline, "fork", View(0.3f)).ok());
  std::promise<absl::StatusOr<size_t>> forgotten;
  pipeline.Forget("cup",
                  [&](absl::StatusOr<size_t> n) { forgotten.set_value(n); });
  absl::StatusOr<size_t> count = forgotten.get_future().get();
  ASSERT_TRUE(count.ok());
  EXPECT_EQ(*count, 2u);
  EXPECT_EQ(f.memory->size(), 1u);
  EXPECT_EQ(f.store->List({"cup", ""}, 0, 10)->size(), 0u);
  EXPECT_EQ(f.store->List({"fork", ""}, 0, 10)->size(), 1u);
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

}  // namespace
}  // namespace objmem::server
