// The evaluate verbs on the committed sample views, as scripts call them.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "tests/test_data.h"

namespace objmem {
namespace {

using testing::RunCommand;

TEST(EvaluateCommandTest, OfflinePrintsAccuracyAndCachesDescriptors) {
  const std::string cache = std::filesystem::temp_directory_path() /
                            ("objmem_cache_" + std::to_string(getpid()));
  const std::string command =
      std::string(OBJMEM_LAB_BINARY) + " evaluate offline --dataset " +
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
                std::string(OBJMEM_LAB_BINARY) +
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
          std::string(OBJMEM_LAB_BINARY) + " evaluate open-ended --dataset " +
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
  // Each experiment's NLC is the categories it learned, listed with their
  // views stored, and the summary is their mean.
  double nlc = 0;
  for (const nlohmann::json& experiment : result["experiments"]) {
    EXPECT_EQ(experiment["nlc"].get<size_t>(), experiment["categories"].size());
    for (const nlohmann::json& category : experiment["categories"]) {
      EXPECT_GE(category["stored"].get<int>(), 1) << category;
    }
    nlc += experiment["nlc"].get<double>();
  }
  EXPECT_DOUBLE_EQ(result["nlc"]["mean"].get<double>(), nlc / 3);
  EXPECT_EQ(RunCommand(std::string(OBJMEM_LAB_BINARY) +
                           " evaluate open-ended --dataset " +
                           testing::SampleDataDir() + " --color-weight 2 2>&1",
                       out),
            2);
  EXPECT_NE(out.find("color_weight"), std::string::npos) << out;
}

TEST(EvaluateCommandTest, PlotsAreWritten) {
  const std::string dir = std::filesystem::temp_directory_path() /
                          ("objmem_plots_" + std::to_string(getpid()));
  std::string out;
  ASSERT_EQ(
      RunCommand(std::string(OBJMEM_LAB_BINARY) +
                     " evaluate open-ended --dataset " +
                     testing::SampleDataDir() +
                     " --color-space rgb,hsv --color-weight 0:1:0.5 --runs 2"
                     " --plots " +
                     dir + " 2>&1",
                 out),
      0)
      << out;
  ASSERT_EQ(
      RunCommand(std::string(OBJMEM_LAB_BINARY) +
                     " evaluate offline --dataset " + testing::SampleDataDir() +
                     " --bins 5:10:5 --folds 2 --plots " + dir +
                     " --cache-dir " + dir + "/cache 2>&1",
                 out),
      0)
      << out;
  for (const char* figure :
       {"nlc_vs_weight", "qci_vs_weight", "aic_vs_weight", "gca_vs_categories",
        "protocol_accuracy", "instances_per_category", "offline_good_bins"}) {
    for (const char* extension : {".png", ".svg"}) {
      const std::string path = dir + "/" + figure + extension;
      ASSERT_TRUE(std::filesystem::exists(path)) << path;
      EXPECT_GT(std::filesystem::file_size(path), 1000u) << path;
    }
  }
  std::filesystem::remove_all(dir);
}

// Issue 22 §3: synthetic frames of the restaurant views, 10-fold. Most
// objects standing 5 cm apart are found whole, flat ones too, touching ones
// merge, and the found ones are mostly recognized; a figure of a rendered
// scene is written.
TEST(EvaluateCommandTest, ScenesFindAndRecognizeTheObjectsOnTheTable) {
  OBJMEM_REQUIRE_DATASET(root);
  const std::string dir = std::filesystem::temp_directory_path() /
                          ("objmem_scenes_" + std::to_string(getpid()));
  std::string out;
  ASSERT_EQ(RunCommand(std::string(OBJMEM_LAB_BINARY) +
                           " evaluate scenes --dataset " + *root +
                           " --scenes 20 --objects 3 --gap 0,0.05 --edge"
                           " --json --plots " +
                           dir,
                       out),
            0)
      << out;
  const nlohmann::json results = nlohmann::json::parse(out)["results"];
  ASSERT_EQ(results.size(), 3u);
  const nlohmann::json& touching = results[0];
  const nlohmann::json& apart = results[1];
  const nlohmann::json& edge = results[2];
  EXPECT_EQ(apart["truth"], 60);
  EXPECT_GE(apart["found"].get<int>(), 50) << apart;
  EXPECT_LE(apart["spurious"].get<int>(), 3) << apart;
  EXPECT_GE(apart["scene_accuracy"].get<double>(), 0.75) << apart;
  EXPECT_GE(apart["alone_accuracy"].get<double>(), 0.9) << apart;
  EXPECT_GT(touching["merged"].get<int>(), apart["merged"].get<int>())
      << touching;
  EXPECT_EQ(edge["placement"], "edge");
  EXPECT_GE(edge["found"].get<int>(), 45) << edge;
  // Issue 44 §2: what lies flat (plates, cutlery, 1–2 cm high) is found
  // above the floor the table's spread sets, apart and at the edge: 13 of
  // 13 here, 9 under the fixed centimetre.
  for (const nlohmann::json* row : {&apart, &edge}) {
    int flat = 0, found = 0;
    for (const char* category : {"plate", "knife", "fork", "spoon"}) {
      if (!(*row)["by_category"].contains(category)) continue;
      flat += (*row)["by_category"][category]["truth"].get<int>();
      found += (*row)["by_category"][category]["found"].get<int>();
    }
    EXPECT_GE(flat, 8) << *row;
    EXPECT_GE(found, flat * 9 / 10) << *row;
  }
  for (const char* extension : {".png", ".svg"}) {
    const std::string path = dir + "/scene" + extension;
    ASSERT_TRUE(std::filesystem::exists(path)) << path;
    EXPECT_GT(std::filesystem::file_size(path), 10'000u) << path;
  }
  EXPECT_TRUE(std::filesystem::exists(dir + "/scenes.csv"));
  std::filesystem::remove_all(dir);
}

// Issue 45 §4: on the restaurant set, with the memory knowing half the
// categories from one view each, answers the review queue ranks first are
// worth more than as many at random: more of them are mistakes, and the
// accuracy they leave is higher; the queue's usefulness orders the answers
// by how often they are wrong.
TEST(EvaluateCommandTest, ReviewedAnswersFromTheQueueAreWorthMoreThanRandom) {
  OBJMEM_REQUIRE_DATASET(root);
  std::string out;
  ASSERT_EQ(RunCommand(std::string(OBJMEM_LAB_BINARY) +
                           " evaluate review --dataset " + *root +
                           " --runs 5 --answers 10 --json 2>/dev/null",
                       out),
            0)
      << out;
  const nlohmann::json result = nlohmann::json::parse(out);
  std::map<std::string, nlohmann::json> by;
  for (const nlohmann::json& row : result["reviewers"]) {
    by[row["reviewer"].get<std::string>()] = row;
  }
  ASSERT_EQ(by.size(), 3u);
  const nlohmann::json& queue = by["queue"];
  const nlohmann::json& random = by["random"];
  const nlohmann::json& teacher = by["teacher"];
  EXPECT_DOUBLE_EQ(queue["answers"].get<double>(),
                   random["answers"].get<double>());
  EXPECT_GT(queue["corrections"].get<double>(),
            random["corrections"].get<double>());
  EXPECT_GT(queue["accuracy"].get<double>(),
            random["accuracy"].get<double>() + 0.03);
  EXPECT_DOUBLE_EQ(teacher["corrections"].get<double>(),
                   teacher["answers"].get<double>());
  EXPECT_EQ(teacher["categories"].get<double>(), 20.0);
  // The least useful answers are wrong least often, the most useful most.
  const nlohmann::json& bins = result["calibration"];
  ASSERT_GE(bins.size(), 2u);
  EXPECT_LT(bins.front()["wrong"].get<double>(),
            bins.back()["wrong"].get<double>() - 0.3);
}

TEST(EvaluateCommandTest, LightingSweepsEveryColourModelAndPlots) {
  const std::string dir = std::filesystem::temp_directory_path() /
                          ("objmem_light_" + std::to_string(getpid()));
  std::string out;
  ASSERT_EQ(RunCommand(std::string(OBJMEM_LAB_BINARY) +
                           " evaluate lighting --dataset " +
                           testing::SampleDataDir() +
                           " --change brightness,noise --folds 2 --json"
                           " --plots " +
                           dir + " 2>/dev/null",
                       out),
            0)
      << out;
  const nlohmann::json results = nlohmann::json::parse(out)["results"];
  // Shape only and 3 spaces x 5 models, under 7 brightnesses and 4 noises.
  ASSERT_EQ(results.size(), 16u * (7 + 4));
  std::map<std::string, double> recorded;  // per colour, k = 1 and sigma = 0
  for (const nlohmann::json& r : results) {
    const bool unchanged =
        (r["change"] == "brightness" && r["strength"] == 1.0) ||
        (r["change"] == "noise" && r["strength"] == 0.0);
    if (!unchanged) continue;
    const std::string colour = r["colour"];
    if (recorded.contains(colour)) {
      EXPECT_EQ(recorded[colour], r["accuracy"].get<double>()) << colour;
    }
    recorded[colour] = r["accuracy"];
  }
  EXPECT_EQ(recorded.size(), 16u);
  for (const char* extension : {".png", ".svg"}) {
    EXPECT_GT(std::filesystem::file_size(dir + "/lighting" + extension), 1000u);
  }
  EXPECT_TRUE(std::filesystem::exists(dir + "/lighting.csv"));
  std::filesystem::remove_all(dir);
}

// Views without colour (x y z only): a shape-only sweep runs cleanly (it
// once read and wrote through the empty colour array: a null-pointer load
// under the sanitizers), and a colour sweep is refused naming the view.
TEST(EvaluateCommandTest, LightingOverColourlessViewsRunsShapeOnly) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("objmem_xyz_" + std::to_string(getpid()));
  for (const char* category : {"cup", "fork", "plate"}) {
    std::filesystem::create_directories(dir / category);
    for (int i = 0; i < 2; ++i) {
      const PointCloud cloud =
          testing::LoadView(testing::SampleDataDir() + "/" + category + "/" +
                            category + "_" + std::to_string(i) + ".pcd");
      std::FILE* file = std::fopen(
          (dir / category / (std::to_string(i) + ".pcd")).c_str(), "w");
      ASSERT_NE(file, nullptr);
      std::fprintf(file,
                   "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
                   "COUNT 1 1 1\nWIDTH %zu\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
                   "POINTS %zu\nDATA ascii\n",
                   cloud.size(), cloud.size());
      for (size_t p = 0; p < cloud.size(); ++p) {
        std::fprintf(file, "%.9g %.9g %.9g\n", cloud.xyz[3 * p],
                     cloud.xyz[3 * p + 1], cloud.xyz[3 * p + 2]);
      }
      std::fclose(file);
    }
  }
  const std::string command = std::string(OBJMEM_LAB_BINARY) +
                              " evaluate lighting --dataset " + dir.string() +
                              " --folds 2 --json ";
  std::string out;
  ASSERT_EQ(
      RunCommand(command + "--color-space none --color-weight 0 2>&1", out), 0)
      << out;
  const nlohmann::json results =
      nlohmann::json::parse(out.substr(out.find('{')))["results"];
  ASSERT_EQ(results.size(), 7u + 11u + 6u + 4u);  // every default condition
  for (const nlohmann::json& r : results) {
    EXPECT_EQ(r["accuracy"], results[0]["accuracy"]);
    EXPECT_EQ(r["color_space"], "none");
    EXPECT_EQ(r["color_model"], "");
  }
  EXPECT_NE(RunCommand(command + "--color-space hsv 2>&1", out), 0);
  EXPECT_NE(out.find("cannot be described"), std::string::npos) << out;
  std::filesystem::remove_all(dir);
}

TEST(EvaluateCommandTest, LightingUsageErrorsNameTheProblem) {
  const std::pair<std::string, std::string> cases[] = {
      {"--change sunlight", "light change 'sunlight' is unknown"},
      {"--change brightness --strengths 0", "brightness k is 0"},
      {"--change brightness,noise --strengths 1",
       "--strengths needs exactly one --change"},
      {"--change lamp --strengths bright", "is not a number"},
      {"--change temperature --strengths 12", "temperature t is 12"},
  };
  for (const auto& [flags, message] : cases) {
    std::string out;
    EXPECT_EQ(RunCommand(std::string(OBJMEM_LAB_BINARY) +
                             " evaluate lighting --dataset " +
                             testing::SampleDataDir() + " " + flags + " 2>&1",
                         out),
              2)
        << flags << ": " << out;
    EXPECT_NE(out.find(message), std::string::npos) << flags << ": " << out;
  }
}

// Issue 43 §6: the tracking evaluation from the command line, with either
// memory, and the one combination it refuses.
TEST(EvaluateCommandTest, TrackingRunsWithEitherMemory) {
  const std::string command =
      std::string(OBJMEM_LAB_BINARY) + " evaluate tracking --dataset " +
      testing::SampleDataDir() +
      " --sequences 2 --frames 4 --objects 3 --folds 2 --json";
  for (const char* memory : {"views", "scenes"}) {
    std::string out;
    ASSERT_EQ(
        RunCommand(command + " --teach-from " + memory + " 2>/dev/null", out),
        0)
        << memory << ": " << out;
    const nlohmann::json result = nlohmann::json::parse(out);
    EXPECT_EQ(result["teach_from"], memory);
    EXPECT_EQ(result["not_taught"], 0);
    ASSERT_FALSE(result["results"].empty());
    EXPECT_EQ(result["results"].back()["scenario"], "all");
    EXPECT_GT(result["results"].back()["gt"].get<int>(), 0);
  }
  std::string out;
  EXPECT_EQ(
      RunCommand(command + " --views-taught 1 --teach-from scenes 2>&1", out),
      2)
      << out;
  EXPECT_NE(out.find("--teach-from scenes is for the scenarios"),
            std::string::npos)
      << out;
}

// Issue 44 §4: every evaluation a colour model is judged by can see the
// views through one noisy camera, and refuses a noise out of range.
TEST(EvaluateCommandTest, EveryColourEvaluationTakesTheCamerasNoise) {
  for (const char* evaluation : {"offline --folds 2", "open-ended --runs 1",
                                 "scenes --scenes 1 --objects 1"}) {
    std::string out;
    const std::string command = std::string(OBJMEM_LAB_BINARY) + " evaluate " +
                                evaluation + " --dataset " +
                                testing::SampleDataDir() +
                                " --color-space hsv --color-model "
                                "noise_floor_histogram --json";
    EXPECT_EQ(RunCommand(command + " --camera-noise 5 2>/dev/null", out), 0)
        << evaluation << ": " << out;
    EXPECT_FALSE(nlohmann::json::parse(out, nullptr, false).is_discarded())
        << evaluation << ": " << out;
    EXPECT_NE(RunCommand(command + " --camera-noise 300 2>&1", out), 0)
        << evaluation;
    EXPECT_NE(out.find("--camera-noise: Value 300 not in range"),
              std::string::npos)
        << evaluation << ": " << out;
  }
}

}  // namespace
}  // namespace objmem
