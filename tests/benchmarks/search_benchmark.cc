// objmem's exact search side by side with FAISS in one process: IndexFlat
// (METRIC_L1, exact) and IndexHNSWFlat (L1, approximate) on the same
// memories. Run with
//   search_benchmark [--dataset DIR] [--hnsw-max N] [--queries N]
//       --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
//
// A memory of N instances is N re-observations of the dataset's views (the
// restaurant set by default, or any folder of category subfolders of
// views), as a robot seeing an object again makes them: a random 50–90 % of
// a view's points, each moved by N(0, 1 mm) in x, y and z and each colour
// channel by N(0, 2) levels, described anew. The queries are fresh
// re-observations, none of them in the memory. The memories are loaded as
// a replica loads its store (BeginBulkInsert … EndBulkInsert).
//
// Counters of BM_Objmem: rows_bounded, the mean share of the memory a query
// bounded (the rest its balls ruled out); rows_measured, the rows a top-1
// query measured exactly (the others its byte codes ruled out); exact_top1 and
// exact_top10, the share of --queries queries (2,048 by default) whose top-1
// id, and whose ten ids in order, equal a scan of every row; B_per_instance,
// the descriptors' RAM (float rows, byte indexes with the exact values they
// keep, balls) per instance; load_s, the bulk load's grouping.
// BM_TeachAndDelete times a write's hold of the memory (max_ms), the
// longest Teach while it grew (grow_max_ms), and the longest a reader
// asking every 100 µs meanwhile waited for the memory
// (grow_reader_wait_max_ms: what growing paused a search for). BM_Regroup
// measures the regrouping of a memory thinned by deletions (see there).
// BM_FaissHnsw reports recall_at_1 against the same exact answers,
// at efSearch 16 (FAISS's default) and 256.
//
// The memories use the service's default configuration, or the one
// OBJMEM_SEARCH_CONFIG gives in its text form ("descriptor=good bins=15
// ... color_space=none ..."). FAISS searches the same distance where it is
// an L1 over one vector: [(1 − w)·shape, w·colour histogram] (shape only
// when w = 0); it has no HSV equation, so colour constancy configurations
// run objmem alone. objmem spreads a batch's queries over both cores
// (WorkerPool); FAISS batches use OpenMP on both cores.
#include <benchmark/benchmark.h>
#include <faiss/IndexFlat.h>
#include <faiss/IndexHNSW.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <map>
#include <random>
#include <set>
#include <thread>

#include "absl/strings/str_cat.h"
#include "memory/perceptual_memory.h"
#include "memory/worker_pool.h"
#include "recognition/object_view.h"
#include "tests/test_data.h"

