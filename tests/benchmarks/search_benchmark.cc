// objmem's 1-NN search side by side with FAISS IndexFlat (METRIC_L1) on the
// same GOOD-15 memories, in one process. Run with
// --benchmark_repetitions=3 --benchmark_report_aggregates_only=true.
// objmem spreads a large memory's scan over both cores (WorkerPool); FAISS
// batches use OpenMP on both cores.
#include <benchmark/benchmark.h>
#include <faiss/IndexFlat.h>

#include <map>
#include <random>

#include "absl/strings/str_cat.h"
#include "memory/perceptual_memory.h"
#include "recognition/good_descriptor.h"
#include "tests/test_data.h"

namespace objmem {
namespace {

constexpr int kDimension = 675;

const std::vector<std::vector<float>>& Queries() {
  static const auto* queries = [] {
    auto* out = new std::vector<std::vector<float>>();
    const std::string root =
        testing::DatasetRoot().value_or(testing::SampleDataDir());
    for (const std::string& view : testing::DatasetViews(root)) {
      out->push_back(ComputeGoodDescriptor(testing::LoadView(root + "/" + view),
                                           GoodOptions{})
                         ->histogram);
    }
    return out;
  }();
  return *queries;
}

// N instances: the restaurant descriptors plus noise, one distinct
// histogram each; built once per size and shared by both searches.
struct Memories {
  std::unique_ptr<PerceptualMemory> memory;
  std::unique_ptr<faiss::IndexFlat> faiss;
  double top1_agreement = -1;  // measured once, on first use
  size_t agreement_queries = 0;
};

const std::vector<ObjectView>& QueryViews() {
  static const auto* views = [] {
    auto* out = new std::vector<ObjectView>();
    for (const std::vector<float>& q : Queries()) out->push_back({q});
    return out;
  }();
  return *views;
}

Memories& MemoriesOf(size_t size) {
  static std::map<size_t, Memories>* all = new std::map<size_t, Memories>();
  auto it = all->find(size);
  if (it != all->end()) return it->second;
  Memories& m = (*all)[size];
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.0f, 0.002f);
  std::vector<float> rows;
  rows.reserve(size * kDimension);
  RecognitionOptions options;  // GOOD-15, Manhattan, shape only
  m.memory = *PerceptualMemory::Create(options);
  for (size_t i = 0; i < size; ++i) {
    ObjectView view;
    view.shape = Queries()[i % Queries().size()];
    for (float& v : view.shape) v = std::max(0.0f, v + noise(rng));
    rows.insert(rows.end(), view.shape.begin(), view.shape.end());
    (void)m.memory->Teach(absl::StrCat("c", i % 20), std::move(view), {});
  }
  m.faiss = std::make_unique<faiss::IndexFlat>(kDimension, faiss::METRIC_L1);
  m.faiss->add(static_cast<faiss::Index::idx_t>(size), rows.data());
  return m;
}

void Counters(benchmark::State& state, size_t size,
              size_t queries_per_iteration) {
  state.counters["instances"] = static_cast<double>(size);
  // The float data a plain scan reads: the common yardstick.
  state.counters["float_GB/s"] = benchmark::Counter(
      static_cast<double>(size) * kDimension * sizeof(float) *
          queries_per_iteration * state.iterations() / 1e9,
      benchmark::Counter::kIsRate);
}

// The share of queries whose top-1 distance equals FAISS's exact float
// search: all 1,200 restaurant views up to 100,000 instances, 200 beyond
// (FAISS needs ~0.5 s a query there).
void MeasureAgreement(Memories& m, size_t size) {
  if (m.top1_agreement >= 0) return;
  const size_t count = size > 100000 ? 200 : QueryViews().size();
  std::vector<float> flat;
  for (size_t i = 0; i < count; ++i) {
    flat.insert(flat.end(), Queries()[i].begin(), Queries()[i].end());
  }
  std::vector<float> distances(count);
  std::vector<faiss::Index::idx_t> labels(count);
  m.faiss->search(static_cast<faiss::Index::idx_t>(count), flat.data(), 1,
                  distances.data(), labels.data());
  size_t agree = 0;
  for (size_t first = 0; first < count; first += 64) {
    std::vector<RecognitionQuery> batch;
    for (size_t i = first; i < std::min(count, first + 64); ++i) {
      batch.push_back({&QueryViews()[i], 1});
    }
    const auto results = m.memory->RecognizeBatch(batch);
    for (size_t i = 0; i < results.size(); ++i) {
      const float exact = distances[first + i];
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
  // objmem reads one byte per value (704 with padding) once per batch.
  state.counters["scanned_GB/s"] = benchmark::Counter(
      static_cast<double>(size) * 704 * state.iterations() / 1e9,
      benchmark::Counter::kIsRate);
  state.counters["top1_agreement"] = m.top1_agreement;
  state.counters["agreement_queries"] =
      static_cast<double>(m.agreement_queries);
  Counters(state, size, batch);
}

void BM_FaissIndexFlatL1(benchmark::State& state) {
  const size_t size = static_cast<size_t>(state.range(0));
  const size_t batch = static_cast<size_t>(state.range(1));
  Memories& m = MemoriesOf(size);
  std::vector<float> queries;
  for (size_t b = 0; b < batch; ++b) {
    const std::vector<float>& q = Queries()[b % Queries().size()];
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
