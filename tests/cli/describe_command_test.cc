// The objmem-lab describe verb, run as a user would.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/test_data.h"

namespace objmem {
namespace {

using testing::RunCommand;

std::vector<std::string> Fields(const std::string& line) {
  std::vector<std::string> fields;
  std::istringstream in(line);
  for (std::string field; std::getline(in, field, '\t');)
    fields.push_back(field);
  return fields;
}

TEST(DescribeCommandTest, PrintsTheGoldenFormat) {
  OBJMEM_REQUIRE_DATASET(root);
  const std::optional<std::string> golden = testing::GoldenGoodDir();
  ASSERT_TRUE(golden.has_value()) << "shared/golden/good is missing";
  std::ifstream in(*golden + "/restaurant_bins15.tsv");
  std::string expected;
  while (std::getline(in, expected) &&
         expected.rfind("cup/cup_0.pcd\t", 0) != 0) {
  }
  ASSERT_FALSE(expected.empty());
  const std::string file = testing::SampleDataDir() + "/cup/cup_0.pcd";
  std::string out;
  ASSERT_EQ(
      RunCommand(std::string(OBJMEM_LAB_BINARY) + " describe " + file, out), 0);
  const std::vector<std::string> got = Fields(out.substr(0, out.find('\n')));
  const std::vector<std::string> want = Fields(expected);
  ASSERT_EQ(got.size(), want.size());
  EXPECT_EQ(got[0], file);
  for (size_t i = 1; i < got.size(); ++i) {
    EXPECT_NEAR(std::stod(got[i]), std::stod(want[i]), 1e-6) << "value " << i;
  }
}

TEST(DescribeCommandTest, ColourAndJson) {
  const std::string file = testing::SampleDataDir() + "/pepsi/pepsi_0.pcd";
  const std::string cli = std::string(OBJMEM_LAB_BINARY) + " describe ";
  std::string out;
  ASSERT_EQ(RunCommand(cli + "--bins 5 --color-space rgb " + file, out), 0);
  EXPECT_EQ(Fields(out.substr(0, out.find('\n'))).size(), 1u + 75 + 3);
  ASSERT_EQ(
      RunCommand(cli + "--json --color-space hsv --sign-mode per_axis " + file,
                 out),
      0);
  const nlohmann::json json = nlohmann::json::parse(out);
  EXPECT_EQ(json["values"].size(), 675u);
  EXPECT_EQ(json["color"].size(), 3u);
  EXPECT_EQ(json["sign_mode"], "per_axis");
  EXPECT_EQ(json["reference_frame"]["transform"].size(), 16u);
  EXPECT_EQ(json["bounding_box"]["dimensions"].size(), 3u);
  EXPECT_EQ(json["projection_order"].size(), 3u);
  ASSERT_EQ(RunCommand(cli + "--descriptor esf " + file, out), 0);
  EXPECT_EQ(Fields(out.substr(0, out.find('\n'))).size(), 1u + 640);
}

TEST(DescribeCommandTest, ErrorsGoToStderrWithNonZeroExit) {
  const std::string cli = std::string(OBJMEM_LAB_BINARY) + " describe ";
  std::string out;
  EXPECT_EQ(RunCommand(cli + "/no/such.pcd 2>&1", out), 1);
  EXPECT_NE(out.find("no such file"), std::string::npos) << out;
  EXPECT_EQ(RunCommand(cli + "--bins 0 x.pcd 2>&1", out), 2);
  EXPECT_NE(out.find("good.bins is 0"), std::string::npos) << out;
  EXPECT_EQ(RunCommand(cli + "--color-space cmyk x.pcd 2>&1", out), 2);
  EXPECT_NE(out.find("cmyk"), std::string::npos) << out;
  // One bad file among good ones: the good ones still print.
  EXPECT_EQ(RunCommand(cli + testing::SampleDataDir() +
                           "/cup/cup_0.pcd /no/such.pcd 2>/dev/null",
                       out),
            1);
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1);
}

}  // namespace
}  // namespace objmem