namespace objmem {
namespace {

struct Flags {
  std::string dataset;  // empty: the restaurant set, or the samples
  size_t hnsw_max = 200000;
  size_t queries = 2048;
};
Flags& flags() {
  static Flags f;
  return f;
}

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

// The dataset's views, prepared, and their categories.
struct Dataset {
  std::vector<PointCloud> clouds;
  std::vector<std::string> labels;
};
const Dataset& Views() {
  static const Dataset* dataset = [] {
    auto* d = new Dataset();
    const std::string root =
        !flags().dataset.empty()
            ? flags().dataset
            : testing::DatasetRoot().value_or(testing::SampleDataDir());
    for (const std::string& view : testing::DatasetViews(root)) {
      d->clouds.push_back(testing::LoadView(root + "/" + view));
      d->labels.push_back(view.substr(0, view.find('/')));
    }
    if (d->clouds.empty()) {
      std::fprintf(stderr, "no views under %s\n", root.c_str());
      std::exit(2);
    }
    std::fprintf(stderr, "%zu views from %s\n", d->clouds.size(), root.c_str());
    return d;
  }();
  return *dataset;
}

// Re-observation `seed` of view seed % views: the view seen again.
ObjectView Reobservation(uint64_t seed) {
  const Dataset& d = Views();
  const PointCloud& view = d.clouds[seed % d.clouds.size()];
  for (uint64_t attempt = 0;; ++attempt) {
    std::mt19937_64 rng(seed * 7919 + attempt);
    std::uniform_real_distribution<double> share(0.5, 0.9), unit(0.0, 1.0);
    std::normal_distribution<float> jitter(0.0f, 0.001f), tint(0.0f, 2.0f);
    const double keep = share(rng);
    PointCloud seen;
    for (size_t p = 0; p < view.size(); ++p) {
      if (unit(rng) >= keep) continue;
      for (int k = 0; k < 3; ++k) {
        seen.xyz.push_back(view.xyz[3 * p + k] + jitter(rng));
      }
      for (int k = 0; k < 3 && view.has_color(); ++k) {
        const float c = static_cast<float>(view.rgb[3 * p + k]) + tint(rng);
        seen.rgb.push_back(static_cast<uint8_t>(
            std::lround(std::min(255.0f, std::max(0.0f, c)))));
      }
    }
    absl::StatusOr<ObjectView> described =
        DescribeObjectView(std::move(seen), Configuration());
    if (described.ok()) return *std::move(described);
  }
}

// `count` re-observations from seed `first` on, described over the cores.
std::vector<ObjectView> Reobservations(uint64_t first, size_t count) {
  std::vector<ObjectView> out(count);
  constexpr size_t kChunk = 256;
  WorkerPool::Shared().ParallelFor(
      (count + kChunk - 1) / kChunk, [&](size_t c) {
        const size_t end = std::min(count, (c + 1) * kChunk);
        for (size_t i = c * kChunk; i < end; ++i) {
          out[i] = Reobservation(first + i);
        }
      });
  return out;
}

// The queries: fresh re-observations (seeds far above any memory's).
const std::vector<ObjectView>& Queries() {
  static const auto* queries = new std::vector<ObjectView>(
      Reobservations(uint64_t{1} << 40, flags().queries));
  return *queries;
}

// The view as FAISS sees it: one vector whose L1 is the weighted distance.
void AppendFaissVector(const ObjectView& view, std::vector<float>& out) {
  const float w = Configuration().color_weight;
  for (float v : view.shape) out.push_back((1 - w) * v);
  if (w > 0) {
    for (float v : view.color) out.push_back(w * v);
  }
}

size_t FaissDimension() {
  std::vector<float> v;
  AppendFaissVector(Queries().front(), v);
  return v.size();
}

std::vector<float> FaissQueries(size_t count) {
  std::vector<float> out;
  for (size_t i = 0; i < count; ++i) {
    AppendFaissVector(Queries()[i % Queries().size()], out);
  }
  return out;
}

// Milliseconds from `began` until now.
double MillisecondsSince(std::chrono::steady_clock::time_point began) {
  return std::chrono::duration<double, std::milli>(
             std::chrono::steady_clock::now() - began)
      .count();
}

// N instances, built once per size and shared by the searches.
struct Memories {
  std::unique_ptr<PerceptualMemory> memory;
  std::vector<float> faiss_rows;  // N vectors of FaissDimension()
  std::unique_ptr<faiss::IndexFlat> faiss;
  std::unique_ptr<faiss::IndexHNSWFlat> hnsw;
  double load_seconds = 0, hnsw_build_seconds = 0;
  // While the memory grew to N (rows appended by Teach in a bulk insert),
  // the longest a reader waited for it: what the writes as the memory grew
  // paused a search for. And the longest Teach call (its own frees after
  // the lock included).
  double longest_reader_wait_ms = 0;
  double longest_growing_ms = 0;
  // Measured once: each query's ten nearest by a scan of every row.
  std::vector<std::vector<InstanceId>> exact;
  double exact_top1 = 0, exact_top10 = 0, rows_bounded = 0, rows_measured = 0;
};

Memories& MemoriesOf(size_t size) {
  static std::map<size_t, Memories>* all = new std::map<size_t, Memories>();
  auto it = all->find(size);
  if (it != all->end()) return it->second;
  Memories& m = (*all)[size];
  m.memory = *PerceptualMemory::Create(Configuration());
  const bool faiss = FaissSearchesIt();
  if (faiss) m.faiss_rows.reserve(size * FaissDimension());
  m.memory->BeginBulkInsert();
  constexpr size_t kPart = 65536;  // described at a time
  for (size_t first = 0; first < size; first += kPart) {
    std::vector<ObjectView> part =
        Reobservations(first, std::min(kPart, size - first));
    // A reader asks every 100 µs while this part is taught.
    std::atomic<bool> taught{false};
    std::thread reader([&] {
      while (!taught.load()) {
        const auto began = std::chrono::steady_clock::now();
        benchmark::DoNotOptimize(m.memory->size());
        m.longest_reader_wait_ms =
            std::max(m.longest_reader_wait_ms, MillisecondsSince(began));
        std::this_thread::sleep_for(std::chrono::microseconds(100));
      }
    });
    for (size_t i = 0; i < part.size(); ++i) {
      if (faiss) AppendFaissVector(part[i], m.faiss_rows);
      const size_t view = (first + i) % Views().clouds.size();
      const auto began = std::chrono::steady_clock::now();
      (void)m.memory->Teach(Views().labels[view], std::move(part[i]), {});
      m.longest_growing_ms =
          std::max(m.longest_growing_ms, MillisecondsSince(began));
    }
    taught = true;
    reader.join();
  }
  const auto start = std::chrono::steady_clock::now();
  m.memory->EndBulkInsert();
  m.load_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  if (faiss) {
    m.faiss = std::make_unique<faiss::IndexFlat>(
        static_cast<faiss::Index::idx_t>(FaissDimension()), faiss::METRIC_L1);
    m.faiss->add(static_cast<faiss::Index::idx_t>(size), m.faiss_rows.data());
    // Kept for HNSW only: at a million, a third copy would not fit in RAM.
    if (size > flags().hnsw_max) m.faiss_rows = {};
  }

  // Exactness: the balls' answers against a scan of every row of the same
  // memory (its state in a bulk insert), ten neighbours per query.
  std::vector<RecognitionQuery> queries;
  for (const ObjectView& q : Queries()) queries.push_back({&q, 10});
  const auto balls = m.memory->RecognizeBatch(queries);
  m.memory->BeginBulkInsert();
  const auto scan = m.memory->RecognizeBatch(queries);
  m.memory->EndBulkInsert();
  size_t top1 = 0, top10 = 0;
  for (size_t q = 0; q < queries.size(); ++q) {
    std::vector<InstanceId> got, expected;
    for (const Neighbour& n : balls[q]->neighbours) got.push_back(n.id);
    for (const Neighbour& n : scan[q]->neighbours) expected.push_back(n.id);
    top1 += !got.empty() && !expected.empty() && got[0] == expected[0];
    top10 += got == expected;
    m.exact.push_back(std::move(expected));
  }
  m.exact_top1 = static_cast<double>(top1) / queries.size();
  m.exact_top10 = static_cast<double>(top10) / queries.size();
  // The share a single top-1 query bounds.
  double bounded = 0, measured = 0;
  for (const RecognitionQuery& q : queries) {
    SearchStats stats;
    if (!m.memory->Recognize(*q.view, 1, {}, &stats).ok()) std::abort();
    bounded += static_cast<double>(stats.rows_bounded);
    measured += static_cast<double>(stats.rows_measured);
  }
  m.rows_bounded =
      bounded / static_cast<double>(queries.size()) / static_cast<double>(size);
  m.rows_measured = measured / static_cast<double>(queries.size());
  return m;
}

void Counters(benchmark::State& state, size_t size) {
  state.counters["instances"] = static_cast<double>(size);
}

void BM_Objmem(benchmark::State& state) {
  const size_t size = static_cast<size_t>(state.range(0));
  const size_t batch = static_cast<size_t>(state.range(1));
  const int top_k = static_cast<int>(state.range(2));
  Memories& m = MemoriesOf(size);
  std::vector<RecognitionQuery> queries(batch);
  size_t next = 0;
  for (auto _ : state) {
    for (RecognitionQuery& query : queries) {
      query = {&Queries()[next++ % Queries().size()], top_k};
    }
    benchmark::DoNotOptimize(m.memory->RecognizeBatch(queries));
  }
  state.counters["rows_bounded"] = m.rows_bounded;
  state.counters["rows_measured"] = m.rows_measured;
  state.counters["exact_top1"] = m.exact_top1;
  state.counters["exact_top10"] = m.exact_top10;
  state.counters["exact_queries"] = static_cast<double>(m.exact.size());
  state.counters["B_per_instance"] =
      static_cast<double>(m.memory->DescriptorBytes()) /
      static_cast<double>(size);
  state.counters["load_s"] = m.load_seconds;
  Counters(state, size);
}

// A write's pause: a Teach of a fresh re-observation then the Delete of
// it, each holding the memory's writer lock (searches wait meanwhile);
// max_ms is the longest pair, grow_max_ms the longest Teach while the
// memory grew to its size.
void BM_TeachAndDelete(benchmark::State& state) {
  const size_t size = static_cast<size_t>(state.range(0));
  Memories& m = MemoriesOf(size);
  double longest = 0;
  size_t next = 0;
  for (auto _ : state) {
    ObjectView view = Queries()[next++ % Queries().size()];
    const auto start = std::chrono::steady_clock::now();
    const absl::StatusOr<InstanceId> id =
        m.memory->Teach("written", std::move(view), {});
    if (id.ok()) (void)m.memory->DeleteInstance(*id);
    longest = std::max(longest, MillisecondsSince(start));
  }
  state.counters["max_ms"] = longest;
  state.counters["grow_max_ms"] = m.longest_growing_ms;
  state.counters["grow_reader_wait_max_ms"] = m.longest_reader_wait_ms;
  Counters(state, size);
}

// A memory most of which is deleted: N re-observations grouped in bulk,
// then 90 % of them deleted at random, which leaves most balls with a few
// rows each (BallIndex::Degraded). One copy regroups in the background at
// the default pace; the other is created with a pause of a day between
// steps, so it stays degraded. The loop times a query against the
// regrouped copy; degraded_ms is the mean of the same queries against the
// other. balls_* count the balls: grouped in bulk, degraded, regrouped;
// regroup_s is the time from the first deletion until the new balls are in
// place, and search_max_ms the longest of the queries a robot asked all
// along (each waits for any hold of the writer lock: a deletion's, or a
// regrouping step's; three threads share the two cores). same_top1 is the
// share of queries whose top-1 id the two copies agree on (both exact: 1).
void BM_Regroup(benchmark::State& state) {
  const size_t size = static_cast<size_t>(state.range(0));
  std::unique_ptr<PerceptualMemory> regrouped =
      *PerceptualMemory::Create(Configuration());
  std::unique_ptr<PerceptualMemory> degraded = *PerceptualMemory::Create(
      Configuration(), RegroupPace{.pause = std::chrono::hours(24)});
  std::vector<InstanceId> ids;
  regrouped->BeginBulkInsert();
  degraded->BeginBulkInsert();
  constexpr size_t kPart = 65536;
  for (size_t first = 0; first < size; first += kPart) {
    std::vector<ObjectView> part =
        Reobservations(first, std::min(kPart, size - first));
    for (size_t i = 0; i < part.size(); ++i) {
      const std::string& label =
          Views().labels[(first + i) % Views().labels.size()];
      ids.push_back(*regrouped->Teach(label, part[i], {}));
      const Instance instance{ids.back(), label, std::move(part[i]), {}};
      (void)degraded->Insert({&instance, 1});
    }
  }
  regrouped->EndBulkInsert();
  degraded->EndBulkInsert();
  const size_t grouped = regrouped->Balls().balls;
  std::mt19937 rng(25);
  std::shuffle(ids.begin(), ids.end(), rng);
  ids.resize(size * 9 / 10);
  for (InstanceId id : ids) (void)degraded->DeleteInstance(id);
  // A robot asks all along, while the memory is thinned and regrouped.
  std::atomic<bool> done{false};
  double search_max = 0;
  std::thread robot([&] {
    for (size_t q = 0; !done.load(); ++q) {
      const auto began = std::chrono::steady_clock::now();
      benchmark::DoNotOptimize(
          regrouped->Recognize(Queries()[q % Queries().size()], 1));
      search_max = std::max(search_max, MillisecondsSince(began));
    }
  });
  const auto start = std::chrono::steady_clock::now();
  for (InstanceId id : ids) (void)regrouped->DeleteInstance(id);
  while (regrouped->Balls().regrouping) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const double regroup_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  done = true;
  robot.join();
  size_t same = 0;
  for (const ObjectView& query : Queries()) {
    same += degraded->Recognize(query, 1)->neighbours[0].id ==
            regrouped->Recognize(query, 1)->neighbours[0].id;
  }
  const auto degraded_only = std::chrono::steady_clock::now();
  for (const ObjectView& query : Queries()) {
    benchmark::DoNotOptimize(degraded->Recognize(query, 1));
  }
  const double degraded_ms =
      MillisecondsSince(degraded_only) / static_cast<double>(Queries().size());
  size_t next = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        regrouped->Recognize(Queries()[next++ % Queries().size()], 1));
  }
  state.counters["balls_grouped"] = static_cast<double>(grouped);
  state.counters["balls_degraded"] =
      static_cast<double>(degraded->Balls().balls);
  state.counters["balls_regrouped"] =
      static_cast<double>(regrouped->Balls().balls);
  state.counters["regroup_s"] = regroup_s;
  state.counters["search_max_ms"] = search_max;
  state.counters["degraded_ms"] = degraded_ms;
  state.counters["same_top1"] =
      static_cast<double>(same) / static_cast<double>(Queries().size());
  Counters(state, size - ids.size());
}

