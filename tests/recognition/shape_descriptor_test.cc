#include "recognition/shape_descriptor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "tests/test_data.h"

namespace objmem {
namespace {

TEST(ShapeDescriptorTest, EveryDescriptorHasItsDocumentedSize) {
  const PointCloud cloud =
      testing::LoadView(testing::SampleDataDir() + "/fork/fork_0.pcd");
  for (ShapeDescriptorKind kind :
       {ShapeDescriptorKind::kGood, ShapeDescriptorKind::kEsf,
        ShapeDescriptorKind::kVfh}) {
    ShapeDescriptorOptions options;
    options.kind = kind;
    absl::StatusOr<std::vector<float>> values =
        ComputeShapeDescriptor(cloud, options);
    ASSERT_TRUE(values.ok())
        << ShapeDescriptorName(kind) << ": " << values.status();
    EXPECT_EQ(values->size(),
              static_cast<size_t>(ShapeDescriptorSize(options)));
    EXPECT_GT(std::accumulate(values->begin(), values->end(), 0.0), 0.0);
    for (float v : *values) ASSERT_TRUE(std::isfinite(v));
  }
  ShapeDescriptorOptions options;
  EXPECT_EQ(ShapeDescriptorSize(options), 675);
  options.kind = ShapeDescriptorKind::kEsf;
  EXPECT_EQ(ShapeDescriptorSize(options), 640);
  options.kind = ShapeDescriptorKind::kVfh;
  EXPECT_EQ(ShapeDescriptorSize(options), 308);
}

TEST(ShapeDescriptorTest, VfhRadiusMustBePositive) {
  const PointCloud cloud =
      testing::LoadView(testing::SampleDataDir() + "/cup/cup_0.pcd");
  ShapeDescriptorOptions options;
  options.kind = ShapeDescriptorKind::kVfh;
  options.vfh_normal_radius = 0;
  absl::StatusOr<std::vector<float>> values =
      ComputeShapeDescriptor(cloud, options);
  EXPECT_EQ(values.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(values.status().message().find("vfh_normal_radius"),
            std::string::npos);
}

TEST(ShapeDescriptorTest, VfhNeedsNeighbourhoods) {
  // Ten points a metre apart: no point has a neighbour within 1 cm.
  PointCloud sparse;
  for (int i = 0; i < 10; ++i) {
    sparse.xyz.insert(sparse.xyz.end(),
                      {1.0f * i, 0.7f * (i % 3), 0.3f * (i % 2)});
  }
  ShapeDescriptorOptions options;
  options.kind = ShapeDescriptorKind::kVfh;
  options.vfh_normal_radius = 0.01;
  EXPECT_EQ(ComputeShapeDescriptor(sparse, options).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(ShapeDescriptorTest, NamesRoundTrip) {
  EXPECT_EQ(*ParseShapeDescriptor("esf"), ShapeDescriptorKind::kEsf);
  EXPECT_EQ(*ParseShapeDescriptor("vfh"), ShapeDescriptorKind::kVfh);
  EXPECT_EQ(*ParseShapeDescriptor("good"), ShapeDescriptorKind::kGood);
  EXPECT_FALSE(ParseShapeDescriptor("fpfh").ok());
}

}  // namespace
}  // namespace objmem
