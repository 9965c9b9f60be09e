// Issue 22 §4 and issue 44 §0: a scene's cost, over the set of frames of
// scene_frames.h (the real stereo frame; synthetic renders of 3, 5 and 10
// restaurant views; the real frame with 3 and 6 views composited on its
// table; a cluttered render with the floor in view):
//   - SegmentTableTop alone on each, beside PCL's cluster-extraction
//     tutorial on the same frame (VoxelGrid 1 cm, SAC planes removed while
//     30 % of the points remain, Euclidean clusters of 2 cm with 100 to
//     25,000 points); and PCL's organized-segmentation demo (integral-image
//     normals, OrganizedMultiPlaneSegmentation, Euclidean organized
//     components) on the real and the five-view frames;
//   - RecognizeScene of each on a real server over loopback against a
//     memory of 1,000 instances: p50 and p90 of single calls, and each
//     stage's time;
//   - after the run, a table of the set: each frame's medians, the
//     segmentation against the tutorial, and the worst case beside the
//     median over the frames;
//   - the same for an unorganized 100,000-point scene (the synthetic
//     frame's finite points, shuffled, a random 100,000 of them);
//   - 10,000 scenes in a row: the process's RSS after 1,000 and after
//     10,000 (BM_RecognizeScene_Rss; run it alone, it takes minutes);
//   - issue 43 §7, tracking sessions over TrackScenes with the synthetic
//     frame on the wire: one stream's p50/p90/p99 and frames per second,
//     one stream watched as the console watches it (the session keeping
//     each frame's points), four streams side by side, and 20,000 frames'
//     RSS with the memory 64 open sessions add (BM_TrackScenes_*).
// BENCHMARKS.md quotes the medians.
#include <benchmark/benchmark.h>
#include <pcl/ModelCoefficients.h>
#include <pcl/features/integral_image_normal.h>
#include <pcl/filters/extract_indices.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/euclidean_cluster_comparator.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/organized_connected_component_segmentation.h>
#include <pcl/segmentation/organized_multi_plane_segmentation.h>
#include <pcl/segmentation/sac_segmentation.h>
#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <random>
#include <thread>

#include "absl/strings/str_cat.h"
#include "client/memory_client.h"
#include "cloud_io/cloud_io.h"
#include "evaluation/synthetic_scene.h"
#include "recognition/cloud_validation.h"
#include "scene/table_top_segmentation.h"
#include "server/objmem_server.h"
#include "tests/benchmarks/benchmark_server.h"
#include "tests/benchmarks/scene_frames.h"
#include "tests/server/server_test_support.h"
#include "tests/test_data.h"