void BM_FaissIndexFlatL1(benchmark::State& state) {
  const size_t size = static_cast<size_t>(state.range(0));
  const size_t batch = static_cast<size_t>(state.range(1));
  if (!FaissSearchesIt()) {
    state.SkipWithError("FAISS has no L1 form of this configuration");
    return;
  }
  Memories& m = MemoriesOf(size);
  const std::vector<float> queries = FaissQueries(batch);
  std::vector<float> distances(batch);
  std::vector<faiss::Index::idx_t> labels(batch);
  for (auto _ : state) {
    m.faiss->search(static_cast<faiss::Index::idx_t>(batch), queries.data(), 1,
                    distances.data(), labels.data());
  }
  Counters(state, size);
}

// HNSW over the same L1 vectors (M = 32, efConstruction 40, FAISS's
// defaults but M), one query at a time, at efSearch state.range(1).
void BM_FaissHnsw(benchmark::State& state) {
  const size_t size = static_cast<size_t>(state.range(0));
  const int ef = static_cast<int>(state.range(1));
  if (!FaissSearchesIt()) {
    state.SkipWithError("FAISS has no L1 form of this configuration");
    return;
  }
  if (size > flags().hnsw_max) {
    state.SkipWithError("larger than --hnsw-max");
    return;
  }
  Memories& m = MemoriesOf(size);
  if (!m.hnsw) {
    const auto start = std::chrono::steady_clock::now();
    m.hnsw = std::make_unique<faiss::IndexHNSWFlat>(
        static_cast<int>(FaissDimension()), 32, faiss::METRIC_L1);
    m.hnsw->add(static_cast<faiss::Index::idx_t>(size), m.faiss_rows.data());
    m.hnsw_build_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
            .count();
  }
  m.hnsw->hnsw.efSearch = ef;
  // Recall: the share of queries whose first answer is the exact top-1
  // (ids are rows + 1: the memory was built without deletions).
  const std::vector<float> all = FaissQueries(Queries().size());
  std::vector<float> distances(Queries().size());
  std::vector<faiss::Index::idx_t> labels(Queries().size());
  m.hnsw->search(static_cast<faiss::Index::idx_t>(Queries().size()), all.data(),
                 1, distances.data(), labels.data());
  size_t hits = 0;
  for (size_t q = 0; q < Queries().size(); ++q) {
    hits += labels[q] + 1 == m.exact[q][0];
  }
  size_t next = 0;
  const size_t dimension = FaissDimension();
  for (auto _ : state) {
    const float* query = all.data() + (next++ % Queries().size()) * dimension;
    m.hnsw->search(1, query, 1, distances.data(), labels.data());
  }
  state.counters["recall_at_1"] =
      static_cast<double>(hits) / static_cast<double>(Queries().size());
  state.counters["build_s"] = m.hnsw_build_seconds;
  Counters(state, size);
}

