// Conformance of GOOD (reference sign mode) with the authors' implementation
// on all 1,200 restaurant views, and the sign-mode stability property.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "recognition/good_descriptor.h"
#include "tests/test_data.h"

namespace objmem {
namespace {

class GoodConformanceTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::optional<std::string> root = testing::DatasetRoot();
    if (!root) return;
    for (const std::string& view : testing::DatasetViews(*root)) {
      views_->emplace(view, testing::LoadView(*root + "/" + view));
    }
  }
  static void TearDownTestSuite() { views_->clear(); }

  static std::map<std::string, PointCloud>* views_;
};

std::map<std::string, PointCloud>* GoodConformanceTest::views_ =
    new std::map<std::string, PointCloud>();

class GoldenBins : public GoodConformanceTest,
                   public ::testing::WithParamInterface<int> {};

TEST_P(GoldenBins, ReferenceModeMatchesAuthorsImplementation) {
  OBJMEM_REQUIRE_DATASET(root);
  const std::optional<std::string> golden = testing::GoldenGoodDir();
  ASSERT_TRUE(golden.has_value()) << "shared/golden/good is missing";
  const int bins = GetParam();
  std::ifstream in(*golden + "/restaurant_bins" + std::to_string(bins) +
                   ".tsv");
  ASSERT_TRUE(in) << "cannot open golden file for " << bins << " bins";

  GoodOptions options;
  options.bins = bins;
  options.sign_mode = SignMode::kReference;
  int total = 0, matching = 0;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string view;
    std::getline(fields, view, '\t');
    std::vector<float> expected;
    for (float v; fields >> v;) expected.push_back(v);
    ASSERT_EQ(expected.size(), static_cast<size_t>(3 * bins * bins)) << view;
    auto it = views_->find(view);
    ASSERT_NE(it, views_->end()) << view << " is in the golden file only";
    absl::StatusOr<GoodDescriptor> good =
        ComputeGoodDescriptor(it->second, options);
    ASSERT_TRUE(good.ok()) << view << ": " << good.status();
    ++total;
    double l1 = 0;
    bool match = true;
    for (size_t i = 0; i < expected.size(); ++i) {
      const double d = std::fabs(good->histogram[i] - expected[i]);
      l1 += d;
      match = match && d <= 1e-6;
    }
    if (match) {
      ++matching;
    } else {
      std::cout << "  differs: " << view << " (bins " << bins << ") L1 = " << l1
                << "\n";
    }
  }
  EXPECT_EQ(total, static_cast<int>(views_->size()));
  std::cout << bins << " bins: " << matching << " / " << total
            << " views match the reference within 1e-6\n";
  // Every view matches, at every bin count: a view that differs is a
  // regression, not noise (the computation is deterministic, bit for bit).
  EXPECT_EQ(matching, total);
}

INSTANTIATE_TEST_SUITE_P(Bins, GoldenBins, ::testing::Values(5, 15, 30));

// Fraction of views whose descriptor is unchanged when the solver's
// eigenvectors are negated.
double FractionStableUnderNegation(
    const std::map<std::string, PointCloud>& views, SignMode mode) {
  GoodOptions options;
  options.sign_mode = mode;
  int stable = 0;
  for (const auto& [name, cloud] : views) {
    absl::StatusOr<PrincipalAxes> axes = ComputePrincipalAxes(cloud);
    EXPECT_TRUE(axes.ok()) << name;
    PrincipalAxes negated = *axes;
    for (int r = 0; r < 3; ++r) {
      negated.smallest[r] = -negated.smallest[r];
      negated.middle[r] = -negated.middle[r];
    }
    const absl::StatusOr<GoodDescriptor> a =
        ComputeGoodDescriptor(cloud, *axes, options);
    const absl::StatusOr<GoodDescriptor> b =
        ComputeGoodDescriptor(cloud, negated, options);
    EXPECT_TRUE(a.ok() && b.ok()) << name;
    if (a->histogram == b->histogram) ++stable;
  }
  return static_cast<double>(stable) / views.size();
}

TEST_F(GoodConformanceTest, PerAxisModeIsStableUnderEigenvectorNegation) {
  OBJMEM_REQUIRE_DATASET(root);
  const double stable =
      FractionStableUnderNegation(*views_, SignMode::kPerAxis);
  std::cout << "per_axis: " << stable * 100 << "% unchanged\n";
  EXPECT_GE(stable, 0.95);
}

TEST_F(GoodConformanceTest, ReferenceModeIsNotStableUnderEigenvectorNegation) {
  OBJMEM_REQUIRE_DATASET(root);
  const double stable =
      FractionStableUnderNegation(*views_, SignMode::kReference);
  std::cout << "reference: " << stable * 100 << "% unchanged\n";
  // The expected failure of the property: the single product sign cannot
  // undo a flip of Y (and Z) alone.
  EXPECT_LT(stable, 0.95);
}

}  // namespace
}  // namespace objmem
