// Issue 42 §5: the robot's CLI as a shell runs it, a new process per call.
//   - `objmem --version`: start-up alone (the dynamic loader, static
//     initializers), beside objmem-lab's, which links the science;
//   - `objmem recognize-scene FILE` of VGA frames against a server on
//     loopback with 1,000 instances: the whole call a robot's script waits
//     for (start-up, reading and decoding the file, the call, printing).
// The frames, so that no figure rests on one: the real frame of
// shared/datasets/scenes (binary_compressed, as PCL's grabbers save), a
// central crop of it, a re-posed copy (turned 15° about the camera's
// vertical axis and moved 5 cm), and synthetic renders of 5 and 8 objects;
// each written binary_compressed. With OBJMEM_BEFORE_CLI set to another
// build's objmem, each benchmark also runs it, side by side in this run.
// BENCHMARKS.md quotes the medians of --benchmark_repetitions.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "cloud_io/cloud_io.h"
#include "evaluation/synthetic_scene.h"
#include "tests/benchmarks/benchmark_server.h"
#include "tests/test_data.h"

extern char** environ;

namespace objmem {
namespace {

// Runs `argv` with its output discarded; its exit code, or -1.
int Run(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const std::string& arg : argv)
    args.push_back(const_cast<char*>(arg.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null",
                                   O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null",
                                   O_WRONLY, 0);
  pid_t pid;
  const int rc =
      posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) != pid || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status);
}

void Measure(benchmark::State& state, const std::vector<std::string>& argv) {
  for (auto _ : state) {
    if (Run(argv) != 0) {
      state.SkipWithError("the command failed");
      return;
    }
  }
}

std::vector<PointCloud> SampleViews() {
  std::vector<PointCloud> views;
  for (const char* view :
       {"cup/cup_0", "cocacola/cocacola_0", "pepsi/pepsi_0", "plate/plate_0",
        "cup/cup_1", "fork/fork_0", "cocacola/cocacola_1", "pepsi/pepsi_1"}) {
    views.push_back(
        *LoadPointCloudFile(testing::SampleDataDir() + "/" + view + ".pcd"));
  }
  return views;
}

void Save(const SceneCloud& frame, const std::string& path) {
  pcl::PointCloud<pcl::PointXYZRGB> cloud(frame.width, frame.height);
  for (size_t i = 0; i < frame.size(); ++i) {
    pcl::PointXYZRGB& p = cloud[i];
    p.x = frame.points.xyz[3 * i];
    p.y = frame.points.xyz[3 * i + 1];
    p.z = frame.points.xyz[3 * i + 2];
    if (frame.points.has_color()) {
      p.r = frame.points.rgb[3 * i];
      p.g = frame.points.rgb[3 * i + 1];
      p.b = frame.points.rgb[3 * i + 2];
    }
  }
  cloud.is_dense = false;
  if (pcl::io::savePCDFileBinaryCompressed(path, cloud) != 0) std::abort();
}

SceneCloud Crop(const SceneCloud& frame, uint32_t width, uint32_t height) {
  SceneCloud crop;
  crop.width = width;
  crop.height = height;
  const uint32_t left = (frame.width - width) / 2;
  const uint32_t top = (frame.height - height) / 2;
  for (uint32_t row = top; row < top + height; ++row) {
    for (uint32_t column = left; column < left + width; ++column) {
      const size_t i = size_t{row} * frame.width + column;
      crop.points.xyz.insert(crop.points.xyz.end(),
                             frame.points.xyz.begin() + 3 * i,
                             frame.points.xyz.begin() + 3 * i + 3);
      crop.points.rgb.insert(crop.points.rgb.end(),
                             frame.points.rgb.begin() + 3 * i,
                             frame.points.rgb.begin() + 3 * i + 3);
    }
  }
  return crop;
}

SceneCloud Repose(SceneCloud frame) {
  const float c = std::cos(0.26f), s = std::sin(0.26f);
  for (size_t i = 0; i < frame.size(); ++i) {
    float* p = &frame.points.xyz[3 * i];
    const float x = c * p[0] + s * p[2], z = -s * p[0] + c * p[2];
    p[0] = x + 0.05f;
    p[2] = z;
  }
  return frame;
}

// The frames, written once into a folder that lives as long as the process.
std::map<std::string, std::string> Frames() {
  static testing::TempDir* dir = new testing::TempDir();
  std::map<std::string, std::string> frames;
  const std::vector<PointCloud> views = SampleViews();
  for (size_t objects : {5, 8}) {
    std::vector<const PointCloud*> placed;
    for (size_t i = 0; i < objects; ++i) placed.push_back(&views[i]);
    SyntheticSceneOptions options;
    options.gap = objects == 5 ? 0.05 : 0.03;
    const std::string path =
        dir->path() + "/synthetic_" + std::to_string(objects) + ".pcd";
    Save(RenderSyntheticScene(placed, options)->cloud, path);
    frames["synthetic_" + std::to_string(objects)] = path;
  }
  if (const std::optional<std::string> real = testing::RealScenePath()) {
    frames["real"] = *real;
    const SceneCloud frame = *LoadSceneFile(*real);
    Save(Crop(frame, 480, 360), dir->path() + "/real_crop.pcd");
    frames["real_crop"] = dir->path() + "/real_crop.pcd";
    Save(Repose(frame), dir->path() + "/real_reposed.pcd");
    frames["real_reposed"] = dir->path() + "/real_reposed.pcd";
  }
  return frames;
}

}  // namespace
}  // namespace objmem

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  std::map<std::string, std::string> binaries = {{"objmem", OBJMEM_CLI_BINARY}};
  if (const char* before = std::getenv("OBJMEM_BEFORE_CLI")) {
    binaries["before"] = before;
  }
  for (const auto& [name, binary] : binaries) {
    benchmark::RegisterBenchmark(
        ("BM_Version/" + name).c_str(),
        [binary](benchmark::State& state) {
          objmem::Measure(state, {binary, "--version"});
        })
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
  benchmark::RegisterBenchmark(
      "BM_Version/objmem-lab",
      [](benchmark::State& state) {
        objmem::Measure(state, {OBJMEM_LAB_BINARY, "--version"});
      })
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  // The server starts only when a scene benchmark is selected to run.
  static objmem::testing::BenchmarkServer* server = nullptr;
  for (const auto& [frame, path] : objmem::Frames()) {
    for (const auto& [name, binary] : binaries) {
      benchmark::RegisterBenchmark(
          ("BM_RecognizeScene/" + frame + "/" + name).c_str(),
          [binary, path](benchmark::State& state) {
            if (server == nullptr) {
              server = new objmem::testing::BenchmarkServer(
                  objmem::testing::WithScaledCopies(
                      objmem::testing::DatasetMemory(1000),
                      objmem::SampleViews(), 1000, 0.0005f, 20));
            }
            objmem::Measure(state, {binary, "recognize-scene", "--server",
                                    server->address(), path});
          })
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
    }
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
