// Benchmarks of the recognition core on the restaurant views. Run with
// --benchmark_repetitions=5 --benchmark_report_aggregates_only=true and quote
// the medians (see BENCHMARKS.md).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <limits>
#include <random>

#include "absl/strings/str_cat.h"
#include "memory/perceptual_memory.h"
#include "recognition/color_descriptor.h"
#include "recognition/distance_function.h"
#include "recognition/good_descriptor.h"
#include "recognition/pcl_baseline_descriptors.h"
#include "tests/test_data.h"

namespace objmem {
namespace {

// Every restaurant view, loaded once (or the committed samples when the
// dataset is absent).
const std::vector<PointCloud>& Views() {
  static const std::vector<PointCloud>* views = [] {
    auto* out = new std::vector<PointCloud>();
    const std::string root =
        testing::DatasetRoot().value_or(testing::SampleDataDir());
    for (const std::string& view : testing::DatasetViews(root)) {
      out->push_back(testing::LoadView(root + "/" + view));
    }
    return out;
  }();
  return *views;
}

// 20 views spread over the dataset, as in the paper's timing.
std::vector<const PointCloud*> TwentyViews() {
  std::vector<const PointCloud*> out;
  const std::vector<PointCloud>& views = Views();
  for (size_t i = 0; i < 20; ++i) out.push_back(&views[i * views.size() / 20]);
  return out;
}

// Arg 0: the reference sign mode, 1: per_axis (the service default).
void BM_Good15(benchmark::State& state) {
  const std::vector<PointCloud>& views = Views();
  GoodOptions options;
  options.bins = 15;
  options.sign_mode =
      state.range(0) == 0 ? SignMode::kReference : SignMode::kPerAxis;
  size_t i = 0, points = 0;
  for (auto _ : state) {
    const PointCloud& cloud = views[i++ % views.size()];
    points += cloud.size();
    benchmark::DoNotOptimize(ComputeGoodDescriptor(cloud, options));
  }
  state.counters["points_per_view"] =
      static_cast<double>(points) / state.iterations();
}
// The minimum over repetitions is the least noisy figure on a shared machine;
// BENCHMARKS.md quotes medians.
double Minimum(const std::vector<double>& v) {
  return *std::min_element(v.begin(), v.end());
}

BENCHMARK(BM_Good15)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMicrosecond)
    ->ComputeStatistics("min", Minimum);

// The colour descriptor beside GOOD, on the same views: HSV in each model
// (arg 0 per_point, 1 mean_color, 2 histogram 8, the service default, 3
// the uniform histogram, 4 the noise floor's).
void BM_HsvColor(benchmark::State& state) {
  const std::vector<PointCloud>& views = Views();
  ColorOptions options;
  options.space = ColorSpace::kHsv;
  options.model = static_cast<ColorModel>(state.range(0));
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        ComputeColorDescriptor(views[i++ % views.size()], options));
  }
  state.SetLabel(std::string(ColorModelName(options.model)));
}
BENCHMARK(BM_HsvColor)
    ->DenseRange(0, 4)
    ->Unit(benchmark::kMicrosecond)
    ->ComputeStatistics("min", Minimum);

void BM_Good15_Twenty(benchmark::State& state) {
  const std::vector<const PointCloud*> views = TwentyViews();
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        ComputeGoodDescriptor(*views[i++ % 20], GoodOptions{}));
  }
}
BENCHMARK(BM_Good15_Twenty)
    ->Unit(benchmark::kMicrosecond)
    ->ComputeStatistics("min", Minimum);

void BM_Esf_Twenty(benchmark::State& state) {
  const std::vector<const PointCloud*> views = TwentyViews();
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ComputeEsfDescriptor(*views[i++ % 20]));
  }
}
BENCHMARK(BM_Esf_Twenty)->Unit(benchmark::kMicrosecond)->Iterations(100);

void BM_Vfh_Twenty(benchmark::State& state) {
  const std::vector<const PointCloud*> views = TwentyViews();
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ComputeVfhDescriptor(*views[i++ % 20], 0.06));
  }
}
BENCHMARK(BM_Vfh_Twenty)->Unit(benchmark::kMicrosecond)->Iterations(40);

