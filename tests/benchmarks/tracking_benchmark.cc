// What tracking adds to a frame: Tracker::Update for a frame of N objects
// (association, re-identification, fusion, the kept views), in steady
// state, on real descriptions (the service's default GOOD 15 + HSV
// histogram of the restaurant views, or the committed samples). Each frame
// the same objects, jittered by a few millimetres, each with a view of its
// own category and ten neighbours over three categories, as the server
// hands them over. Run with --benchmark_repetitions=5
// --benchmark_report_aggregates_only=true and quote the medians.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "recognition/object_view.h"
#include "recognition/recognition_options.h"
#include "tests/test_data.h"
#include "tracking/tracker.h"

namespace objmem {
namespace {

// Described views of different objects (the dataset's, spread over it).
const std::vector<ObjectView>& Views() {
  static const std::vector<ObjectView>* views = [] {
    auto* out = new std::vector<ObjectView>();
    const std::string root =
        testing::DatasetRoot().value_or(testing::SampleDataDir());
    const std::vector<std::string> names = testing::DatasetViews(root);
    for (size_t i = 0; i < 64 && i < names.size(); ++i) {
      const std::string& name = names[i * names.size() / 64];
      absl::StatusOr<ObjectView> view =
          DescribeObjectView(testing::LoadView(root + "/" + name),
                             ServiceDefaultRecognitionOptions());
      if (view.ok()) out->push_back(*std::move(view));
    }
    return out;
  }();
  return *views;
}

TrackedView Frame(const ObjectView& view, int object, std::mt19937& random) {
  std::normal_distribution<float> jitter(0, 0.003f);
  TrackedView tracked;
  const float x = 0.15f * static_cast<float>(object % 8);
  const float y = 0.15f * static_cast<float>(object / 8);
  tracked.geometry.centroid = {x + jitter(random), y + jitter(random), 1.2f};
  for (int axis = 0; axis < 3; ++axis) {
    tracked.geometry.min[axis] = tracked.geometry.centroid[axis] - 0.04f;
    tracked.geometry.max[axis] = tracked.geometry.centroid[axis] + 0.04f;
  }
  tracked.geometry.box_orientation = {0, 0, 0, 1};
  tracked.view = view;
  // Each frame's description differs a little from the last.
  for (float& value : tracked.view.shape) value *= 1 + jitter(random);
  RecognitionResult& answer = tracked.recognition;
  answer.known = true;
  const std::string categories[] = {"cup", "mug", "bowl"};
  for (int n = 0; n < 10; ++n) {
    answer.neighbours.push_back(
        {n + 1, categories[(object + (n % 4 == 3 ? 1 + n % 2 : 0)) % 3],
         0.5f + 0.02f * static_cast<float>(n)});
  }
  answer.label = answer.neighbours.front().label;
  answer.distance = answer.neighbours.front().distance;
  tracked.view_ref = "replica.0123456789abcdef0123456789abcdef";
  return tracked;
}

void BM_TrackerUpdate(benchmark::State& state) {
  const int objects = static_cast<int>(state.range(0));
  const std::vector<ObjectView>& views = Views();
  Tracker tracker(TrackerOptions{}, ServiceDefaultRecognitionOptions());
  std::mt19937 random(7);
  double stamp = 0;
  auto frame = [&] {
    std::vector<TrackedView> frame;
    for (int object = 0; object < objects; ++object) {
      frame.push_back(Frame(views[object % views.size()], object, random));
    }
    return frame;
  };
  // Steady state: every track confirmed, its views kept and its fusion
  // window full.
  for (int warm = 0; warm < 40; ++warm) {
    benchmark::DoNotOptimize(tracker.Update(stamp += 1.0 / 30, {}, frame()));
  }
  for (auto _ : state) {
    state.PauseTiming();
    std::vector<TrackedView> next = frame();
    state.ResumeTiming();
    absl::StatusOr<TrackedFrame> tracked =
        tracker.Update(stamp += 1.0 / 30, {}, std::move(next));
    benchmark::DoNotOptimize(tracked);
  }
  state.counters["tracks"] = static_cast<double>(tracker.track_count());
}
BENCHMARK(BM_TrackerUpdate)
    ->Arg(4)
    ->Arg(16)
    ->Arg(32)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace objmem

BENCHMARK_MAIN();
