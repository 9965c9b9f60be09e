// objmem's 1-NN search side by side with FAISS IndexFlat (METRIC_L1) on the
// same GOOD-15 memories, in one process. Run with
// --benchmark_repetitions=3 --benchmark_report_aggregates_only=true.
#include <benchmark/benchmark.h>
#include <faiss/IndexFlat.h>

#include <map>
#include <random>

#include "absl/strings/str_cat.h"
#include "recognition/good_descriptor.h"
#include "recognition/perceptual_memory.h"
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
  std::vector<float> rows;
  std::unique_ptr<PerceptualMemory> memory;
  std::unique_ptr<faiss::IndexFlat> faiss;
};

Memories& MemoriesOf(size_t size) {
  static std::map<size_t, Memories>* all = new std::map<size_t, Memories>();
  auto it = all->find(size);
  if (it != all->end()) return it->second;
  Memories& m = (*all)[size];
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.0f, 0.002f);
  m.rows.reserve(size * kDimension);
  RecognitionOptions options;  // GOOD-15, Manhattan, shape only
  m.memory = *PerceptualMemory::Create(options);
  for (size_t i = 0; i < size; ++i) {
    ObjectView view;
    view.shape = Queries()[i % Queries().size()];
    for (float& v : view.shape) v = std::max(0.0f, v + noise(rng));
    m.rows.insert(m.rows.end(), view.shape.begin(), view.shape.end());
    (void)m.memory->Teach(absl::StrCat("c", i % 20), std::move(view), {});
  }
  m.faiss = std::make_unique<faiss::IndexFlat>(kDimension, faiss::METRIC_L1);
  m.faiss->add(static_cast<faiss::Index::idx_t>(size), m.rows.data());
  return m;
}

void Counters(benchmark::State& state, size_t size,
              size_t queries_per_iteration) {
  state.counters["instances"] = static_cast<double>(size);
  state.counters["GB/s"] = benchmark::Counter(
      static_cast<double>(size) * kDimension * sizeof(float) *
          queries_per_iteration * state.iterations() / 1e9,
      benchmark::Counter::kIsRate);
}

void BM_Objmem(benchmark::State& state) {
  const size_t size = static_cast<size_t>(state.range(0));
  const size_t batch = static_cast<size_t>(state.range(1));
  Memories& m = MemoriesOf(size);
  size_t q = 0;
  for (auto _ : state) {
    for (size_t b = 0; b < batch; ++b) {
      ObjectView query;
      query.shape = Queries()[q++ % Queries().size()];
      benchmark::DoNotOptimize(m.memory->Recognize(query, 1));
    }
  }
  // Agreement of the top-1 with FAISS's exact float search, on 200 queries.
  int agree = 0;
  for (int i = 0; i < 200; ++i) {
    const std::vector<float>& query = Queries()[(i * 7) % Queries().size()];
    float distance;
    faiss::Index::idx_t label;
    m.faiss->search(1, query.data(), 1, &distance, &label);
    ObjectView view;
    view.shape = query;
    const float ours = m.memory->Recognize(view, 1)->distance;
    agree += std::fabs(ours - distance) <= 1e-5f * std::max(1.0f, distance);
  }
  state.counters["top1_agreement"] = agree / 200.0;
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
  for (int64_t size : {1000, 10000, 100000}) {
    for (int64_t batch : {1, 64}) b->Args({size, batch});
  }
  b->Unit(benchmark::kMillisecond)->ArgNames({"instances", "batch"});
}
BENCHMARK(BM_Objmem)->Apply(Sizes);
BENCHMARK(BM_FaissIndexFlatL1)->Apply(Sizes);

}  // namespace
}  // namespace objmem

BENCHMARK_MAIN();