std::vector<float> RandomHistogram(std::mt19937& rng, size_t n) {
  std::uniform_real_distribution<float> value(0.0f, 1.0f);
  std::vector<float> h(n);
  float sum = 0;
  for (float& v : h) sum += (v = value(rng));
  for (float& v : h) v /= sum;
  return h;
}

void BM_Distance(benchmark::State& state) {
  const DistanceFunction function = kAllDistanceFunctions[state.range(0)];
  state.SetLabel(std::string(DistanceFunctionName(function)));
  std::mt19937 rng(1);
  const std::vector<float> p = RandomHistogram(rng, 675);
  const std::vector<float> q = RandomHistogram(rng, 675);
  for (auto _ : state) benchmark::DoNotOptimize(Distance(function, p, q));
}
BENCHMARK(BM_Distance)->DenseRange(0, 13)->Unit(benchmark::kNanosecond);

// 1-NN over a memory of N GOOD-15 instances built from the restaurant
// descriptors plus noise (each instance a distinct, realistic histogram).
void BM_Recognize(benchmark::State& state) {
  const size_t size = static_cast<size_t>(state.range(0));
  const std::vector<PointCloud>& views = Views();
  std::vector<std::vector<float>> descriptors;
  for (const PointCloud& cloud : views) {
    descriptors.push_back(
        ComputeGoodDescriptor(cloud, GoodOptions{})->histogram);
  }
  RecognitionOptions options;  // GOOD-15, Manhattan, shape only
  std::unique_ptr<PerceptualMemory> memory = *PerceptualMemory::Create(options);
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.0f, 0.002f);
  for (size_t i = 0; i < size; ++i) {
    ObjectView view;
    view.shape = descriptors[i % descriptors.size()];
    for (float& v : view.shape) v = std::max(0.0f, v + noise(rng));
    (void)memory->Teach(absl::StrCat("c", i % 20), std::move(view), {});
  }
  size_t i = 0;
  for (auto _ : state) {
    ObjectView query;
    query.shape = descriptors[i++ % descriptors.size()];
    benchmark::DoNotOptimize(memory->Recognize(query, 1));
  }
  state.counters["instances"] = static_cast<double>(size);
  state.counters["GB/s"] =
      benchmark::Counter(static_cast<double>(size) * 675 * sizeof(float) *
                             state.iterations() / 1e9,
                         benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Recognize)
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(100000)
    ->Unit(benchmark::kMillisecond);

// The yardstick: a plain 1-NN float scan (vectorized Manhattan over
// contiguous rows) of the same kind of memory, without the byte index.
void BM_PlainFloatScan(benchmark::State& state) {
  const size_t size = static_cast<size_t>(state.range(0));
  std::vector<std::vector<float>> descriptors;
  for (const PointCloud& cloud : Views()) {
    descriptors.push_back(
        ComputeGoodDescriptor(cloud, GoodOptions{})->histogram);
  }
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.0f, 0.002f);
  std::vector<float> rows;
  rows.reserve(size * 675);
  for (size_t i = 0; i < size; ++i) {
    for (float v : descriptors[i % descriptors.size()]) {
      rows.push_back(std::max(0.0f, v + noise(rng)));
    }
  }
  size_t i = 0;
  for (auto _ : state) {
    const std::vector<float>& query = descriptors[i++ % descriptors.size()];
    float best = std::numeric_limits<float>::infinity();
    size_t best_row = 0;
    for (size_t r = 0; r < size; ++r) {
      const float d =
          Distance(DistanceFunction::kManhattan, query,
                   std::span<const float>(rows.data() + r * 675, 675));
      if (d < best) best = d, best_row = r;
    }
    benchmark::DoNotOptimize(best_row);
  }
  state.counters["GB/s"] =
      benchmark::Counter(static_cast<double>(size) * 675 * sizeof(float) *
                             state.iterations() / 1e9,
                         benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PlainFloatScan)->Arg(100000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace objmem

BENCHMARK_MAIN();
