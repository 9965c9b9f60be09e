#include "recognition/good_descriptor.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <numeric>

#include "tests/test_data.h"

namespace objmem {
namespace {

PointCloud SampleView() {
  return testing::LoadView(testing::SampleDataDir() + "/cup/cup_0.pcd");
}

TEST(GoodDescriptorTest, EachProjectionIsNormalizedOnItsOwn) {
  const PointCloud cloud = SampleView();
  for (int bins : {5, 15, 30}) {
    for (SignMode mode : {SignMode::kReference, SignMode::kPerAxis}) {
      GoodOptions options;
      options.bins = bins;
      options.sign_mode = mode;
      absl::StatusOr<GoodDescriptor> good =
          ComputeGoodDescriptor(cloud, options);
      ASSERT_TRUE(good.ok()) << good.status();
      ASSERT_EQ(good->histogram.size(), static_cast<size_t>(3 * bins * bins));
      for (int k = 0; k < 3; ++k) {
        const auto begin = good->histogram.begin() + k * bins * bins;
        EXPECT_NEAR(std::accumulate(begin, begin + bins * bins, 0.0), 1.0,
                    1e-5);
      }
    }
  }
}

TEST(GoodDescriptorTest, TransformIsARotationIntoTheObjectFrame) {
  const PointCloud cloud = SampleView();
  for (SignMode mode : {SignMode::kReference, SignMode::kPerAxis}) {
    GoodOptions options;
    options.sign_mode = mode;
    absl::StatusOr<GoodDescriptor> good = ComputeGoodDescriptor(cloud, options);
    ASSERT_TRUE(good.ok());
    const Eigen::Matrix4f t =
        Eigen::Map<const Eigen::Matrix<float, 4, 4, Eigen::RowMajor>>(
            good->transform.data());
    const Eigen::Matrix3f r = t.block<3, 3>(0, 0);
    EXPECT_TRUE(
        (r * r.transpose()).isApprox(Eigen::Matrix3f::Identity(), 1e-5));
    EXPECT_NEAR(r.determinant(), 1.0f, 1e-5);
    // The bounding-box centre maps to the middle of the box in the frame,
    // and every point lies inside the box.
    const Eigen::Vector3f center =
        Eigen::Map<const Eigen::Vector3f>(good->bbox_center.data());
    const Eigen::Vector3f dims =
        Eigen::Map<const Eigen::Vector3f>(good->bbox_dimensions.data());
    const Eigen::Vector3f c = r * center + t.block<3, 1>(0, 3);
    for (size_t i = 0; i < cloud.size(); ++i) {
      const Eigen::Vector3f p =
          r * Eigen::Map<const Eigen::Vector3f>(&cloud.xyz[3 * i]) +
          t.block<3, 1>(0, 3);
      EXPECT_TRUE(
          ((p - c).cwiseAbs().array() <= dims.array() / 2 + 1e-5f).all());
    }
    // Three distinct projections.
    EXPECT_NE(good->order[0], good->order[1]);
    EXPECT_NE(good->order[1], good->order[2]);
    EXPECT_NE(good->order[0], good->order[2]);
  }
}

TEST(GoodDescriptorTest, InvariantToTranslation) {
  const PointCloud cloud = SampleView();
  PointCloud moved = cloud;
  for (size_t i = 0; i < moved.size(); ++i) {
    moved.xyz[3 * i] += 0.5f;
    moved.xyz[3 * i + 2] -= 0.25f;
  }
  GoodOptions options;
  options.sign_mode = SignMode::kPerAxis;
  absl::StatusOr<GoodDescriptor> a = ComputeGoodDescriptor(cloud, options);
  absl::StatusOr<GoodDescriptor> b = ComputeGoodDescriptor(moved, options);
  ASSERT_TRUE(a.ok() && b.ok());
  double l1 = 0;
  for (size_t i = 0; i < a->histogram.size(); ++i) {
    l1 += std::fabs(a->histogram[i] - b->histogram[i]);
  }
  EXPECT_LT(l1, 0.05);  // only points on bin edges may move
}

TEST(GoodDescriptorTest, OptionsOutOfRangeAreRejectedByName) {
  const PointCloud cloud = SampleView();
  struct Case {
    GoodOptions options;
    std::string field;
  };
  std::vector<Case> cases(5);
  cases[0].options.bins = 0, cases[0].field = "good.bins";
  cases[1].options.bins = kMaxGoodBins + 1, cases[1].field = "good.bins";
  cases[2].options.sign_threshold = -1e-3f,
  cases[2].field = "good.sign_threshold";
  cases[3].options.padding = 0, cases[3].field = "good.padding";
  cases[4].options.padding = std::nan(""), cases[4].field = "good.padding";
  for (const Case& c : cases) {
    absl::StatusOr<GoodDescriptor> good =
        ComputeGoodDescriptor(cloud, c.options);
    EXPECT_EQ(good.status().code(), absl::StatusCode::kInvalidArgument)
        << c.field;
    EXPECT_NE(good.status().message().find(c.field), std::string::npos)
        << good.status();
  }
}

TEST(GoodDescriptorTest, DegenerateCloudsHaveNoReferenceFrame) {
  PointCloud identical;
  for (int i = 0; i < 20; ++i)
    identical.xyz.insert(identical.xyz.end(), {1, 2, 3});
  absl::StatusOr<GoodDescriptor> a = ComputeGoodDescriptor(identical, {});
  EXPECT_EQ(a.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(a.status().message().find("identical"), std::string::npos);

  PointCloud line;
  for (int i = 0; i < 20; ++i) {
    line.xyz.insert(line.xyz.end(), {0.01f * i, 0.02f * i, -0.01f * i});
  }
  absl::StatusOr<GoodDescriptor> b = ComputeGoodDescriptor(line, {});
  EXPECT_EQ(b.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(b.status().message().find("collinear"), std::string::npos);

  // A flat square is fine: planar views (plates) are common.
  PointCloud plane;
  for (int i = 0; i < 10; ++i) {
    for (int j = 0; j < 10; ++j)
      plane.xyz.insert(plane.xyz.end(), {0.01f * i, 0.013f * j, 0});
  }
  EXPECT_TRUE(ComputeGoodDescriptor(plane, {}).ok());
}

TEST(GoodDescriptorTest, SignModeNamesRoundTrip) {
  EXPECT_EQ(*ParseSignMode("reference"), SignMode::kReference);
  EXPECT_EQ(*ParseSignMode("per_axis"), SignMode::kPerAxis);
  EXPECT_EQ(ParseSignMode("both").status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace objmem
