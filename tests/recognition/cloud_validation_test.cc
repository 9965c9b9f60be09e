#include "recognition/cloud_validation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "recognition/object_view.h"

namespace objmem {
namespace {

PointCloud Grid(int n, bool color) {
  PointCloud cloud;
  for (int i = 0; i < n; ++i) {
    cloud.xyz.insert(cloud.xyz.end(),
                     {0.01f * (i % 7), 0.013f * (i % 5), 0.002f * i});
    if (color)
      cloud.rgb.insert(cloud.rgb.end(), {10, 20, static_cast<uint8_t>(i)});
  }
  return cloud;
}

void ExpectInvalid(const absl::Status& status, const std::string& needle) {
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << status;
  EXPECT_NE(status.message().find(needle), std::string::npos) << status;
}

TEST(PrepareCloudTest, EmptyCloudIsRejected) {
  ExpectInvalid(PrepareCloud({}).status(), "at least 10");
}

TEST(PrepareCloudTest, TooFewPointsAreRejected) {
  ExpectInvalid(PrepareCloud(Grid(9, false)).status(), "9 finite points");
  EXPECT_TRUE(PrepareCloud(Grid(10, false)).ok());
}

TEST(PrepareCloudTest, XyzMustHoldTriples) {
  PointCloud cloud = Grid(20, false);
  cloud.xyz.pop_back();
  ExpectInvalid(PrepareCloud(cloud).status(), "multiple of 3");
}

TEST(PrepareCloudTest, RgbMustMatchThePoints) {
  PointCloud cloud = Grid(20, true);
  cloud.rgb.pop_back();
  ExpectInvalid(PrepareCloud(cloud).status(),
                "cloud.rgb has 59 values for 20 points");
}

TEST(PrepareCloudTest, NonFinitePointsAreDroppedWithTheirColour) {
  PointCloud cloud = Grid(20, true);
  cloud.xyz[3 * 4 + 1] = std::numeric_limits<float>::quiet_NaN();
  cloud.xyz[3 * 7] = std::numeric_limits<float>::infinity();
  const uint8_t blue_of_5 = cloud.rgb[3 * 5 + 2];
  absl::StatusOr<PointCloud> prepared = PrepareCloud(cloud);
  ASSERT_TRUE(prepared.ok());
  EXPECT_EQ(prepared->size(), 18u);
  EXPECT_EQ(prepared->rgb.size(), 54u);
  EXPECT_EQ(prepared->rgb[3 * 4 + 2], blue_of_5);  // point 5 moved to row 4
  for (float v : prepared->xyz) EXPECT_TRUE(std::isfinite(v));
}

TEST(PrepareCloudTest, TooFewFinitePointsAreRejected) {
  PointCloud cloud = Grid(12, false);
  for (int i = 0; i < 3; ++i) cloud.xyz[3 * i] = std::nanf("");
  ExpectInvalid(PrepareCloud(cloud).status(), "9 finite points (of 12)");
}

TEST(DescribeObjectViewTest, ColourSpaceNeedsAColouredCloud) {
  RecognitionOptions options;
  options.color.space = ColorSpace::kHsv;
  options.color_weight = 0.5f;
  ExpectInvalid(DescribeObjectView(Grid(30, false), options).status(),
                "rgb is empty");
  EXPECT_TRUE(DescribeObjectView(Grid(30, true), options).ok());
  // Without a colour space, a colourless cloud is fine.
  EXPECT_TRUE(DescribeObjectView(Grid(30, false), RecognitionOptions{}).ok());
}

TEST(DescribeObjectViewTest, EveryDescriptorRejectsDegenerateClouds) {
  PointCloud line;
  for (int i = 0; i < 30; ++i)
    line.xyz.insert(line.xyz.end(), {0.01f * i, 0, 0});
  for (ShapeDescriptorKind kind :
       {ShapeDescriptorKind::kGood, ShapeDescriptorKind::kEsf,
        ShapeDescriptorKind::kVfh}) {
    RecognitionOptions options;
    options.shape.kind = kind;
    ExpectInvalid(DescribeObjectView(line, options).status(), "collinear");
  }
}

}  // namespace
}  // namespace objmem
