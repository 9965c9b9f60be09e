// The evaluate verbs on the committed sample views, as scripts call them.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "tests/test_data.h"

namespace objmem {
namespace {

int RunCommand(const std::string& command, std::string& output) {
  output.clear();
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return -1;
  char buffer[4096];
  for (size_t n; (n = fread(buffer, 1, sizeof(buffer), pipe)) > 0;)
    output.append(buffer, n);
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(EvaluateCommandTest, OfflinePrintsAccuracyAndCachesDescriptors) {
  const std::string cache = std::filesystem::temp_directory_path() /
                            ("objmem_cache_" + std::to_string(getpid()));
  const std::string command =
      std::string(OBJMEM_CLI_BINARY) + " evaluate offline --dataset " +
      testing::SampleDataDir() +
      " --descriptor good --bins 15 --sign-mode reference --distance manhattan"
      " --color-space hsv --color-weight 0.9 --folds 2 --seed 3 --json "
      "--cache-dir " +
      cache + " 2>/dev/null";
  std::string first, second;
  ASSERT_EQ(RunCommand(command, first), 0) << first;
  const nlohmann::json a = nlohmann::json::parse(first);
  EXPECT_GE(a["accuracy"].get<double>(), 0.5);
  EXPECT_LE(a["accuracy"].get<double>(), 1.0);
  EXPECT_EQ(a["fold_accuracy"].size(), 2u);
  size_t cached = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(cache)) {
    cached += e.is_regular_file();
  }
  EXPECT_EQ(cached, 10u);  // one descriptor per sample view
  ASSERT_EQ(RunCommand(command, second), 0);
  EXPECT_EQ(nlohmann::json::parse(second)["accuracy"], a["accuracy"]);
  std::filesystem::remove_all(cache);

  std::string sweep;
  ASSERT_EQ(RunCommand(
                std::string(OBJMEM_CLI_BINARY) +
                    " evaluate offline --dataset " + testing::SampleDataDir() +
                    " --bins 5:15:5 --distance manhattan,gower --folds 2 --json"
                    " --cache-dir " +
                    cache + " 2>/dev/null",
                sweep),
            0);
  const nlohmann::json results = nlohmann::json::parse(sweep)["results"];
  ASSERT_EQ(results.size(), 6u);
  for (size_t i = 1; i < results.size(); ++i) {
    EXPECT_GE(results[i - 1]["accuracy"].get<double>(),
              results[i]["accuracy"].get<double>());
  }
  std::filesystem::remove_all(cache);
}

TEST(EvaluateCommandTest, OpenEndedPrintsTheProtocolMetrics) {
  std::string out;
  ASSERT_EQ(
      RunCommand(
          std::string(OBJMEM_CLI_BINARY) + " evaluate open-ended --dataset " +
              testing::SampleDataDir() +
              " --color-space hsv --color-weight 0.9 --runs 3 --seed 2 --json"
              " 2>/dev/null",
          out),
      0)
      << out;
  const nlohmann::json result = nlohmann::json::parse(out);
  for (const char* metric : {"nlc", "qci", "aic", "gca", "apa"}) {
    ASSERT_TRUE(result.contains(metric)) << metric;
    EXPECT_TRUE(result[metric].contains("mean"));
    EXPECT_TRUE(result[metric].contains("std"));
  }
  ASSERT_EQ(result["experiments"].size(), 3u);
  EXPECT_EQ(result["experiments"][0]["seed"], 2);
  EXPECT_EQ(result["experiments"][2]["seed"], 4);
  EXPECT_GE(result["nlc"]["mean"].get<double>(), 1.0);
  EXPECT_LE(result["nlc"]["mean"].get<double>(), 5.0);
  EXPECT_EQ(RunCommand(std::string(OBJMEM_CLI_BINARY) +
                           " evaluate open-ended --dataset " +
                           testing::SampleDataDir() + " --color-weight 2 2>&1",
                       out),
            2);
  EXPECT_NE(out.find("color_weight"), std::string::npos) << out;
}

}  // namespace
}  // namespace objmem