// ForgetCategory's hold of the writer lock (PerceptualMemory's header: a
// whole category in one hold): each iteration forgets the next of the
// memory's categories (the dataset's 20, so about 5 % of the rows each),
// timing the call (hold_ms, the lock taken at its start and released at its
// end) while a reader asks every 100 µs (reader_wait_max_ms: the longest
// a search waited). Run it last: it empties the shared memory as it goes.
void BM_ForgetCategory(benchmark::State& state) {
  const size_t size = static_cast<size_t>(state.range(0));
  Memories& m = MemoriesOf(size);
  std::set<std::string> labels(Views().labels.begin(), Views().labels.end());
  static std::map<size_t, size_t>* forgotten_of =
      new std::map<size_t, size_t>();
  double hold = 0, reader_wait = 0, forgotten = 0;
  for (auto _ : state) {
    auto label = labels.begin();
    std::advance(label, (*forgotten_of)[size]++ % labels.size());
    std::atomic<bool> done{false};
    double longest_wait = 0;
    std::thread reader([&] {
      while (!done.load()) {
        const auto began = std::chrono::steady_clock::now();
        benchmark::DoNotOptimize(m.memory->size());
        longest_wait = std::max(longest_wait, MillisecondsSince(began));
        std::this_thread::sleep_for(std::chrono::microseconds(100));
      }
    });
    const auto start = std::chrono::steady_clock::now();
    const absl::StatusOr<size_t> count = m.memory->ForgetCategory(*label);
    const double held = MillisecondsSince(start);
    done = true;
    reader.join();
    if (!count.ok()) {
      state.SkipWithError(std::string(count.status().message()).c_str());
      return;
    }
    hold = std::max(hold, held);
    reader_wait = std::max(reader_wait, longest_wait);
    forgotten += static_cast<double>(*count);
  }
  state.counters["hold_ms"] = hold;
  state.counters["reader_wait_max_ms"] = reader_wait;
  state.counters["forgotten"] =
      forgotten / static_cast<double>(state.iterations());
  Counters(state, size);
}

