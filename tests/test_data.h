#ifndef OBJMEM_TESTS_TEST_DATA_H_
#define OBJMEM_TESTS_TEST_DATA_H_

#include <optional>
#include <string>
#include <vector>

#include "cloud/point_cloud.h"

namespace objmem::testing {

// The full restaurant dataset: $OBJMEM_DATASET, else shared/datasets/restaurant
// beside the checkout. nullopt when absent (a user's fresh clone).
std::optional<std::string> DatasetRoot();

// shared/golden/good beside the checkout, or nullopt.
std::optional<std::string> GoldenGoodDir();

// The real organized table-top frame of shared/datasets/scenes (a mug on a
// table), or nullopt when absent.
std::optional<std::string> RealScenePath();

// The committed sample views under tests/data.
std::string SampleDataDir();

// Every view of the dataset as "category/file.pcd", sorted.
std::vector<std::string> DatasetViews(const std::string& root);

// Loads and prepares a view; fails the calling test on error.
PointCloud LoadView(const std::string& path);

// Runs a shell command; returns its exit code and fills `output` with its
// standard output.
int RunCommand(const std::string& command, std::string& output);

// A fresh temporary directory, removed with everything in it at
// destruction.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// The whole file, or "" when it cannot be read.
std::string ReadTextFile(const std::string& path);

// The byte scans' kernel a test should see: OBJMEM_SIMD's where it pins one
// (the memory tests' reruns), else the best this CPU has.
std::string ExpectedSimdKernel();

}  // namespace objmem::testing

// Skips the test when the dataset is absent, unless OBJMEM_REQUIRE_DATASET=1
// (CI sets it), in which case the test fails.
#define OBJMEM_REQUIRE_DATASET(root)                                        \
  const std::optional<std::string> root = ::objmem::testing::DatasetRoot(); \
  if (!root) {                                                              \
    if (::objmem::testing::DatasetRequired()) {                             \
      FAIL() << "dataset required (OBJMEM_REQUIRE_DATASET=1) but absent";   \
    }                                                                       \
    GTEST_SKIP() << "restaurant dataset not found; set OBJMEM_DATASET";     \
  }

// The same for the real scene of shared/datasets/scenes.
#define OBJMEM_REQUIRE_REAL_SCENE(path)                                       \
  const std::optional<std::string> path = ::objmem::testing::RealScenePath(); \
  if (!path) {                                                                \
    if (::objmem::testing::DatasetRequired()) {                               \
      FAIL() << "real scene required (OBJMEM_REQUIRE_DATASET=1) but absent";  \
    }                                                                         \
    GTEST_SKIP() << "shared/datasets/scenes not found";                       \
  }

namespace objmem::testing {
bool DatasetRequired();
}

#endif  // OBJMEM_TESTS_TEST_DATA_H_
