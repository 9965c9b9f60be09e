#include "tests/test_data.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "cloud_io/cloud_io.h"
#include "recognition/cloud_validation.h"

namespace objmem::testing {

TempDir::TempDir() {
  std::random_device random;
  path_ = (std::filesystem::temp_directory_path() /
           ("objmem_test_" + std::to_string(getpid()) + "_" +
            std::to_string(random())))
              .string();
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ignored;
  std::filesystem::remove_all(path_, ignored);
}
namespace fs = std::filesystem;

std::optional<std::string> DatasetRoot() {
  const char* env = std::getenv("OBJMEM_DATASET");
  const std::string root =
      env != nullptr ? env
                     : std::string(OBJMEM_SHARED_DIR) + "/datasets/restaurant";
  if (!fs::is_directory(root)) return std::nullopt;
  return root;
}

std::optional<std::string> GoldenGoodDir() {
  const std::string dir = std::string(OBJMEM_SHARED_DIR) + "/golden/good";
  if (!fs::is_directory(dir)) return std::nullopt;
  return dir;
}

std::optional<std::string> RealScenePath() {
  const std::string path =
      std::string(OBJMEM_SHARED_DIR) +
      "/datasets/scenes/table_scene_mug_stereo_textured.pcd";
  if (!fs::is_regular_file(path)) return std::nullopt;
  return path;
}

bool DatasetRequired() {
  const char* env = std::getenv("OBJMEM_REQUIRE_DATASET");
  return env != nullptr && std::string(env) == "1";
}

std::string SampleDataDir() { return OBJMEM_TEST_DATA_DIR; }

std::vector<std::string> DatasetViews(const std::string& root) {
  std::vector<std::string> views;
  for (const fs::directory_entry& entry :
       fs::recursive_directory_iterator(root)) {
    if (entry.is_regular_file() && entry.path().extension() == ".pcd") {
      views.push_back(fs::relative(entry.path(), root).string());
    }
  }
  std::sort(views.begin(), views.end());
  return views;
}

PointCloud LoadView(const std::string& path) {
  absl::StatusOr<PointCloud> cloud = LoadPointCloudFile(path);
  EXPECT_TRUE(cloud.ok()) << cloud.status();
  if (!cloud.ok()) return {};
  absl::StatusOr<PointCloud> prepared = PrepareCloud(*std::move(cloud));
  EXPECT_TRUE(prepared.ok()) << prepared.status();
  return prepared.ok() ? *std::move(prepared) : PointCloud{};
}

int RunCommand(const std::string& command, std::string& output) {
  output.clear();
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return -1;
  char buffer[4096];
  for (size_t n; (n = fread(buffer, 1, sizeof(buffer), pipe)) > 0;) {
    output.append(buffer, n);
  }
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string ReadTextFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string ExpectedSimdKernel() {
  if (const char* pinned = std::getenv("OBJMEM_SIMD")) return pinned;
#if defined(__x86_64__) && defined(__GNUC__)
  return __builtin_cpu_supports("avx2") ? "avx2" : "sse2";
#else
  return "portable";
#endif
}

}  // namespace objmem::testing