// One neighbour, in batches of 1 and 64; and one query of the review
// queue's kDoubtNeighbours (5), the server's search whatever a caller asks.
void Sizes(benchmark::internal::Benchmark* b) {
  for (int64_t size : {1000, 10000, 100000, 200000, 1000000}) {
    for (int64_t batch : {1, 64}) b->Args({size, batch, 1});
    b->Args({size, 1, 5});
  }
  b->Unit(benchmark::kMillisecond)->ArgNames({"instances", "batch", "top_k"});
}
void HnswSizes(benchmark::internal::Benchmark* b) {
  for (int64_t size : {1000, 10000, 100000, 200000, 1000000}) {
    for (int64_t ef : {16, 256}) b->Args({size, ef});
  }
  b->Unit(benchmark::kMillisecond)->ArgNames({"instances", "efSearch"});
}
BENCHMARK(BM_Objmem)->Apply(Sizes);
BENCHMARK(BM_TeachAndDelete)
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(100000)
    ->Arg(200000)
    ->Arg(1000000)
    ->Unit(benchmark::kMillisecond)
    ->ArgName("instances");
BENCHMARK(BM_Regroup)
    ->Arg(100000)
    ->Arg(200000)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2048)
    ->ArgName("instances");
BENCHMARK(BM_FaissIndexFlatL1)->Apply(Sizes);
BENCHMARK(BM_ForgetCategory)
    ->Arg(100000)
    ->Arg(1000000)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->ArgName("instances");
BENCHMARK(BM_FaissHnsw)->Apply(HnswSizes);

// Takes this benchmark's own flags out of argv before Google Benchmark
// reads the rest.
void ParseFlags(int& argc, char** argv) {
  int out = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const auto value = [&](const char* name) -> const char* {
      const std::string prefix = std::string(name) + "=";
      if (arg.rfind(prefix, 0) == 0) return argv[i] + prefix.size();
      if (arg == name && i + 1 < argc) return argv[++i];
      return nullptr;
    };
    if (const char* v = value("--dataset")) {
      flags().dataset = v;
    } else if (const char* v = value("--hnsw-max")) {
      flags().hnsw_max = std::strtoull(v, nullptr, 10);
    } else if (const char* v = value("--queries")) {
      flags().queries = std::max<size_t>(1, std::strtoull(v, nullptr, 10));
    } else {
      argv[out++] = argv[i];
    }
  }
  argc = out;
}

}  // namespace
}  // namespace objmem

int main(int argc, char** argv) {
  objmem::ParseFlags(argc, argv);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
