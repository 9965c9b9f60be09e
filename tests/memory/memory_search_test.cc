#include "memory/memory_search.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <random>
#include <thread>

#include "absl/strings/str_cat.h"
#include "memory/perceptual_memory.h"
#include "recognition/weighted_distance.h"
#include "tests/test_data.h"

namespace objmem {
namespace {

// What each query's search read, each searched alone.
std::vector<SearchStats> StatsOf(const PerceptualMemory& memory,
                                 std::span<const RecognitionQuery> queries) {
  std::vector<SearchStats> stats(queries.size());
  for (size_t q = 0; q < queries.size(); ++q) {
    EXPECT_TRUE(
        memory.Recognize(*queries[q].view, queries[q].top_k, {}, &stats[q])
            .ok());
  }
  return stats;
}

// Clustered GOOD-like histograms (a few prototypes plus noise, as a fleet's
// memory of few categories is), so many rows compete for the top ranks.
std::vector<float> NoisyCopy(const std::vector<float>& prototype,
                             std::mt19937& rng) {
  std::normal_distribution<float> noise(0.0f, 0.002f);
  std::vector<float> h = prototype;
  for (float& v : h) v = std::max(0.0f, v + noise(rng));
  return h;
}

std::vector<float> Prototype(std::mt19937& rng) {
  std::uniform_real_distribution<float> value(0.0f, 1.0f);
  std::vector<float> h(675);
  for (float& v : h) v = value(rng) < 0.3f ? value(rng) / 70 : 0.0f;
  return h;
}

// The reruns under OBJMEM_SIMD search through the kernel they pin.
TEST(MemorySearchTest, SearchesWithThePinnedKernel) {
  EXPECT_EQ(QuantizedL1Index::KernelName(), testing::ExpectedSimdKernel());
}

// A memory of many balls, asked a batch of queries with different top_k
// (spread over the threads): every answer equals brute force, in order and
// with ties broken towards the earlier row, and equals the answer to the
// same query asked alone.
TEST(MemorySearchTest, BatchesAreExact) {
  for (float w : {0.0f, 0.9f}) {
    RecognitionOptions options;
    options.color.space = w > 0 ? ColorSpace::kHsv : ColorSpace::kNone;
    options.color_weight = w;
    std::unique_ptr<PerceptualMemory> memory =
        *PerceptualMemory::Create(options);
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    std::vector<std::vector<float>> prototypes;
    for (int p = 0; p < 12; ++p) prototypes.push_back(Prototype(rng));
    std::vector<ObjectView> stored;
    for (int i = 0; i < 6000; ++i) {
      ObjectView view{NoisyCopy(prototypes[i % 12], rng),
                      {360 * unit(rng), unit(rng), 255 * unit(rng)}};
      if (i % 1000 == 999) view = stored[i - 500];  // exact duplicates: ties
      ASSERT_TRUE(memory->Teach(absl::StrCat("c", i % 12), view, {}).ok());
      stored.push_back(std::move(view));
    }
    std::vector<ObjectView> views;
    std::vector<RecognitionQuery> queries;
    for (int q = 0; q < 40; ++q) {
      views.push_back(
          q % 4 == 0
              ? stored[q * 140 + 499]
              : ObjectView{NoisyCopy(prototypes[q % 12], rng),
                           {360 * unit(rng), unit(rng), 255 * unit(rng)}});
    }
    for (int q = 0; q < 40; ++q) queries.push_back({&views[q], 1 + q % 12});
    const auto batch = memory->RecognizeBatch(queries);
    ASSERT_EQ(batch.size(), queries.size());
    for (size_t q = 0; q < queries.size(); ++q) {
      std::vector<std::pair<float, InstanceId>> expected;
      for (size_t i = 0; i < stored.size(); ++i) {
        expected.emplace_back(
            WeightedDistance(views[q].shape, views[q].color, stored[i].shape,
                             stored[i].color, options),
            static_cast<InstanceId>(i + 1));
      }
      std::stable_sort(
          expected.begin(), expected.end(),
          [](const auto& a, const auto& b) { return a.first < b.first; });
      ASSERT_TRUE(batch[q].ok()) << batch[q].status();
      const std::vector<Neighbour>& got = batch[q]->neighbours;
      ASSERT_EQ(got.size(), static_cast<size_t>(queries[q].top_k));
      for (size_t k = 0; k < got.size(); ++k) {
        EXPECT_EQ(got[k].distance, expected[k].first)
            << "w=" << w << " query " << q << " k=" << k;
        EXPECT_EQ(got[k].id, expected[k].second)
            << "w=" << w << " query " << q << " k=" << k;
      }
      const auto alone = memory->Recognize(views[q], queries[q].top_k);
      ASSERT_TRUE(alone.ok());
      ASSERT_EQ(alone->neighbours.size(), got.size());
      for (size_t k = 0; k < got.size(); ++k) {
        EXPECT_EQ(alone->neighbours[k].id, got[k].id);
      }
    }
  }
}

// A bad query in a batch gets its own error; the others are answered.
TEST(MemorySearchTest, BadQueriesInABatchFailAlone) {
  std::unique_ptr<PerceptualMemory> memory =
      *PerceptualMemory::Create(RecognitionOptions{});
  std::mt19937 rng(2);
  const std::vector<float> prototype = Prototype(rng);
  for (int i = 0; i < 100; ++i) {
    ASSERT_TRUE(
        memory->Teach("c", ObjectView{NoisyCopy(prototype, rng), {}}, {}).ok());
  }
  const ObjectView good{prototype, {}};
  const ObjectView short_view{std::vector<float>(10, 0.0f), {}};
  const RecognitionQuery queries[] = {
      {&good, 1}, {&short_view, 1}, {&good, 0}, {&good, 3}};
  const auto results = memory->RecognizeBatch(queries);
  ASSERT_EQ(results.size(), 4u);
  EXPECT_TRUE(results[0].ok());
  EXPECT_EQ(results[1].status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(results[1].status().message().find("view.shape has 10 values"),
            std::string::npos);
  EXPECT_EQ(results[2].status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(results[2].status().message().find("top_k is 0"),
            std::string::npos);
  ASSERT_TRUE(results[3].ok());
  EXPECT_EQ(results[3]->neighbours.size(), 3u);
  EXPECT_EQ(results[3]->neighbours[0].id, results[0]->neighbours[0].id);
}

// The configurations whose distance is a metric, so the memory searches
// by balls: each metric distance with no colour, a joint histogram, a mean
// RGB colour and the paper's HSV equation.
std::vector<RecognitionOptions> MetricConfigurations() {
  std::vector<RecognitionOptions> all;
  for (DistanceFunction d :
       {DistanceFunction::kManhattan, DistanceFunction::kEuclidean,
        DistanceFunction::kGower}) {
    RecognitionOptions o;
    o.shape.good.bins = 8;  // 192 values
    o.distance = d;
    all.push_back(o);
    o.color = ColorOptions{ColorSpace::kHsv, ColorModel::kHistogram, {4, 4, 4}};
    o.color_weight = 0.9f;
    all.push_back(o);
    o.color = ColorOptions{ColorSpace::kRgb, ColorModel::kPerPoint, {8, 8, 8}};
    o.color_weight = 0.5f;
    all.push_back(o);
    o.color = ColorOptions{ColorSpace::kHsv, ColorModel::kPerPoint, {8, 8, 8}};
    o.color_weight = 0.3f;
    all.push_back(o);
  }
  return all;
}

// Sixteen prototypes of 192 GOOD values, farther apart than the
// restaurant set's views are, and than their noise: clusters the balls can
// rule out.
std::vector<std::vector<float>> ClusterPrototypes(std::mt19937& rng) {
  std::vector<std::vector<float>> prototypes;
  for (int p = 0; p < 16; ++p) {
    std::vector<float> h = Prototype(rng);
    h.resize(192);
    for (float& v : h) v *= 5;
    prototypes.push_back(h);
  }
  return prototypes;
}

// A view near one of a few prototypes, shape and colour: the prototype's
// colour (its own histogram cells, or mean colour) with a little noise, in
// the options' kind of colour.
ObjectView ClusteredView(const RecognitionOptions& o,
                         const std::vector<std::vector<float>>& prototypes,
                         std::mt19937& rng) {
  const size_t p = rng() % prototypes.size();
  ObjectView view{NoisyCopy(prototypes[p], rng), {}};
  if (o.color.space == ColorSpace::kNone) return view;
  std::mt19937 own(static_cast<unsigned>(p));  // the prototype's colour
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::normal_distribution<float> noise(0.0f, 0.01f);
  if (IsColorHistogram(o.color.model)) {
    view.color.assign(64, 0.0f);
    for (int i = 0; i < 6; ++i) {
      view.color[own() % 64] += std::max(0.01f, unit(own) + noise(rng));
    }
    float sum = 0;
    for (float v : view.color) sum += v;
    for (float& v : view.color) v /= sum;
  } else if (o.color.space == ColorSpace::kHsv) {
    view.color = {std::fmod(360 * unit(own) + 360 + 100 * noise(rng), 360.0f),
                  std::clamp(unit(own) + noise(rng), 0.0f, 1.0f),
                  255 * std::clamp(unit(own) + noise(rng), 0.0f, 1.0f)};
  } else {
    view.color = {unit(own) + noise(rng), unit(own) + noise(rng),
                  unit(own) + noise(rng)};
  }
  return view;
}

// The view as GOOD and the colour histogram describe a view of about
// `points` points: each projection's values (and the histogram's) are
// counts over their own total, (float)k / (float)T. The memory keeps such
// values as counts (QuantizedL1Index), in their 4-bit form for a few
// thousand points and in bytes for tens of thousands.
ObjectView AsCounts(ObjectView view, const RecognitionOptions& o,
                    double points) {
  const auto as_counts = [points](std::span<float> values) {
    double sum = 0;
    for (float v : values) sum += v;
    if (sum == 0) return;
    std::vector<double> counts;
    double total = 0;
    for (float v : values) {
      counts.push_back(std::round(v / sum * points));
      total += counts.back();
    }
    if (total == 0) return;
    for (size_t i = 0; i < values.size(); ++i) {
      values[i] = static_cast<float>(counts[i]) / static_cast<float>(total);
    }
  };
  const size_t part = view.shape.size() / 3;
  for (size_t p = 0; p < 3; ++p) {
    as_counts(std::span<float>(view.shape).subspan(p * part, part));
  }
  if (o.color.space != ColorSpace::kNone && IsColorHistogram(o.color.model)) {
    as_counts(view.color);
  }
  return view;
}

void ExpectSameAnswers(const RecognitionResult& got,
                       const RecognitionResult& expected,
                       const std::string& where) {
  ASSERT_EQ(got.neighbours.size(), expected.neighbours.size()) << where;
  for (size_t k = 0; k < got.neighbours.size(); ++k) {
    EXPECT_EQ(got.neighbours[k].distance, expected.neighbours[k].distance)
        << where << " k=" << k;
    EXPECT_EQ(got.neighbours[k].id, expected.neighbours[k].id)
        << where << " k=" << k;
  }
}

// Filters (SearchParameters) answer the nearest among the instances they
// admit, exactly, through the balls and a full scan alike; a name the memory
// does not know admits nothing.
TEST(MemorySearchTest, FiltersAnswerTheNearestAdmittedInstances) {
  const RecognitionOptions options;
  std::unique_ptr<PerceptualMemory> memory = *PerceptualMemory::Create(options);
  std::mt19937 rng(9);
  std::vector<std::vector<float>> prototypes;
  for (int p = 0; p < 6; ++p) prototypes.push_back(Prototype(rng));
  struct Stored {
    InstanceId id;
    std::string label, robot;
    ObjectView view;
  };
  std::vector<Stored> stored;
  for (int i = 0; i < 3000; ++i) {
    Stored s{0, absl::StrCat("c", i % 6), absl::StrCat("r", i % 4),
             ObjectView{NoisyCopy(prototypes[(i / 7) % 6], rng), {}}};
    absl::StatusOr<InstanceId> id =
        memory->Teach(s.label, s.view, Provenance{s.robot, 0, {}});
    ASSERT_TRUE(id.ok()) << id.status();
    s.id = *id;
    stored.push_back(std::move(s));
  }
  ASSERT_GT(memory->Balls().balls, 1u);
  std::vector<ObjectView> views;
  for (int q = 0; q < 8; ++q) {
    views.push_back(ObjectView{NoisyCopy(prototypes[q % 6], rng), {}});
  }
  const std::vector<SearchParameters> filters = {
      {{"c1"}, {}},
      {{}, {"r2"}},
      {{"c1", "c3"}, {"r0", "r2"}},
      {{"c5", "unknown"}, {}},
  };
  for (const bool scan : {false, true}) {
    if (scan) memory->BeginBulkInsert();
    for (size_t f = 0; f < filters.size(); ++f) {
      const SearchParameters& filter = filters[f];
      const auto admitted = [&](const Stored& s) {
        const auto has = [](const std::vector<std::string>& names,
                            const std::string& name) {
          return names.empty() ||
                 std::find(names.begin(), names.end(), name) != names.end();
        };
        return has(filter.categories, s.label) && has(filter.robots, s.robot);
      };
      size_t admitted_count = 0;
      for (const Stored& s : stored) admitted_count += admitted(s);
      for (size_t q = 0; q < views.size(); ++q) {
        const std::string where =
            absl::StrCat(scan ? "scan" : "balls", " filter ", f, " query ", q);
        std::vector<std::pair<float, InstanceId>> expected;
        for (const Stored& s : stored) {
          if (!admitted(s)) continue;
          expected.emplace_back(
              WeightedDistance(views[q].shape, views[q].color, s.view.shape,
                               s.view.color, options),
              s.id);
        }
        std::sort(expected.begin(), expected.end());
        SearchStats stats;
        absl::StatusOr<RecognitionResult> got =
            memory->Recognize(views[q], 5, filter, &stats);
        ASSERT_TRUE(got.ok()) << where << ": " << got.status();
        ASSERT_EQ(got->neighbours.size(), std::min<size_t>(5, expected.size()))
            << where;
        for (size_t k = 0; k < got->neighbours.size(); ++k) {
          EXPECT_EQ(got->neighbours[k].id, expected[k].second)
              << where << " k=" << k;
          EXPECT_EQ(got->neighbours[k].distance, expected[k].first)
              << where << " k=" << k;
        }
        EXPECT_LE(stats.rows_bounded, admitted_count) << where;
        if (scan) {
          EXPECT_EQ(stats.rows_measured, admitted_count) << where;
        }
      }
    }
    // Names the memory does not know admit nothing: unknown, no neighbour.
    for (const SearchParameters& nothing :
         {SearchParameters{{"unknown"}, {}}, SearchParameters{{}, {"r9"}},
          SearchParameters{{"c1"}, {"r9"}}}) {
      absl::StatusOr<RecognitionResult> none =
          memory->Recognize(views[0], 3, nothing);
      ASSERT_TRUE(none.ok());
      EXPECT_FALSE(none->known);
      EXPECT_TRUE(none->neighbours.empty());
    }
    if (scan) memory->EndBulkInsert();
  }
}

// For every metric configuration: a memory grown one instance at a time
// (so its balls split), thinned by deletions and a forgotten category,
// answers every query as a scan of every row of the same memory does (its
// state between BeginBulkInsert and EndBulkInsert): the same distances, the
// same ids, ties in the same order. The distances are a brute force's over
// the live views. Regrouped in bulk by EndBulkInsert, it still answers
// the same. And the balls do prune: a query near its prototype bounds
// fewer than half the rows. All of it for arbitrary floats, and for views
// of counts as GOOD and the histogram compute them (of 200 to 60,000
// points), which the byte indexes keep as counts; their rows move with
// deletions.
TEST(MemorySearchTest, BallsAnswerAsAFullScanForEveryMetric) {
  for (const RecognitionOptions& options : MetricConfigurations()) {
    for (const bool counts : {false, true}) {
      const std::string name = absl::StrCat(DescribeRecognitionOptions(options),
                                            counts ? ", counts" : "");
      std::unique_ptr<PerceptualMemory> memory =
          *PerceptualMemory::Create(options);
      std::mt19937 rng(9);
      const std::vector<std::vector<float>> prototypes = ClusterPrototypes(rng);
      const double points[] = {200, 1500, 6000, 60000};
      std::map<InstanceId, ObjectView> live;
      for (int i = 0; i < 4000; ++i) {
        ObjectView view = ClusteredView(options, prototypes, rng);
        if (counts) view = AsCounts(std::move(view), options, points[i % 4]);
        if (i % 97 == 96) view = live.begin()->second;  // duplicates: ties
        const InstanceId id =
            *memory->Teach(absl::StrCat("c", i % 7), view, {});
        live[id] = std::move(view);
      }
      for (int i = 0; i < 1300; ++i) {
        auto it = live.begin();
        std::advance(it, rng() % live.size());
        ASSERT_TRUE(memory->DeleteInstance(it->first).ok());
        live.erase(it);
      }
      ASSERT_TRUE(memory->ForgetCategory("c3").ok());
      for (auto it = live.begin(); it != live.end();) {
        // c3 held the ids 4, 11, 18, ... (the i-th teach has id i + 1).
        it = (it->first - 1) % 7 == 3 ? live.erase(it) : std::next(it);
      }
      ASSERT_EQ(memory->size(), live.size());

      std::vector<ObjectView> views;
      for (int q = 0; q < 24; ++q) {
        views.push_back(q % 3 == 0 ? std::next(live.begin(), q * 50)->second
                                   : ClusteredView(options, prototypes, rng));
        if (counts) views.back() = AsCounts(views.back(), options, 2000);
      }
      std::vector<RecognitionQuery> queries;
      for (int q = 0; q < 24; ++q) queries.push_back({&views[q], 1 + q % 10});
      SearchStats batch_stats;
      const auto balls = memory->RecognizeBatch(queries, &batch_stats);
      const std::vector<SearchStats> ball_stats = StatsOf(*memory, queries);
      memory->BeginBulkInsert();
      const auto scan = memory->RecognizeBatch(queries);
      const std::vector<SearchStats> scan_stats = StatsOf(*memory, queries);
      memory->EndBulkInsert();
      const auto rebuilt = memory->RecognizeBatch(queries);
      // A batch's stats are its queries' summed.
      SearchStats summed;
      for (const SearchStats& s : ball_stats) summed += s;
      EXPECT_EQ(batch_stats.queries, queries.size()) << name;
      EXPECT_EQ(batch_stats.rows_bounded, summed.rows_bounded) << name;
      EXPECT_EQ(batch_stats.rows_measured, summed.rows_measured) << name;
      size_t pruned = 0;
      for (size_t q = 0; q < queries.size(); ++q) {
        const std::string where = absl::StrCat(name, " query ", q);
        ASSERT_TRUE(balls[q].ok() && scan[q].ok() && rebuilt[q].ok()) << where;
        EXPECT_EQ(scan_stats[q].rows_bounded, live.size()) << where;
        EXPECT_EQ(scan_stats[q].rows_measured, live.size()) << where;
        // Every answer was measured, and nothing the balls left out.
        EXPECT_GE(ball_stats[q].rows_measured, balls[q]->neighbours.size())
            << where;
        EXPECT_LE(ball_stats[q].rows_measured, ball_stats[q].rows_bounded)
            << where;
        ExpectSameAnswers(*balls[q], *scan[q], where);
        ExpectSameAnswers(*rebuilt[q], *scan[q], where + " rebuilt");
        std::vector<float> brute;
        for (const auto& [id, view] : live) {
          brute.push_back(WeightedDistance(views[q].shape, views[q].color,
                                           view.shape, view.color, options));
        }
        std::sort(brute.begin(), brute.end());
        for (size_t k = 0; k < balls[q]->neighbours.size(); ++k) {
          EXPECT_EQ(balls[q]->neighbours[k].distance, brute[k])
              << where << " k=" << k;
        }
        pruned += ball_stats[q].rows_bounded < live.size() / 2;
      }
      EXPECT_GE(pruned, queries.size() / 2) << name;
      size_t i = 0;
      for (const auto& [id, view] : live) {
        if (i++ % 97 != 0) continue;
        absl::StatusOr<Instance> stored = memory->GetInstance(id);
        ASSERT_TRUE(stored.ok()) << name;
        EXPECT_EQ(stored->view.shape, view.shape) << name;
        EXPECT_EQ(stored->view.color, view.color) << name;
      }
    }
  }
}

// A memory of GOOD with 8 bins (192 values, Manhattan) taught clustered
// views one at a time, as counts of a few thousand points or tens of
// thousands, and the views it holds: for the tests of its background
// upkeep, whose answers must stay a brute force's over the live views.
struct TaughtMemory {
  TaughtMemory(RegroupPace pace, unsigned seed) : rng(seed) {
    options.shape.good.bins = 8;
    memory = *PerceptualMemory::Create(options, pace);
    prototypes = ClusterPrototypes(rng);
  }
  void Teach() {
    const ObjectView view = AsCounts(ClusteredView(options, prototypes, rng),
                                     options, rng() % 2 ? 3000 : 50000);
    live[*memory->Teach("c", view, {})] = view;
  }
  void ForgetOne() {
    auto it = std::next(live.begin(), static_cast<long>(rng() % live.size()));
    ASSERT_TRUE(memory->DeleteInstance(it->first).ok());
    live.erase(it);
  }
  // Each of `queries` answers' k nearest is the brute force's, distance
  // and id (ties: the smaller id).
  void ExpectExact(const std::string& where, int queries, size_t k) {
    for (int q = 0; q < queries; ++q) {
      const ObjectView view = ClusteredView(options, prototypes, rng);
      const absl::StatusOr<RecognitionResult> got =
          memory->Recognize(view, static_cast<int>(k));
      ASSERT_TRUE(got.ok()) << where;
      std::vector<std::pair<float, InstanceId>> brute;
      for (const auto& [id, stored] : live) {
        brute.emplace_back(
            WeightedDistance(view.shape, view.color, stored.shape, stored.color,
                             options),
            id);
      }
      std::sort(brute.begin(), brute.end());
      ASSERT_EQ(got->neighbours.size(), k) << where;
      for (size_t i = 0; i < k; ++i) {
        EXPECT_EQ(got->neighbours[i].distance, brute[i].first)
            << where << " k=" << i;
        EXPECT_EQ(got->neighbours[i].id, brute[i].second)
            << where << " k=" << i;
      }
    }
  }

  RecognitionOptions options;
  std::mt19937 rng;
  std::unique_ptr<PerceptualMemory> memory;
  std::vector<std::vector<float>> prototypes;
  std::map<InstanceId, ObjectView> live;
};

// Deleting most of a memory leaves many balls of a few rows each
// (BallIndex::Degraded): the memory grows a new grouping on its own
// thread, a few rows per hold of the writer lock, while searches stay
// exact and writes go on (rows taught, rows deleted below and above the
// regrouping's progress); then it searches the new balls, fewer, and
// answers as a scan of every row. The views are counts, of a few thousand
// points or tens of thousands, kept in both of their forms as rows move.
TEST(MemorySearchTest, ADegradedGroupingIsRegroupedInTheBackground) {
  // Slow steps (16 rows per hold, 40 ms apart), so that the writes below
  // land in the middle of the regrouping.
  TaughtMemory taught({.rows = 16,
                       .hold = std::chrono::milliseconds(2),
                       .pause = std::chrono::milliseconds(40)},
                      21);
  PerceptualMemory* memory = taught.memory.get();
  std::mt19937& rng = taught.rng;
  const RecognitionOptions& options = taught.options;
  const std::vector<std::vector<float>>& prototypes = taught.prototypes;
  std::map<InstanceId, ObjectView>& live = taught.live;
  const auto teach = [&] { taught.Teach(); };
  const auto forget_one = [&] { taught.ForgetOne(); };
  const auto expect_exact = [&](const std::string& where) {
    taught.ExpectExact(where, 8, 5);
  };
  for (int i = 0; i < 8000; ++i) teach();
  const PerceptualMemory::BallStats grown = memory->Balls();
  EXPECT_FALSE(grown.regrouping);
  EXPECT_GE(grown.balls, 8000u / 90);
  while (live.size() > 400) forget_one();
  const PerceptualMemory::BallStats during = memory->Balls();
  ASSERT_TRUE(during.regrouping) << during.balls << " balls";
  EXPECT_EQ(during.regroupings, 0u);
  for (int round = 0; round < 10; ++round) {
    for (int i = 0; i < 20; ++i) teach();
    for (int i = 0; i < 20; ++i) forget_one();
    expect_exact(absl::StrCat("during the regrouping, round ", round));
  }
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (memory->Balls().regrouping &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const PerceptualMemory::BallStats after = memory->Balls();
  ASSERT_FALSE(after.regrouping);
  EXPECT_EQ(after.regroupings, 1u);
  EXPECT_LT(after.balls, during.balls / 2);
  expect_exact("after the regrouping");
  // The same answers, ids and ties, as a scan of every row.
  std::vector<ObjectView> views;
  for (int q = 0; q < 16; ++q) {
    views.push_back(ClusteredView(options, prototypes, rng));
  }
  std::vector<RecognitionQuery> queries;
  for (const ObjectView& view : views) queries.push_back({&view, 10});
  const auto balls = memory->RecognizeBatch(queries);
  memory->BeginBulkInsert();
  const auto scan = memory->RecognizeBatch(queries);
  memory->EndBulkInsert();
  for (size_t q = 0; q < queries.size(); ++q) {
    ASSERT_TRUE(balls[q].ok() && scan[q].ok());
    ExpectSameAnswers(*balls[q], *scan[q], absl::StrCat("query ", q));
  }
}

// A memory grown by Teach (rows appended as they come, each ball's members
// scattered) numbers its rows anew on its own thread, a few per hold of the
// writer lock, once a quarter of them came since the last numbering:
// searches stay exact while it runs and while rows are taught and deleted
// under it, and once a numbering ran with no write after its start, every
// ball's members are neighbouring rows.
TEST(MemorySearchTest, AGrownMemoryIsNumberedInBallOrderInTheBackground) {
  TaughtMemory taught({.rows = 64,
                       .hold = std::chrono::milliseconds(2),
                       .pause = std::chrono::milliseconds(1)},
                      23);
  PerceptualMemory* memory = taught.memory.get();
  std::map<InstanceId, ObjectView>& live = taught.live;
  const auto teach = [&] { taught.Teach(); };
  const auto expect_exact = [&](const std::string& where) {
    taught.ExpectExact(where, 4, 3);
  };
  const auto started = [&](uint64_t ended_before) {
    const PerceptualMemory::BallStats balls = memory->Balls();
    return balls.renumbering || balls.renumberings > ended_before;
  };
  const auto wait_idle = [&] {
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (memory->Balls().renumbering &&
           std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ASSERT_FALSE(memory->Balls().renumbering);
  };
  // Grown one Teach at a time up to the first numbering, searched and
  // written while it runs.
  while (!started(0)) teach();
  EXPECT_GE(live.size(), 4096u);
  int writes_during = 0;
  for (int i = 0; i < 200 && memory->Balls().renumbering; ++i) {
    teach();
    if (i % 4 == 0) {
      ASSERT_NO_FATAL_FAILURE(taught.ForgetOne());
    }
    ++writes_during;
    expect_exact(absl::StrCat("during the numbering, write ", i));
  }
  EXPECT_GT(writes_during, 0) << "the numbering ended before a write";
  ASSERT_NO_FATAL_FAILURE(wait_idle());
  expect_exact("after the numbering");
  // Past a quarter more, the next numbering starts, and with no write
  // after its start it leaves every ball in row order.
  const uint64_t ended = memory->Balls().renumberings;
  EXPECT_GE(ended, 1u);
  while (!started(ended)) teach();
  ASSERT_NO_FATAL_FAILURE(wait_idle());
  const PerceptualMemory::BallStats numbered = memory->Balls();
  EXPECT_EQ(numbered.renumberings, ended + 1);
  EXPECT_GT(numbered.balls, 40u);
  EXPECT_EQ(memory->BallsInRowOrder(), numbered.balls);
  expect_exact("after the second numbering");
  size_t i = 0;
  for (const auto& [id, view] : live) {
    if (i++ % 101 != 0) continue;
    absl::StatusOr<Instance> stored = memory->GetInstance(id);
    ASSERT_TRUE(stored.ok()) << id;
    EXPECT_EQ(stored->view.shape, view.shape) << id;
    EXPECT_EQ(stored->view.color, view.color) << id;
  }
}

// A pace of zero rows per hold still adds one row per hold, so the
// regrouping ends.
TEST(MemorySearchTest, AZeroRowPaceStillRegroups) {
  RecognitionOptions options;
  options.shape.good.bins = 8;
  std::unique_ptr<PerceptualMemory> memory =
      *PerceptualMemory::Create(options, {.rows = 0});
  std::mt19937 rng(22);
  const std::vector<std::vector<float>> prototypes = ClusterPrototypes(rng);
  std::vector<InstanceId> ids;
  for (int i = 0; i < 3000; ++i) {
    ids.push_back(
        *memory->Teach("c", ClusteredView(options, prototypes, rng), {}));
  }
  std::shuffle(ids.begin(), ids.end(), rng);
  for (size_t i = 0; i < 2850; ++i) {
    ASSERT_TRUE(memory->DeleteInstance(ids[i]).ok());
  }
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (memory->Balls().regroupings == 0 &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(memory->Balls().regroupings, 1u);
  EXPECT_FALSE(memory->Balls().regrouping);
}

// A mean HSV hue outside [0, 360] would break the HSV equation's triangle
// inequality, which the balls rely on: it is refused, naming the field.
TEST(MemorySearchTest, AnHsvHueOutsideItsCircleIsRefused) {
  RecognitionOptions options;
  options.color.space = ColorSpace::kHsv;
  options.color_weight = 0.5f;
  std::unique_ptr<PerceptualMemory> memory = *PerceptualMemory::Create(options);
  std::vector<float> shape(675, 0.001f);
  for (float hue : {-1.0f, 360.5f, 720.0f}) {
    const absl::StatusOr<InstanceId> taught =
        memory->Teach("c", ObjectView{shape, {hue, 0.5f, 100}}, {});
    ASSERT_FALSE(taught.ok()) << hue;
    EXPECT_EQ(taught.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(taught.status().message().find("view.color hue is"),
              std::string::npos)
        << taught.status();
  }
  EXPECT_TRUE(memory->Teach("c", ObjectView{shape, {360, 0.5f, 100}}, {}).ok());
  EXPECT_TRUE(memory->Teach("c", ObjectView{shape, {0, 0.5f, 100}}, {}).ok());
}

}  // namespace
}  // namespace objmem