namespace objmem {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

// Ten views: one of each of ten categories of the dataset, else the ten
// committed samples.
const std::vector<PointCloud>& Views() {
  static const auto* views = [] {
    auto* loaded = new std::vector<PointCloud>;
    if (const std::optional<std::string> root = testing::DatasetRoot()) {
      for (const char* view :
           {"cup/cup_3", "cocacola/cocacola_7", "bowl/bowl_2", "juice/juice_11",
            "flowermug/flowermug_5", "mug/mug_4", "pepsi/pepsi_9",
            "fork/fork_2", "plate/plate_6", "yogurt/yogurt_1"}) {
        loaded->push_back(*LoadPointCloudFile(*root + "/" + view + ".pcd"));
      }
      return loaded;
    }
    for (const char* category : {"cup", "cocacola", "pepsi", "plate", "fork"}) {
      for (int k = 0; k < 2; ++k) {
        loaded->push_back(*LoadPointCloudFile(
            absl::StrCat(testing::SampleDataDir(), "/", category, "/", category,
                         "_", k, ".pcd")));
      }
    }
    return loaded;
  }();
  return *views;
}

const std::vector<testing::SceneFrame>& Frames() {
  static const auto* frames =
      new std::vector<testing::SceneFrame>(testing::SceneFrameSet(Views()));
  return *frames;
}

const SceneCloud& FrameNamed(const std::string& name) {
  for (const testing::SceneFrame& frame : Frames()) {
    if (frame.name == name) return frame.cloud;
  }
  std::abort();
}

// The five-view render the tracking and RSS benchmarks stream.
const SceneCloud& SyntheticFrame() { return FrameNamed("synthetic-5"); }
const SceneCloud& RealFrame() { return FrameNamed("real"); }

// Each frame's figures for the table printed after the run.
struct FrameFigures {
  double segment_ms = 0, tutorial_ms = 0, recognize_p50_ms = 0;
  // The same with split_touching on.
  double split_segment_ms = 0, split_recognize_p50_ms = 0;
  int objects = 0, split_objects = 0;
};
std::map<std::string, FrameFigures>& Figures() {
  static auto* figures = new std::map<std::string, FrameFigures>;
  return *figures;
}

// A random 100,000 of the synthetic frame's finite points, unorganized.
const SceneCloud& UnorganizedFrame() {
  static const SceneCloud* frame = [] {
    const SceneCloud& organized = SyntheticFrame();
    std::vector<size_t> finite;
    for (size_t i = 0; i < organized.size(); ++i) {
      if (std::isfinite(organized.points.xyz[3 * i + 2])) finite.push_back(i);
    }
    std::mt19937 random(1);
    std::shuffle(finite.begin(), finite.end(), random);
    finite.resize(std::min<size_t>(finite.size(), 100'000));
    auto* scene = new SceneCloud;
    for (size_t i : finite) {
      scene->points.xyz.insert(scene->points.xyz.end(),
                               organized.points.xyz.begin() + 3 * i,
                               organized.points.xyz.begin() + 3 * i + 3);
      scene->points.rgb.insert(scene->points.rgb.end(),
                               organized.points.rgb.begin() + 3 * i,
                               organized.points.rgb.begin() + 3 * i + 3);
    }
    scene->width = static_cast<uint32_t>(scene->size());
    scene->height = 1;
    return scene;
  }();
  return *frame;
}

Cloud::Ptr ToPcl(const SceneCloud& scene) {
  Cloud::Ptr cloud(new Cloud);
  cloud->width = scene.width;
  cloud->height = scene.height;
  cloud->is_dense = false;
  cloud->resize(scene.size());
  for (size_t i = 0; i < scene.size(); ++i) {
    (*cloud)[i].x = scene.points.xyz[3 * i];
    (*cloud)[i].y = scene.points.xyz[3 * i + 1];
    (*cloud)[i].z = scene.points.xyz[3 * i + 2];
  }
  return cloud;
}

double Percentile(std::vector<double> values, double q) {
  std::sort(values.begin(), values.end());
  return values[static_cast<size_t>(q *
                                    static_cast<double>(values.size() - 1))];
}

double MillisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(
             std::chrono::steady_clock::now() - start)
      .count();
}

void Segment(benchmark::State& state, const SceneCloud& scene,
             double* median_ms = nullptr, bool split_touching = false) {
  SceneOptions options;
  options.split_touching = split_touching;
  size_t objects = 0;
  SceneStageTimes sum;
  std::vector<double> times;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    absl::StatusOr<TableTopSegmentation> found =
        SegmentTableTop(scene, options);
    times.push_back(MillisecondsSince(start));
    objects = found->objects.size();
    sum.voxels += found->times.voxels;
    sum.plane += found->times.plane;
    sum.objects += found->times.objects;
    benchmark::DoNotOptimize(found);
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["objects"] = static_cast<double>(objects);
  state.counters["voxels_ms"] = sum.voxels / n;
  state.counters["plane_ms"] = sum.plane / n;
  state.counters["objects_ms"] = sum.objects / n;
  if (median_ms) *median_ms = Percentile(times, 0.5);
}

// PCL's cluster extraction tutorial (cluster_extraction.cpp), on the frame.
void Tutorial(benchmark::State& state, const SceneCloud& scene,
              double* median_ms) {
  const Cloud::Ptr input = ToPcl(scene);
  size_t objects = 0;
  std::vector<double> times;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    Cloud::Ptr filtered(new Cloud);
    pcl::VoxelGrid<pcl::PointXYZ> grid;
    grid.setInputCloud(input);
    grid.setLeafSize(0.01f, 0.01f, 0.01f);
    grid.filter(*filtered);
    pcl::SACSegmentation<pcl::PointXYZ> sac;
    sac.setOptimizeCoefficients(true);
    sac.setModelType(pcl::SACMODEL_PLANE);
    sac.setMethodType(pcl::SAC_RANSAC);
    sac.setMaxIterations(100);
    sac.setDistanceThreshold(0.02);
    const size_t all = filtered->size();
    while (filtered->size() > 0.3 * all) {
      pcl::PointIndices::Ptr inliers(new pcl::PointIndices);
      pcl::ModelCoefficients coefficients;
      sac.setInputCloud(filtered);
      sac.segment(*inliers, coefficients);
      if (inliers->indices.empty()) break;
      pcl::ExtractIndices<pcl::PointXYZ> extract;
      extract.setInputCloud(filtered);
      extract.setIndices(inliers);
      extract.setNegative(true);
      Cloud::Ptr rest(new Cloud);
      extract.filter(*rest);
      filtered = rest;
    }
    pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(
        new pcl::search::KdTree<pcl::PointXYZ>);
    tree->setInputCloud(filtered);
    std::vector<pcl::PointIndices> clusters;
    pcl::EuclideanClusterExtraction<pcl::PointXYZ> extraction;
    extraction.setClusterTolerance(0.02);
    extraction.setMinClusterSize(100);
    extraction.setMaxClusterSize(25'000);
    extraction.setSearchMethod(tree);
    extraction.setInputCloud(filtered);
    extraction.extract(clusters);
    times.push_back(MillisecondsSince(start));
    objects = clusters.size();
    benchmark::DoNotOptimize(clusters);
  }
  state.counters["clusters"] = static_cast<double>(objects);
  *median_ms = Percentile(times, 0.5);
}

// PCL's organized segmentation demo (organized_segmentation_demo.cpp):
// normals, planes, then Euclidean components excluding the planes' labels.
void OrganizedDemo(benchmark::State& state, const SceneCloud& scene) {
  const Cloud::Ptr input = ToPcl(scene);
  size_t objects = 0;
  for (auto _ : state) {
    pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
    pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> estimation;
    estimation.setNormalEstimationMethod(estimation.COVARIANCE_MATRIX);
    estimation.setMaxDepthChangeFactor(0.02f);
    estimation.setNormalSmoothingSize(20.0f);
    estimation.setInputCloud(input);
    estimation.compute(*normals);
    pcl::OrganizedMultiPlaneSegmentation<pcl::PointXYZ, pcl::Normal, pcl::Label>
        planes;
    planes.setMinInliers(10'000);
    planes.setAngularThreshold(0.017453 * 2.0);
    planes.setDistanceThreshold(0.02);
    planes.setInputNormals(normals);
    planes.setInputCloud(input);
    std::vector<pcl::PlanarRegion<pcl::PointXYZ>,
                Eigen::aligned_allocator<pcl::PlanarRegion<pcl::PointXYZ>>>
        regions;
    std::vector<pcl::ModelCoefficients> coefficients;
    std::vector<pcl::PointIndices> inliers, label_indices, boundaries;
    pcl::PointCloud<pcl::Label>::Ptr labels(new pcl::PointCloud<pcl::Label>);
    planes.segmentAndRefine(regions, coefficients, inliers, labels,
                            label_indices, boundaries);
    // PCL 1.13's comparator joins only points whose labels are in the set:
    // the labels of everything that is not a large plane.
    auto joinable = std::make_shared<std::set<uint32_t>>();
    for (size_t l = 0; l < label_indices.size(); ++l) {
      if (label_indices[l].indices.size() < 10'000) {
        joinable->insert(static_cast<uint32_t>(l));
      }
    }
    auto comparator = std::make_shared<
        pcl::EuclideanClusterComparator<pcl::PointXYZ, pcl::Label>>();
    comparator->setInputCloud(input);
    comparator->setLabels(labels);
    comparator->setExcludeLabels(joinable);
    comparator->setDistanceThreshold(0.01f, false);
    pcl::PointCloud<pcl::Label> components;
    std::vector<pcl::PointIndices> component_indices;
    pcl::OrganizedConnectedComponentSegmentation<pcl::PointXYZ, pcl::Label>
        segmentation(comparator);
    segmentation.setInputCloud(input);
    segmentation.segment(components, component_indices);
    objects = std::count_if(
        component_indices.begin(), component_indices.end(),
        [](const pcl::PointIndices& c) { return c.indices.size() >= 1000; });
    benchmark::DoNotOptimize(component_indices);
  }
  state.counters["components"] = static_cast<double>(objects);
}

void BM_SegmentTableTop_Unorganized100k(benchmark::State& s) {
  Segment(s, UnorganizedFrame());
}
void BM_PclOrganizedDemo_Synthetic(benchmark::State& s) {
  OrganizedDemo(s, SyntheticFrame());
}
void BM_PclOrganizedDemo_Real(benchmark::State& s) {
  OrganizedDemo(s, RealFrame());
}

// A server with 1,000 instances (the dataset's first views, or scaled
// copies of the samples), on loopback.
testing::BenchmarkServer& TheServer() {
  static auto* server = new testing::BenchmarkServer(testing::WithScaledCopies(
      testing::DatasetMemory(1000), Views(), 1000, 0.0005f, 20));
  return *server;
}

void RecognizeScene(benchmark::State& state, const SceneCloud& scene,
                    double* p50_ms = nullptr, bool split_touching = false) {
  v1::SceneOptions options;
  options.set_split_touching(split_touching);
  client::MemoryClient& client = TheServer().client();
  std::vector<double> latencies;
  v1::SceneStageTimes sum;
  int objects = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    absl::StatusOr<v1::RecognizeSceneResponse> r =
        client.RecognizeScene(scene, options);
    latencies.push_back(std::chrono::duration<double, std::milli>(
                            std::chrono::steady_clock::now() - start)
                            .count());
    if (!r.ok()) {
      state.SkipWithError(std::string(r.status().message()).c_str());
      return;
    }
    objects = r->objects_size();
    sum.set_voxels(sum.voxels() + r->times().voxels());
    sum.set_plane(sum.plane() + r->times().plane());
    sum.set_objects(sum.objects() + r->times().objects());
    sum.set_describe(sum.describe() + r->times().describe());
    sum.set_search(sum.search() + r->times().search());
  }
  const double n = static_cast<double>(latencies.size());
  state.counters["p50_ms"] = Percentile(latencies, 0.5);
  state.counters["p90_ms"] = Percentile(latencies, 0.9);
  state.counters["objects"] = objects;
  if (p50_ms) *p50_ms = Percentile(latencies, 0.5);
  state.counters["voxels_ms"] = sum.voxels() / n;
  state.counters["plane_ms"] = sum.plane() / n;
  state.counters["objects_ms"] = sum.objects() / n;
  state.counters["describe_ms"] = sum.describe() / n;
  state.counters["search_ms"] = sum.search() / n;
}

void BM_RecognizeScene_Unorganized100k(benchmark::State& s) {
  RecognizeScene(s, UnorganizedFrame());
}

// The process's resident set (MB), from /proc/self/statm.
double RssMegabytes() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return static_cast<double>(resident) * sysconf(_SC_PAGESIZE) / (1 << 20);
}

// 10,000 scenes in a row through one server (in this process): RSS after
// the first 1,000 (warm) and after all.
void BM_RecognizeScene_Rss(benchmark::State& state) {
  client::MemoryClient& client = TheServer().client();
  const SceneCloud& scene = SyntheticFrame();
  double warm = 0;
  int done = 0;
  for (auto _ : state) {
    absl::StatusOr<v1::RecognizeSceneResponse> r = client.RecognizeScene(scene);
    if (!r.ok()) {
      state.SkipWithError(std::string(r.status().message()).c_str());
      return;
    }
    if (++done == 1000) warm = RssMegabytes();
  }
  state.counters["rss_after_1000_mb"] = warm;
  state.counters["rss_after_10000_mb"] = RssMegabytes();
}

// Issue 43 §7: tracking sessions through gRPC, the synthetic 640 × 480
// frame (five objects) on the wire each frame, 15 Hz stamps.
struct StreamRun {
  std::vector<double> latencies_ms;  // per frame, write to answer
  double seconds = 0;
  int objects = 0;
  std::string error;
};

// `frames` frames over one TrackScenes stream, each answered before the
// next is written (a camera's loop that waits for its answers);
// `after_frame`, when given, after each answer with the frames done.
StreamRun RunStream(v1::PerceptualMemory::Stub& stub, const std::string& robot,
                    const SceneCloud& scene, const std::string& session,
                    int frames,
                    const std::function<void(int)>& after_frame = {}) {
  StreamRun run;
  grpc::ClientContext context;
  context.AddMetadata("x-robot-id", robot);
  auto stream = stub.TrackScenes(&context);
  v1::TrackFrameRequest request = testing::TrackFrameOf(scene, session, 0);
  request.set_frame_id("camera");
  v1::TrackFrameResponse response;
  const auto start = std::chrono::steady_clock::now();
  for (int f = 0; f < frames; ++f) {
    request.set_stamp(f / 15.0);
    const auto sent = std::chrono::steady_clock::now();
    if (!stream->Write(request) || !stream->Read(&response)) {
      run.error = "the stream broke";
      break;
    }
    if (response.code() != 0) {
      run.error = response.message();
      break;
    }
    run.latencies_ms.push_back(std::chrono::duration<double, std::milli>(
                                   std::chrono::steady_clock::now() - sent)
                                   .count());
    run.objects = response.objects_size();
    if (after_frame) after_frame(f + 1);
  }
  run.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  stream->WritesDone();
  (void)stream->Finish();
  return run;
}

// One stream: p50, p90 and p99 per frame, and frames per second.
// A stream's p50/p90/p99 and frames per second as counters; false (the
// benchmark skipped with the error) when it failed.
bool Report(const StreamRun& run, benchmark::State& state) {
  if (!run.error.empty()) {
    state.SkipWithError(run.error.c_str());
    return false;
  }
  state.counters["p50_ms"] = Percentile(run.latencies_ms, 0.5);
  state.counters["p90_ms"] = Percentile(run.latencies_ms, 0.9);
  state.counters["p99_ms"] = Percentile(run.latencies_ms, 0.99);
  state.counters["frames_per_s"] =
      static_cast<double>(run.latencies_ms.size()) / run.seconds;
  return true;
}

void BM_TrackScenes_Stream(benchmark::State& state) {
  static int sessions = 0;
  for (auto _ : state) {
    StreamRun run =
        RunStream(TheServer().client().stub(), "camera", SyntheticFrame(),
                  absl::StrCat("stream-", ++sessions), 300);
    if (!Report(run, state)) return;
    state.counters["objects"] = run.objects;
  }
}

// BM_TrackScenes_Stream with a person watching it, as the console does: a
// GetSession with the points every 400 ms from another robot id, so that
// the session keeps each frame's points; watched_frames, the frames the
// watcher drew.
void BM_TrackScenes_Watched(benchmark::State& state) {
  static int sessions = 0;
  for (auto _ : state) {
    const std::string session = absl::StrCat("watched-", ++sessions);
    std::atomic<bool> done = false;
    int watched_frames = 0;
    std::thread watcher([&] {
      client::MemoryClient console(TheServer().address(), "console",
                                   std::chrono::seconds(60));
      std::optional<uint64_t> after;
      while (!done) {
        v1::GetSessionRequest get;
        get.set_robot_id("camera");
        get.set_session(session);
        get.set_include_cloud(true);
        if (after) get.set_after_frame(*after);
        absl::StatusOr<v1::GetSessionResponse> got = console.GetSession(get);
        if (got.ok() && got->has_latest() && got->cloud().xyz_size() > 0) {
          after = got->latest().frame();
          ++watched_frames;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(400));
      }
    });
    StreamRun run = RunStream(TheServer().client().stub(), "camera",
                              SyntheticFrame(), session, 300);
    done = true;
    watcher.join();
    if (!Report(run, state)) return;
    state.counters["watched_frames"] = watched_frames;
  }
}

// Four streams side by side (four cameras), each its own session and
// channel: the slowest stream's frames per second and the worst p99.
void BM_TrackScenes_FourStreams(benchmark::State& state) {
  static int sessions = 0;
  for (auto _ : state) {
    std::vector<StreamRun> runs(4);
    std::vector<std::unique_ptr<client::MemoryClient>> clients;
    for (int c = 0; c < 4; ++c) {
      clients.push_back(std::make_unique<client::MemoryClient>(
          TheServer().address(), absl::StrCat("camera-", c),
          std::chrono::seconds(60)));
    }
    std::vector<std::thread> cameras;
    for (int c = 0; c < 4; ++c) {
      cameras.emplace_back([&, c, session = ++sessions] {
        runs[c] =
            RunStream(clients[c]->stub(), absl::StrCat("camera-", c),
                      SyntheticFrame(), absl::StrCat("four-", session), 300);
      });
    }
    for (std::thread& camera : cameras) camera.join();
    double slowest = 1e9, worst_p99 = 0, worst_p50 = 0;
    for (const StreamRun& run : runs) {
      if (!run.error.empty()) {
        state.SkipWithError(run.error.c_str());
        return;
      }
      slowest = std::min(
          slowest, static_cast<double>(run.latencies_ms.size()) / run.seconds);
      worst_p99 = std::max(worst_p99, Percentile(run.latencies_ms, 0.99));
      worst_p50 = std::max(worst_p50, Percentile(run.latencies_ms, 0.5));
    }
    state.counters["slowest_frames_per_s"] = slowest;
    state.counters["worst_p50_ms"] = worst_p50;
    state.counters["worst_p99_ms"] = worst_p99;
  }
}

// 20,000 frames through one session: the process's RSS after the first
// 1,000 and every 2,500; then 64 sessions opened (three frames each, their
// tracks confirmed and their views kept) and the RSS they added, per
// session (run it alone, it takes minutes).
void BM_TrackScenes_Rss(benchmark::State& state) {
  for (auto _ : state) {
    client::MemoryClient& client = TheServer().client();
    StreamRun run =
        RunStream(client.stub(), "camera", SyntheticFrame(), "rss", 20'000,
                  [&state](int done) {
                    // After the first 1,000, and along the way, to tell a
                    // plateau from a slope.
                    if (done == 1000 || done % 2500 == 0) {
                      state.counters[absl::StrCat("rss_after_", done, "_mb")] =
                          RssMegabytes();
                    }
                  });
    if (!run.error.empty()) {
      state.SkipWithError(run.error.c_str());
      return;
    }
    const double before = RssMegabytes();
    for (int s = 0; s < 64; ++s) {
      v1::TrackFrameRequest open =
          testing::TrackFrameOf(SyntheticFrame(), absl::StrCat("idle-", s), 0);
      open.set_frame_id("camera");
      for (int f = 0; f < 3; ++f) {
        open.set_stamp(f / 15.0);
        if (!client.TrackFrame(open).ok()) {
          state.SkipWithError("a session did not open");
          return;
        }
      }
    }
    state.counters["mb_per_session"] = (RssMegabytes() - before) / 64;
  }
}

BENCHMARK(BM_PclOrganizedDemo_Synthetic)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PclOrganizedDemo_Real)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SegmentTableTop_Unorganized100k)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RecognizeScene_Unorganized100k)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(200);
BENCHMARK(BM_TrackScenes_Stream)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_TrackScenes_Watched)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_TrackScenes_FourStreams)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();
BENCHMARK(BM_TrackScenes_Rss)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_RecognizeScene_Rss)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(10'000);

// Per frame of the set: BM_SegmentTableTop/NAME, BM_PclTutorial/NAME and
// BM_RecognizeScene/NAME (200 calls), and BM_SegmentTableTop/NAME/split and
// BM_RecognizeScene/NAME/split with split_touching on.
void RegisterFrameBenchmarks() {
  for (const testing::SceneFrame& frame : Frames()) {
    const std::string name = frame.name;
    for (const bool split : {false, true}) {
      const std::string suffix = split ? "/split" : "";
      benchmark::RegisterBenchmark(
          ("BM_SegmentTableTop/" + name + suffix).c_str(),
          [name, split](benchmark::State& s) {
            FrameFigures& figures = Figures()[name];
            Segment(s, FrameNamed(name),
                    split ? &figures.split_segment_ms : &figures.segment_ms,
                    split);
          })
          ->Unit(benchmark::kMillisecond);
      benchmark::RegisterBenchmark(
          ("BM_RecognizeScene/" + name + suffix).c_str(),
          [name, split](benchmark::State& s) {
            FrameFigures& figures = Figures()[name];
            RecognizeScene(s, FrameNamed(name),
                           split ? &figures.split_recognize_p50_ms
                                 : &figures.recognize_p50_ms,
                           split);
            (split ? figures.split_objects : figures.objects) =
                static_cast<int>(s.counters["objects"]);
          })
          ->Unit(benchmark::kMillisecond)
          ->Iterations(200);
    }
    benchmark::RegisterBenchmark(("BM_PclTutorial/" + name).c_str(),
                                 [name](benchmark::State& s) {
                                   Tutorial(s, FrameNamed(name),
                                            &Figures()[name].tutorial_ms);
                                 })
        ->Unit(benchmark::kMillisecond);
  }
}

// The set's table: each frame's medians and the segmentation against the
// tutorial, plain and with split_touching, then the median and the worst
// over the frames measured.
void PrintFrameTable() {
  if (Figures().empty()) return;
  std::printf(
      "\n| frame | objects (split) | SegmentTableTop ms (split) | PCL tutorial "
      "ms | ratio (split) | RecognizeScene p50 ms (split) |\n"
      "| --- | --- | --- | --- | --- | --- |\n");
  std::vector<double> ratios, split_ratios, p50s, split_p50s;
  for (const auto& [name, f] : Figures()) {
    const auto ratio = [&](double ms) {
      return f.tutorial_ms > 0 ? ms / f.tutorial_ms : 0;
    };
    std::printf(
        "| %s | %d (%d) | %.2f (%.2f) | %.2f | %.2f (%.2f) | %.2f "
        "(%.2f) |\n",
        name.c_str(), f.objects, f.split_objects, f.segment_ms,
        f.split_segment_ms, f.tutorial_ms, ratio(f.segment_ms),
        ratio(f.split_segment_ms), f.recognize_p50_ms,
        f.split_recognize_p50_ms);
    if (ratio(f.segment_ms) > 0) ratios.push_back(ratio(f.segment_ms));
    if (ratio(f.split_segment_ms) > 0) {
      split_ratios.push_back(ratio(f.split_segment_ms));
    }
    if (f.recognize_p50_ms > 0) p50s.push_back(f.recognize_p50_ms);
    if (f.split_recognize_p50_ms > 0) {
      split_p50s.push_back(f.split_recognize_p50_ms);
    }
  }
  const auto summary = [](const char* what, std::vector<double>& values,
                          const char* unit) {
    if (values.empty()) return;
    std::printf("%s: median %.2f%s, worst %.2f%s\n", what,
                Percentile(values, 0.5), unit, Percentile(values, 1.0), unit);
  };
  summary("segmentation / tutorial", ratios, "");
  summary("segmentation / tutorial, split_touching", split_ratios, "");
  summary("RecognizeScene p50", p50s, " ms");
  summary("RecognizeScene p50, split_touching", split_p50s, " ms");
}

}  // namespace
}  // namespace objmem

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  objmem::RegisterFrameBenchmarks();
  benchmark::RunSpecifiedBenchmarks();
  objmem::PrintFrameTable();
  benchmark::Shutdown();
  return 0;
}
