#include "memory/perceptual_memory.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <random>
#include <thread>

#include "absl/strings/str_cat.h"
#include "recognition/color_descriptor.h"
#include "recognition/shape_descriptor.h"
#include "recognition/weighted_distance.h"
#include "tests/test_data.h"

namespace objmem {
namespace {

// A 2-bin GOOD memory has 12-value shapes: views here are synthetic.
RecognitionOptions SmallOptions() {
  RecognitionOptions options;
  options.shape.good.bins = 2;
  return options;
}

ObjectView ViewAt(float position) {
  ObjectView view;
  view.shape.assign(12, 0.0f);
  view.shape[0] = position;
  return view;
}

Provenance By(std::string robot) {
  return Provenance{std::move(robot), 1000, {}};
}

std::unique_ptr<PerceptualMemory> NewMemory(
    RecognitionOptions options = SmallOptions()) {
  absl::StatusOr<std::unique_ptr<PerceptualMemory>> memory =
      PerceptualMemory::Create(options);
  EXPECT_TRUE(memory.ok()) << memory.status();
  return *std::move(memory);
}

TEST(PerceptualMemoryTest, EmptyMemoryAnswersUnknown) {
  auto memory = NewMemory();
  absl::StatusOr<RecognitionResult> result = memory->Recognize(ViewAt(0), 3);
  ASSERT_TRUE(result.ok());
  EXPECT_FALSE(result->known);
  EXPECT_TRUE(result->label.empty());
  EXPECT_TRUE(result->neighbours.empty());
}

TEST(PerceptualMemoryTest, RecognizesTheNearestInstanceWithTopK) {
  auto memory = NewMemory();
  const InstanceId cup = *memory->Teach("cup", ViewAt(0.0f), By("r1"));
  const InstanceId fork = *memory->Teach("fork", ViewAt(1.0f), By("r1"));
  const InstanceId mug = *memory->Teach("mug", ViewAt(0.3f), By("r2"));
  EXPECT_EQ(fork, cup + 1);
  absl::StatusOr<RecognitionResult> result = memory->Recognize(ViewAt(0.2f), 2);
  ASSERT_TRUE(result.ok());
  EXPECT_TRUE(result->known);
  EXPECT_EQ(result->label, "mug");
  EXPECT_NEAR(result->distance, 0.1f, 1e-6);
  ASSERT_EQ(result->neighbours.size(), 2u);
  EXPECT_EQ(result->neighbours[0].id, mug);
  EXPECT_EQ(result->neighbours[1].id, cup);
  EXPECT_NEAR(result->neighbours[1].distance, 0.2f, 1e-6);
  // k larger than the memory returns every instance.
  EXPECT_EQ(memory->Recognize(ViewAt(0.2f), 10)->neighbours.size(), 3u);
}

TEST(PerceptualMemoryTest, UnknownAboveTheThreshold) {
  RecognitionOptions options = SmallOptions();
  options.unknown_threshold = 0.5f;
  auto memory = NewMemory(options);
  ASSERT_TRUE(memory->Teach("cup", ViewAt(0.0f), By("r")).ok());
  EXPECT_TRUE(memory->Recognize(ViewAt(0.4f), 1)->known);
  absl::StatusOr<RecognitionResult> far = memory->Recognize(ViewAt(0.9f), 1);
  EXPECT_FALSE(far->known);
  EXPECT_TRUE(far->label.empty());
  EXPECT_EQ(far->neighbours.size(), 1u);  // still reported
}

// Validate answers what Teach would, without storing anything: a caller
// checks before it persists.
TEST(PerceptualMemoryTest, ValidateRefusesWhatTeachRefusesAndStoresNothing) {
  auto memory = NewMemory();
  EXPECT_TRUE(memory->Validate("cup", ViewAt(1)).ok());
  ObjectView short_view = ViewAt(1);
  short_view.shape.pop_back();
  ObjectView not_finite = ViewAt(1);
  not_finite.shape[3] = std::numeric_limits<float>::quiet_NaN();
  const struct {
    std::string label;
    ObjectView view;
    std::string message;
  } refused[] = {
      {"", ViewAt(1), "label"},
      {"cup", short_view, "view.shape has 11 values"},
      {"cup", not_finite, "non-finite"},
  };
  for (const auto& c : refused) {
    const absl::Status validated = memory->Validate(c.label, c.view);
    EXPECT_EQ(validated.code(), absl::StatusCode::kInvalidArgument)
        << c.message;
    EXPECT_NE(validated.message().find(c.message), std::string::npos)
        << validated;
    const absl::Status taught =
        memory->Teach(c.label, c.view, By("w")).status();
    EXPECT_EQ(taught, validated);
  }
  EXPECT_EQ(memory->size(), 0u);
}

// Every position of a view is checked, whatever the vector lanes it falls
// in, and the extremes of the finite floats pass.
TEST(PerceptualMemoryTest, RefusesANonFiniteValueAnywhere) {
  auto memory = NewMemory();
  const size_t dimension = ViewAt(1).shape.size();
  for (size_t i = 0; i < dimension; ++i) {
    for (float bad : {std::numeric_limits<float>::infinity(),
                      -std::numeric_limits<float>::infinity(),
                      std::numeric_limits<float>::quiet_NaN(),
                      -std::numeric_limits<float>::signaling_NaN()}) {
      ObjectView view = ViewAt(1);
      view.shape[i] = bad;
      const absl::Status validated = memory->Validate("cup", view);
      EXPECT_EQ(validated.code(), absl::StatusCode::kInvalidArgument)
          << i << " " << bad;
    }
    for (float fine : {std::numeric_limits<float>::max(),
                       std::numeric_limits<float>::denorm_min(), -0.0f}) {
      ObjectView view = ViewAt(1);
      view.shape[i] = fine;
      EXPECT_TRUE(memory->Validate("cup", view).ok()) << i << " " << fine;
    }
  }
  EXPECT_EQ(memory->size(), 0u);
}

TEST(PerceptualMemoryTest, RecordsProvenance) {
  auto memory = NewMemory();
  const InstanceId taught = *memory->Teach("cup", ViewAt(0), By("alpha"));
  const InstanceId corrected = *memory->Correct("cup", ViewAt(1), By("beta"));
  absl::StatusOr<Instance> a = memory->GetInstance(taught);
  absl::StatusOr<Instance> b = memory->GetInstance(corrected);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->provenance.robot_id, "alpha");
  EXPECT_EQ(a->provenance.event, LearningEvent::kTeach);
  EXPECT_EQ(b->provenance.robot_id, "beta");
  EXPECT_EQ(b->provenance.event, LearningEvent::kCorrect);
  EXPECT_EQ(b->provenance.unix_micros, 1000);
  EXPECT_EQ(b->view.shape, ViewAt(1).shape);
}

TEST(PerceptualMemoryTest, DeleteAndForget) {
  auto memory = NewMemory();
  const InstanceId a = *memory->Teach("cup", ViewAt(0), By("r"));
  const InstanceId b = *memory->Teach("cup", ViewAt(1), By("r"));
  const InstanceId c = *memory->Teach("fork", ViewAt(5), By("r"));
  ASSERT_TRUE(memory->DeleteInstance(a).ok());
  EXPECT_EQ(memory->DeleteInstance(a).code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(memory->GetInstance(a).status().code(),
            absl::StatusCode::kNotFound);
  // The moved row keeps its identity.
  EXPECT_EQ(memory->GetInstance(c)->label, "fork");
  EXPECT_EQ(memory->GetInstance(b)->view.shape[0], 1.0f);
  EXPECT_EQ(memory->Recognize(ViewAt(0), 1)->neighbours[0].id, b);

  ASSERT_EQ(*memory->ForgetCategory("cup"), 1u);
  EXPECT_EQ(memory->ForgetCategory("cup").status().code(),
            absl::StatusCode::kNotFound);
  ASSERT_EQ(memory->Categories().size(), 1u);
  EXPECT_EQ(memory->Categories()[0].name, "fork");
  EXPECT_EQ(memory->Recognize(ViewAt(0), 1)->label, "fork");
  // Ids are never reused.
  EXPECT_GT(*memory->Teach("cup", ViewAt(0), By("r")), c);
}

TEST(PerceptualMemoryTest, CategoriesCountInstances) {
  auto memory = NewMemory();
  for (int i = 0; i < 3; ++i)
    ASSERT_TRUE(memory->Teach("spoon", ViewAt(i), By("r")).ok());
  ASSERT_TRUE(memory->Teach("bowl", ViewAt(9), By("r")).ok());
  const std::vector<CategorySummary> categories = memory->Categories();
  ASSERT_EQ(categories.size(), 2u);
  EXPECT_EQ(categories[0].name, "bowl");
  EXPECT_EQ(categories[0].instance_count, 1u);
  EXPECT_EQ(categories[1].instance_count, 3u);
  EXPECT_EQ(memory->size(), 4u);
}

TEST(PerceptualMemoryTest, CategoriesNameTheRobotsThatTaughtThem) {
  auto memory = NewMemory();
  const InstanceId first = *memory->Teach("spoon", ViewAt(0), By("r2"));
  ASSERT_TRUE(memory->Teach("spoon", ViewAt(1), By("r1")).ok());
  ASSERT_TRUE(memory->Correct("spoon", ViewAt(2), By("r1")).ok());
  ASSERT_TRUE(memory->Teach("bowl", ViewAt(9), By("r3")).ok());
  std::vector<CategorySummary> categories = memory->Categories();
  ASSERT_EQ(categories.size(), 2u);
  EXPECT_EQ(categories[0].robots, std::vector<std::string>{"r3"});
  EXPECT_EQ(categories[1].robots, (std::vector<std::string>{"r1", "r2"}));
  // A robot whose last instance of the category goes is no longer named.
  ASSERT_TRUE(memory->DeleteInstance(first).ok());
  categories = memory->Categories();
  EXPECT_EQ(categories[1].robots, std::vector<std::string>{"r1"});
  ASSERT_TRUE(memory->ForgetCategory("spoon").ok());
  ASSERT_TRUE(memory->Teach("spoon", ViewAt(3), By("r4")).ok());
  categories = memory->Categories();
  EXPECT_EQ(categories[1].robots, std::vector<std::string>{"r4"});
}

TEST(PerceptualMemoryTest, InsertKeepsIdsAndRejectsDuplicates) {
  auto memory = NewMemory();
  Instance instance{42, "cup", ViewAt(0), By("r")};
  ASSERT_TRUE(memory->Insert({&instance, 1}).ok());
  EXPECT_EQ(memory->Insert({&instance, 1}).code(),
            absl::StatusCode::kAlreadyExists);
  instance.id = 0;
  EXPECT_EQ(memory->Insert({&instance, 1}).code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(*memory->Teach("cup", ViewAt(1), By("r")), 43);
}

// The service's default descriptors (both byte indexes), with random values.
std::vector<Instance> RandomInstances(const RecognitionOptions& options,
                                      size_t count, InstanceId first_id) {
  std::mt19937 rng(static_cast<uint32_t>(first_id));
  std::uniform_real_distribution<float> value(0.0f, 0.2f);
  std::vector<Instance> instances;
  for (size_t i = 0; i < count; ++i) {
    Instance instance{first_id + static_cast<InstanceId>(i),
                      absl::StrCat("c", i % 7),
                      {},
                      By(absl::StrCat("r", i % 3))};
    instance.view.shape.resize(ShapeDescriptorSize(options.shape));
    instance.view.color.resize(ColorDescriptorSize(options.color));
    for (float& v : instance.view.shape) v = value(rng);
    for (float& v : instance.view.color) v = value(rng);
    instances.push_back(std::move(instance));
  }
  return instances;
}

// A batch is copied and quantized on every core: the memory it makes equals
// one made an instance at a time, and a batch with a bad instance anywhere
// is refused whole, naming it.
TEST(PerceptualMemoryTest, ABatchInsertEqualsOneAtATimeAndIsAllOrNone) {
  const RecognitionOptions options = ServiceDefaultRecognitionOptions();
  const std::vector<Instance> instances = RandomInstances(options, 500, 10);
  auto batched = NewMemory(options);
  auto single = NewMemory(options);
  batched->BeginBulkInsert();
  ASSERT_TRUE(batched->Insert({instances.data(), 300}).ok());
  ASSERT_TRUE(batched->Insert({instances.data() + 300, 200}).ok());
  batched->EndBulkInsert();
  single->BeginBulkInsert();
  for (const Instance& instance : instances) {
    ASSERT_TRUE(single->Insert({&instance, 1}).ok());
  }
  single->EndBulkInsert();
  // Outside a bulk load, each row of the batch joins the balls as it would
  // alone.
  auto grown = NewMemory(options);
  ASSERT_TRUE(grown->Insert(instances).ok());
  EXPECT_EQ(batched->size(), 500u);
  EXPECT_EQ(batched->DescriptorBytes(), single->DescriptorBytes());
  for (const Instance& query : RandomInstances(options, 20, 1000)) {
    absl::StatusOr<RecognitionResult> want = single->Recognize(query.view, 10);
    ASSERT_TRUE(want.ok());
    for (const PerceptualMemory* memory : {batched.get(), grown.get()}) {
      absl::StatusOr<RecognitionResult> got = memory->Recognize(query.view, 10);
      ASSERT_TRUE(got.ok());
      ASSERT_EQ(got->neighbours.size(), want->neighbours.size());
      for (size_t k = 0; k < got->neighbours.size(); ++k) {
        EXPECT_EQ(got->neighbours[k].id, want->neighbours[k].id);
        EXPECT_EQ(got->neighbours[k].distance, want->neighbours[k].distance);
      }
    }
  }
  absl::StatusOr<Instance> stored = batched->GetInstance(400);
  ASSERT_TRUE(stored.ok());
  EXPECT_EQ(stored->view.shape, instances[390].view.shape);
  EXPECT_EQ(stored->view.color, instances[390].view.color);
  EXPECT_EQ(stored->provenance.robot_id, instances[390].provenance.robot_id);

  std::vector<Instance> more = RandomInstances(options, 100, 600);
  more[70].view.shape.pop_back();
  absl::Status refused = batched->Insert(more);
  EXPECT_EQ(refused.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(refused.message().find("instance 670: view.shape has 674 values"),
            std::string::npos)
      << refused;
  more[70] = RandomInstances(options, 1, 670)[0];
  more[99].id = 650;
  EXPECT_EQ(batched->Insert(more).message(), "instance 650 comes twice");
  more[99].id = 42;
  EXPECT_EQ(batched->Insert(more).message(), "instance 42 already exists");
  EXPECT_EQ(batched->size(), 500u);
  EXPECT_FALSE(batched->GetInstance(600).ok());
}

// Views as GOOD and the colour histogram describe them, counts over each
// projection's points: the memory keeps them in less than half of their
// floats' 4,748 bytes a row, loaded on every core, and gives each back
// bit for bit; its answers are a brute force's over the floats.
TEST(PerceptualMemoryTest, CountsAreKeptInAFractionOfTheirFloats) {
  const RecognitionOptions options = ServiceDefaultRecognitionOptions();
  // 4,032 rows fill the first six blocks of every RowBlocks exactly.
  constexpr size_t kRows = 4032;
  std::vector<Instance> instances = RandomInstances(options, kRows, 1);
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  for (Instance& instance : instances) {
    // Each value a count over its part's total, of about 300 to 3,000
    // points: the points spread over the cells as the random values weigh
    // them, each cell's share rounded up or down at random (sampling each
    // point's cell took most of this test's time under the sanitizers).
    const auto counts = [&](std::span<float> part) {
      const int points = 300 + static_cast<int>(rng() % 2700);
      const float weight = std::accumulate(part.begin(), part.end(), 0.0f);
      std::vector<int> k(part.size());
      int total = 0;
      for (size_t i = 0; i < part.size(); ++i) {
        k[i] = static_cast<int>(part[i] / weight * points + unit(rng));
        total += k[i];
      }
      for (size_t i = 0; i < part.size(); ++i) {
        part[i] = static_cast<float>(k[i]) / static_cast<float>(total);
      }
    };
    for (size_t p = 0; p < 3; ++p) {
      counts(std::span<float>(instance.view.shape).subspan(p * 225, 225));
    }
    counts(instance.view.color);
  }
  auto memory = NewMemory(options);
  memory->BeginBulkInsert();
  ASSERT_TRUE(memory->Insert(instances).ok());
  memory->EndBulkInsert();
  const size_t per_row = memory->DescriptorBytes() / instances.size();
  // Less than half of what the floats alone took (the balls included).
  EXPECT_LT(per_row, (675 + 512) * sizeof(float) / 2) << per_row;
  // The same rows as arbitrary floats keep the floats.
  auto floats = NewMemory(options);
  ASSERT_TRUE(floats->Insert(RandomInstances(options, kRows, 1)).ok());
  EXPECT_GT(floats->DescriptorBytes() / kRows, (675 + 512) * sizeof(float));
  for (int deleted = 0; deleted < 500; ++deleted) {
    ASSERT_TRUE(memory->DeleteInstance(1 + deleted * 3).ok());
  }
  for (size_t i = 0; i < instances.size(); ++i) {
    absl::StatusOr<Instance> stored = memory->GetInstance(instances[i].id);
    if (i % 3 == 0 && i < 1500) {
      EXPECT_FALSE(stored.ok());
      continue;
    }
    ASSERT_TRUE(stored.ok()) << i;
    ASSERT_EQ(stored->view.shape.size(), 675u);
    ASSERT_EQ(stored->view.color.size(), 512u);
    EXPECT_EQ(std::memcmp(stored->view.shape.data(),
                          instances[i].view.shape.data(), 675 * 4),
              0)
        << i;
    EXPECT_EQ(std::memcmp(stored->view.color.data(),
                          instances[i].view.color.data(), 512 * 4),
              0)
        << i;
  }
  for (int q = 0; q < 10; ++q) {
    const ObjectView& view = instances[100 * q + 1].view;
    absl::StatusOr<RecognitionResult> got = memory->Recognize(view, 5);
    ASSERT_TRUE(got.ok());
    std::vector<float> brute;
    for (size_t i = 0; i < instances.size(); ++i) {
      if (i % 3 == 0 && i < 1500) continue;
      brute.push_back(WeightedDistance(view.shape, view.color,
                                       instances[i].view.shape,
                                       instances[i].view.color, options));
    }
    std::sort(brute.begin(), brute.end());
    ASSERT_EQ(got->neighbours.size(), 5u);
    for (size_t k = 0; k < 5; ++k) {
      EXPECT_EQ(got->neighbours[k].distance, brute[k]) << q << " " << k;
    }
  }
}

// A bulk load past one piece of 16,384 rows: the grouping's estimates (the
// byte codes' sums, shape and histogram) run on the WorkerPool's threads,
// and the balls they choose answer as a brute force does.
TEST(PerceptualMemoryTest, ABulkLoadGroupedByTheCodesAnswersExactly) {
  RecognitionOptions options;
  options.shape.good.bins = 8;  // 192 values
  options.color =
      ColorOptions{ColorSpace::kHsv, ColorModel::kHistogram, {4, 4, 4}};
  options.color_weight = 0.9f;
  const std::vector<Instance> instances = RandomInstances(options, 20000, 1);
  auto memory = NewMemory(options);
  memory->BeginBulkInsert();
  ASSERT_TRUE(memory->Insert(instances).ok());
  memory->EndBulkInsert();
  EXPECT_GT(memory->Balls().balls, 20000u / 142);
  for (const Instance& query : RandomInstances(options, 8, 30000)) {
    std::vector<float> brute;
    for (const Instance& stored : instances) {
      brute.push_back(WeightedDistance(query.view.shape, query.view.color,
                                       stored.view.shape, stored.view.color,
                                       options));
    }
    std::sort(brute.begin(), brute.end());
    absl::StatusOr<RecognitionResult> got = memory->Recognize(query.view, 5);
    ASSERT_TRUE(got.ok());
    ASSERT_EQ(got->neighbours.size(), 5u);
    for (size_t k = 0; k < 5; ++k) {
      EXPECT_EQ(got->neighbours[k].distance, brute[k]) << query.id << " " << k;
    }
  }
}

// A bulk load numbers its rows anew, in the balls' order, so that a
// search reads neighbouring rows. Every instance keeps its label,
// provenance and values; writes after the load work; and ties go to the
// earlier-stored instance, the smaller id, however the rows were loaded
// (here newest first, so that rows and ids run opposite ways, with every
// view stored twice).
TEST(PerceptualMemoryTest, ABulkLoadRenumbersTheRowsAndKeepsEveryInstance) {
  const RecognitionOptions options = ServiceDefaultRecognitionOptions();
  constexpr size_t kRows = 3000;
  std::vector<Instance> instances = RandomInstances(options, kRows, 1);
  for (size_t i = 0; i < kRows; ++i) {
    instances[i].id = static_cast<InstanceId>(kRows - i);
    instances[i].provenance.unix_micros = 1000 + static_cast<int64_t>(i);
    instances[i].provenance.event =
        i % 2 == 0 ? LearningEvent::kTeach : LearningEvent::kCorrect;
    if (i >= kRows / 2) instances[i].view = instances[i - kRows / 2].view;
  }
  auto memory = NewMemory(options);
  memory->BeginBulkInsert();
  ASSERT_TRUE(memory->Insert(instances).ok());
  memory->EndBulkInsert();
  ASSERT_GT(memory->Balls().balls, 10u);
  for (const Instance& want : instances) {
    absl::StatusOr<Instance> got = memory->GetInstance(want.id);
    ASSERT_TRUE(got.ok()) << want.id;
    EXPECT_EQ(got->label, want.label) << want.id;
    EXPECT_EQ(got->view.shape, want.view.shape) << want.id;
    EXPECT_EQ(got->view.color, want.view.color) << want.id;
    EXPECT_EQ(got->provenance.robot_id, want.provenance.robot_id) << want.id;
    EXPECT_EQ(got->provenance.unix_micros, want.provenance.unix_micros);
    EXPECT_EQ(got->provenance.event, want.provenance.event) << want.id;
  }
  std::map<InstanceId, const Instance*> live;
  for (const Instance& instance : instances) live[instance.id] = &instance;
  for (InstanceId id = 7; id <= static_cast<InstanceId>(kRows); id += 11) {
    ASSERT_TRUE(memory->DeleteInstance(id).ok()) << id;
    live.erase(id);
  }
  const std::vector<Instance> more = RandomInstances(options, 50, 5000);
  ASSERT_TRUE(memory->Insert(more).ok());
  for (const Instance& instance : more) live[instance.id] = &instance;
  ASSERT_EQ(memory->size(), live.size());
  for (size_t q = 0; q < 20; ++q) {
    const ObjectView& view = instances[q * 71].view;
    std::vector<std::pair<float, InstanceId>> brute;
    for (const auto& [id, instance] : live) {
      brute.emplace_back(
          WeightedDistance(view.shape, view.color, instance->view.shape,
                           instance->view.color, options),
          id);
    }
    std::sort(brute.begin(), brute.end());  // by distance, then id
    absl::StatusOr<RecognitionResult> got = memory->Recognize(view, 10);
    ASSERT_TRUE(got.ok());
    ASSERT_EQ(got->neighbours.size(), 10u);
    for (size_t k = 0; k < 10; ++k) {
      EXPECT_EQ(got->neighbours[k].id, brute[k].second) << q << " " << k;
      EXPECT_EQ(got->neighbours[k].distance, brute[k].first) << q << " " << k;
    }
  }
}

TEST(PerceptualMemoryTest, BadLabelsAreRejected) {
  auto memory = NewMemory();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"", "empty"},
      {std::string(129, 'a'), "129 bytes"},
      {"caf\xC3", "UTF-8"},
      {"\xC0\xAF", "UTF-8"},      // overlong '/'
      {"\xED\xA0\x80", "UTF-8"},  // surrogate
      {"a\nb", "control"},
  };
  for (const auto& [label, needle] : cases) {
    absl::StatusOr<InstanceId> id = memory->Teach(label, ViewAt(0), By("r"));
    EXPECT_EQ(id.status().code(), absl::StatusCode::kInvalidArgument) << needle;
    EXPECT_NE(id.status().message().find(needle), std::string::npos)
        << id.status();
  }
  EXPECT_TRUE(memory->Teach(std::string(128, 'a'), ViewAt(0), By("r")).ok());
  EXPECT_TRUE(memory->Teach("tasse à café ☕", ViewAt(0), By("r")).ok());
  EXPECT_EQ(memory->size(), 2u);
}

TEST(PerceptualMemoryTest, BadViewsAndTopKAreRejected) {
  auto memory = NewMemory();
  ObjectView short_view = ViewAt(0);
  short_view.shape.pop_back();
  EXPECT_EQ(memory->Teach("cup", short_view, By("r")).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(memory->Recognize(short_view, 1).status().code(),
            absl::StatusCode::kInvalidArgument);
  ObjectView nan_view = ViewAt(std::nanf(""));
  EXPECT_EQ(memory->Teach("cup", nan_view, By("r")).status().code(),
            absl::StatusCode::kInvalidArgument);
  for (int k : {0, -1, kMaxNeighbours + 1}) {
    absl::StatusOr<RecognitionResult> result = memory->Recognize(ViewAt(0), k);
    EXPECT_EQ(result.status().code(), absl::StatusCode::kInvalidArgument) << k;
    EXPECT_NE(result.status().message().find("top_k"), std::string::npos);
  }
  EXPECT_EQ(memory->size(), 0u);
}

// An OBJMEM_SIMD the scans do not know is refused, not silently replaced by
// another kernel.
TEST(PerceptualMemoryTest, AnUnknownSimdLevelIsRefused) {
  const char* before = std::getenv("OBJMEM_SIMD");
  const std::optional<std::string> saved =
      before ? std::optional<std::string>(before) : std::nullopt;
  ::setenv("OBJMEM_SIMD", "avx512", 1);
  const absl::Status refused = PerceptualMemory::Create({}).status();
  ::setenv("OBJMEM_SIMD", "portable", 1);
  const bool pinned_ok = PerceptualMemory::Create({}).ok();
  if (saved) {
    ::setenv("OBJMEM_SIMD", saved->c_str(), 1);
  } else {
    ::unsetenv("OBJMEM_SIMD");
  }
  EXPECT_EQ(refused.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(refused.message().find("OBJMEM_SIMD is 'avx512'"),
            std::string::npos)
      << refused;
  EXPECT_TRUE(pinned_ok);
  EXPECT_TRUE(PerceptualMemory::Create({}).ok());
}

TEST(PerceptualMemoryTest, InvalidOptionsAreRejected) {
  RecognitionOptions options;
  options.color_weight = 2;
  EXPECT_EQ(PerceptualMemory::Create(options).status().code(),
            absl::StatusCode::kInvalidArgument);
}

// Readers recognize while one writer teaches: every answer must be a
// category that exists, with the right nearest neighbour for its query.
TEST(PerceptualMemoryTest, ConcurrentReadersAndOneWriter) {
  auto memory = NewMemory();
  ASSERT_TRUE(memory->Teach("c0", ViewAt(0), By("w")).ok());
  constexpr int kTeaches = 2000;
  std::atomic<bool> done{false};
  std::atomic<int> answers{0};
  std::atomic<int> wrong{0};
  std::vector<std::thread> readers;
  for (int t = 0; t < 4; ++t) {
    readers.emplace_back([&] {
      while (!done.load()) {
        // Query exactly at c0: it is always the nearest (distance 0).
        absl::StatusOr<RecognitionResult> r = memory->Recognize(ViewAt(0), 5);
        if (!r.ok() || r->label != "c0" || r->distance != 0) ++wrong;
        ++answers;
      }
    });
  }
  // The writer records a failed Teach and stops: an assertion returning
  // from its lambda would skip `done`, and the readers would spin forever.
  absl::Status taught;
  std::thread writer([&] {
    for (int i = 1; i <= kTeaches && taught.ok(); ++i) {
      const std::string label = absl::StrCat("c", i % 50 + 1);
      taught = memory->Teach(label, ViewAt(1.0f + i), By("w")).status();
    }
    done = true;
  });
  writer.join();
  for (std::thread& t : readers) t.join();
  ASSERT_TRUE(taught.ok()) << taught;
  EXPECT_EQ(wrong.load(), 0);
  EXPECT_GT(answers.load(), 0);
  EXPECT_EQ(memory->size(), static_cast<size_t>(kTeaches + 1));
  // Every taught instance is visible after the writer returns.
  EXPECT_EQ(memory->Recognize(ViewAt(1.0f + kTeaches), 1)->distance, 0.0f);
}

TEST(PerceptualMemoryTest, LearnsRealViewsWithColour) {
  RecognitionOptions options;
  options.color.space = ColorSpace::kHsv;
  options.color_weight = 0.5f;
  auto memory = NewMemory(options);
  const std::string dir = testing::SampleDataDir();
  for (std::string category : {"cup", "fork", "plate", "cocacola", "pepsi"}) {
    absl::StatusOr<ObjectView> view = DescribeObjectView(
        testing::LoadView(dir + "/" + category + "/" + category + "_0.pcd"),
        options);
    ASSERT_TRUE(view.ok()) << view.status();
    ASSERT_TRUE(memory->Teach(category, *view, By("r")).ok());
  }
  int correct = 0;
  for (std::string category : {"cup", "fork", "plate", "cocacola", "pepsi"}) {
    absl::StatusOr<ObjectView> view = DescribeObjectView(
        testing::LoadView(dir + "/" + category + "/" + category + "_1.pcd"),
        options);
    ASSERT_TRUE(view.ok());
    correct += memory->Recognize(*view, 1)->label == category;
  }
  EXPECT_GE(correct, 4);
}

}  // namespace
}  // namespace objmem
