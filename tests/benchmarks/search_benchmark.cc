// objmem's 1-NN search side by side with FAISS IndexFlat (METRIC_L1) on the
// same memories, in one process. Run with
// --benchmark_repetitions=3 --benchmark_report_aggregates_only=true.
// objmem spreads a large memory's scan over both cores (WorkerPool); FAISS
// batches use OpenMP on both cores.
//
// The memories use the service's default configuration, or the one
// OBJMEM_SEARCH_CONFIG gives in its text form ("descriptor=good bins=15
// ... color_space=none ..."). FAISS searches the same distance where it is
// an L1 over one vector: [(1 − w)·shape, w·colour histogram] (shape only when
// w = 0); it has no HSV equation, so colour constancy configurations run
// objmem alone.
#include <benchmark/benchmark.h>
#include <faiss/IndexFlat.h>

#include <cstdlib>
#include <map>
#include <random>

#include "absl/strings/str_cat.h"
#include "memory/perceptual_memory.h"
#include "recognition/object_view.h"
#include "recognition/weighted_distance.h"
#include "tests/test_data.h"

namespace objmem {
namespace {

const RecognitionOptions& Configuration() {
  static const RecognitionOptions* options = [] {
    const char* text = std::getenv("OBJMEM_SEARCH_CONFIG");
    if (text == nullptr) {
      return new RecognitionOptions(ServiceDefaultRecognitionOptions());
    }
    absl::StatusOr<RecognitionOptions> parsed = ParseRecognitionOptions(text);
    if (!parsed.ok()) {
      std::fprintf(stderr, "OBJMEM_SEARCH_CONFIG: %s\n",
                   std::string(parsed.status().message()).c_str());
      std::exit(2);
    }
    return new RecognitionOptions(*parsed);
  }();
  return *options;
}

// Whether the configuration's whole distance is an L1 FAISS can search.
bool FaissSearchesIt() {
  const RecognitionOptions& o = Configuration();
  return o.distance == DistanceFunction::kManhattan &&
         (o.color_weight == 0 || IsColorHistogram(o.color.model));
}

// Every restaurant view, described under the configuration (or the
// committed samples when the dataset is absent).
const std::vector<ObjectView>& QueryViews() {
  static const auto* views = [] {
    auto* out = new std::vector<ObjectView>();
    const std::string root =
        testing::DatasetRoot().value_or(testing::SampleDataDir());
    for (const std::string& view : testing::DatasetViews(root)) {
      out->push_back(*DescribeObjectView(testing::LoadView(root + "/" + view),
                                         Configuration()));
    }
    return out;
  }();
  return *views;
}

// The view as FAISS sees it: one vector whose L1 is the weighted distance.
std::vector<float> FaissVector(const ObjectView& view) {
  const float w = Configuration().color_weight;
  std::vector<float> out;
  for (float v : view.shape) out.push_back((1 - w) * v);
  if (w > 0) {
    for (float v : view.color) out.push_back(w * v);
  }
  return out;
}

size_t FaissDimension() { return FaissVector(QueryViews().front()).size(); }

// N instances: the restaurant views plus noise, one distinct view each;
// built once per size and shared by both searches.
struct Memories {
  std::unique_ptr<PerceptualMemory> memory;
  std::vector<ObjectView> stored;
  std::unique_ptr<faiss::IndexFlat> faiss;
  double top1_agreement = -1;  // measured once, on first use
  size_t agreement_queries = 0;
};

Memories& MemoriesOf(size_t size) {
  static std::map<size_t, Memories>* all = new std::map<size_t, Memories>();
  auto it = all->find(size);
  if (it != all->end()) return it->second;
  Memories& m = (*all)[size];
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.0f, 0.002f);
  m.memory = *PerceptualMemory::Create(Configuration());
  const bool faiss = FaissSearchesIt();
  std::vector<float> rows;
  if (faiss) rows.reserve(size * FaissDimension());
  const bool histogram = IsColorHistogram(Configuration().color.model);
  const bool hsv_constancy =
      Configuration().color.space == ColorSpace::kHsv && !histogram;
  for (size_t i = 0; i < size; ++i) {
    ObjectView view = QueryViews()[i % QueryViews().size()];
    for (float& v : view.shape) v = std::max(0.0f, v + noise(rng));
    if (histogram) {
      // A histogram stays one: its occupied cells move, and it sums to 1.
      float sum = 0;
      for (float& v : view.color) {
        if (v > 0) v = std::max(0.0f, v + noise(rng));
        sum += v;
      }
      for (float& v : view.color) v /= sum;
    } else {
      for (float& v : view.color) {
        // Hue and value are in degrees and 0..255 there.
        v = std::max(0.0f, v + (hsv_constancy ? 100 : 1) * noise(rng));
      }
    }
    if (faiss) {
      const std::vector<float> flat = FaissVector(view);
      rows.insert(rows.end(), flat.begin(), flat.end());
    }
    m.stored.push_back(view);
    (void)m.memory->Teach(absl::StrCat("c", i % 20), std::move(view), {});
  }
  if (faiss) {
    m.faiss = std::make_unique<faiss::IndexFlat>(
        static_cast<faiss::Index::idx_t>(FaissDimension()), faiss::METRIC_L1);
    m.faiss->add(static_cast<faiss::Index::idx_t>(size), rows.data());
  }
  return m;
}

void Counters(benchmark::State& state, size_t size,
              size_t queries_per_iteration) {
  state.counters["instances"] = static_cast<double>(size);
  // The float data a plain scan reads: the common yardstick.
  const ObjectView& view = QueryViews().front();
  state.counters["float_GB/s"] = benchmark::Counter(
      static_cast<double>(size) * (view.shape.size() + view.color.size()) *
          sizeof(float) * queries_per_iteration * state.iterations() / 1e9,
      benchmark::Counter::kIsRate);
}

// The share of queries whose top-1 distance equals a brute-force float scan
// with the weighted distance: all 1,200 restaurant views up to 10,000
// instances, 200 beyond.
void MeasureAgreement(Memories& m, size_t size) {
  if (m.top1_agreement >= 0) return;
  const size_t count =
      std::min(size > 10000 ? 200 : size_t{1200}, QueryViews().size());
  size_t agree = 0;
  for (size_t first = 0; first < count; first += 64) {
    std::vector<RecognitionQuery> batch;
    for (size_t i = first; i < std::min(count, first + 64); ++i) {
      batch.push_back({&QueryViews()[i], 1});
    }
    const auto results = m.memory->RecognizeBatch(batch);
    for (size_t i = 0; i < results.size(); ++i) {
      const ObjectView& q = QueryViews()[first + i];
      float exact = std::numeric_limits<float>::infinity();
      for (const ObjectView& p : m.stored) {
        exact = std::min(exact, WeightedDistance(q.shape, q.color, p.shape,
                                                 p.color, Configuration()));
      }
      agree += std::fabs(results[i]->distance - exact) <=
               1e-5f * std::max(1.0f, exact);
    }
  }
  m.top1_agreement = static_cast<double>(agree) / static_cast<double>(count);
  m.agreement_queries = count;
}

void BM_Objmem(benchmark::State& state) {
  const size_t size = static_cast<size_t>(state.range(0));
  const size_t batch = static_cast<size_t>(state.range(1));
  Memories& m = MemoriesOf(size);
  MeasureAgreement(m, size);
  // Each iteration asks the next `batch` restaurant views.
  std::vector<RecognitionQuery> queries(batch);
  size_t next = 0;
  for (auto _ : state) {
    for (RecognitionQuery& query : queries) {
      query = {&QueryViews()[next++ % QueryViews().size()], 1};
    }
    benchmark::DoNotOptimize(m.memory->RecognizeBatch(queries));
  }
  // objmem reads one byte per value (rows padded to 32) once per batch:
  // the shape's, and a histogram's.
  const ObjectView& view = QueryViews().front();
  const bool histogram = IsColorHistogram(Configuration().color.model) &&
                         Configuration().color_weight > 0;
  const size_t bytes = (view.shape.size() + 31) / 32 * 32 +
                       (histogram ? (view.color.size() + 31) / 32 * 32 : 0);
  state.counters["scanned_GB/s"] = benchmark::Counter(
      static_cast<double>(size) * static_cast<double>(bytes) *
          state.iterations() / 1e9,
      benchmark::Counter::kIsRate);
  state.counters["top1_agreement"] = m.top1_agreement;
  state.counters["agreement_queries"] =
      static_cast<double>(m.agreement_queries);
  Counters(state, size, batch);
}

void BM_FaissIndexFlatL1(benchmark::State& state) {
  const size_t size = static_cast<size_t>(state.range(0));
  const size_t batch = static_cast<size_t>(state.range(1));
  if (!FaissSearchesIt()) {
    state.SkipWithError("FAISS has no L1 form of this configuration");
    return;
  }
  Memories& m = MemoriesOf(size);
  std::vector<float> queries;
  for (size_t b = 0; b < batch; ++b) {
    const std::vector<float> q =
        FaissVector(QueryViews()[b % QueryViews().size()]);
    queries.insert(queries.end(), q.begin(), q.end());
  }
  std::vector<float> distances(batch);
  std::vector<faiss::Index::idx_t> labels(batch);
  for (auto _ : state) {
    m.faiss->search(static_cast<faiss::Index::idx_t>(batch), queries.data(), 1,
                    distances.data(), labels.data());
  }
  Counters(state, size, batch);
}

void Sizes(benchmark::internal::Benchmark* b) {
  for (int64_t size : {1000, 10000, 100000, 1000000}) {
    for (int64_t batch : {1, 64}) b->Args({size, batch});
  }
  b->Unit(benchmark::kMillisecond)->ArgNames({"instances", "batch"});
}
BENCHMARK(BM_Objmem)->Apply(Sizes);
BENCHMARK(BM_FaissIndexFlatL1)->Apply(Sizes);

}  // namespace
}  // namespace objmem

BENCHMARK_MAIN();
