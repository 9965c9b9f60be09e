// Issue 13 §1: ROS's PointCloud2 layout decoded into the plain cloud.
#include "cloud_io/point_cloud2.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>

#include "cloud_io/cloud_io.h"
#include "tests/point_cloud2_encoding.h"
#include "tests/test_data.h"

namespace objmem {
namespace {

using testing::Encode;
using testing::Encoding;

PointCloud Cup() {
  return *LoadPointCloudFile(testing::SampleDataDir() + "/cup/cup_0.pcd");
}

TEST(PointCloud2Test, EveryEncodingDecodesToThePackedCloud) {
  PointCloud cup = Cup();
  cup.xyz.resize(3 * 700);  // an even count, for two rows
  cup.rgb.resize(3 * 700);
  const std::vector<std::pair<std::string, Encoding>> encodings = {
      {"PCL PointXYZRGB", {}},
      {"FLOAT64 xyz", {.float64 = true}},
      {"big-endian", {.big_endian = true}},
      {"big-endian FLOAT64", {.float64 = true, .big_endian = true}},
      {"rgba UINT32", {.color = Encoding::Color::kPackedUint}},
      {"r g b UINT8", {.color = Encoding::Color::kChannels}},
      {"organized, padded rows", {.height = 2, .row_padding = 12}},
  };
  for (const auto& [name, encoding] : encodings) {
    SCOPED_TRACE(name);
    auto [layout, data] = Encode(cup, encoding);
    absl::StatusOr<PointCloud> decoded =
        DecodePointCloud2(layout, data, 100'000);
    ASSERT_TRUE(decoded.ok()) << decoded.status();
    EXPECT_EQ(decoded->xyz, cup.xyz);
    EXPECT_EQ(decoded->rgb, cup.rgb);
  }
  auto [layout, data] = Encode(cup, {.color = Encoding::Color::kNone});
  absl::StatusOr<PointCloud> plain = DecodePointCloud2(layout, data, 100'000);
  ASSERT_TRUE(plain.ok());
  EXPECT_TRUE(plain->rgb.empty());
}

TEST(PointCloud2Test, OrganizedCloudsKeepTheirNanPoints) {
  PointCloud grid;
  for (int i = 0; i < 12; ++i) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const bool hole = i % 4 == 0;
    grid.xyz.insert(grid.xyz.end(), {hole ? nan : 0.01f * i, 0.5f, 1.0f});
    grid.rgb.insert(grid.rgb.end(), {10, 20, static_cast<uint8_t>(i)});
  }
  auto [layout, data] = Encode(grid, {.big_endian = true, .height = 3});
  absl::StatusOr<PointCloud> decoded = DecodePointCloud2(layout, data, 100);
  ASSERT_TRUE(decoded.ok()) << decoded.status();
  ASSERT_EQ(decoded->size(), 12u);
  EXPECT_TRUE(std::isnan(decoded->xyz[0]));
  EXPECT_FLOAT_EQ(decoded->xyz[3], 0.01f);
  EXPECT_EQ(decoded->rgb[3 * 11 + 2], 11);
}

TEST(PointCloud2Test, BadLayoutsNameTheField) {
  const PointCloud cup = Cup();
  struct Case {
    std::string name;
    std::function<void(PointCloud2Layout&, std::string&)> spoil;
    absl::StatusCode code;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"no x",
       [](PointCloud2Layout& l, std::string&) {
         l.fields.erase(l.fields.begin());
       },
       absl::StatusCode::kInvalidArgument, "no field 'x'"},
      {"x as int",
       [](PointCloud2Layout& l, std::string&) {
         l.fields[0].datatype = PointField::kInt32;
       },
       absl::StatusCode::kInvalidArgument, "'x' has datatype 5"},
      {"mixed axis datatypes",
       [](PointCloud2Layout& l, std::string&) {
         l.fields[1].datatype = PointField::kFloat64;
       },
       absl::StatusCode::kInvalidArgument, "x, y and z must have one datatype"},
      {"field past point_step",
       [](PointCloud2Layout& l, std::string&) { l.fields[4].offset = 30; },
       absl::StatusCode::kInvalidArgument, "'rgb' ends at byte 34"},
      {"unknown datatype",
       [](PointCloud2Layout& l, std::string&) { l.fields[3].datatype = 9; },
       absl::StatusCode::kInvalidArgument, "'intensity' has datatype 9"},
      {"count overflows",
       [](PointCloud2Layout& l, std::string&) {
         l.fields[3].count = 0xffffffffu;
       },
       absl::StatusCode::kInvalidArgument, "'intensity' ends at byte"},
      {"short row_step",
       [](PointCloud2Layout& l, std::string&) { l.row_step -= 1; },
       absl::StatusCode::kInvalidArgument, "row_step is"},
      {"short data",
       [](PointCloud2Layout& l, std::string& d) {
         d.resize(size_t{l.row_step} - 1);
       },
       absl::StatusCode::kInvalidArgument, "data has"},
      {"rgb as int16",
       [](PointCloud2Layout& l, std::string&) {
         l.fields[4].datatype = PointField::kInt16;
       },
       absl::StatusCode::kInvalidArgument, "packed colour"},
      {"too many points",
       [](PointCloud2Layout& l, std::string&) {
         l.width = 0xffffffffu;
         l.height = 0xffffffffu;
       },
       absl::StatusCode::kResourceExhausted, "the server's max_points"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    auto [layout, data] = Encode(cup, {});
    c.spoil(layout, data);
    absl::StatusOr<PointCloud> decoded =
        DecodePointCloud2(layout, data, 100'000);
    EXPECT_EQ(decoded.status().code(), c.code) << decoded.status();
    EXPECT_NE(decoded.status().message().find(c.message), std::string::npos)
        << decoded.status();
  }
}

}  // namespace
}  // namespace objmem
