#include "recognition/pcl_baseline_descriptors.h"

#include <pcl/features/esf.h>
#include <pcl/features/normal_3d.h>
#include <pcl/features/vfh.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "recognition/cloud_validation.h"

namespace objmem {
namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr ToPcl(const PointCloud& cloud) {
  auto out = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  out->resize(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    (*out)[i].x = cloud.xyz[3 * i];
    (*out)[i].y = cloud.xyz[3 * i + 1];
    (*out)[i].z = cloud.xyz[3 * i + 2];
  }
  out->is_dense = true;
  return out;
}

template <typename Histogram, int kSize>
absl::StatusOr<std::vector<float>> SingleHistogram(
    const pcl::PointCloud<Histogram>& result, std::string_view name) {
  if (result.size() != 1) {
    return absl::InternalError(
        absl::StrCat(std::string(name), " produced no histogram"));
  }
  std::vector<float> values(result[0].histogram, result[0].histogram + kSize);
  if (!std::all_of(values.begin(), values.end(),
                   [](float v) { return std::isfinite(v); })) {
    return absl::InvalidArgumentError(
        absl::StrCat(std::string(name),
                     " is not finite for this cloud (too few points "
                     "with a defined neighbourhood)"));
  }
  return values;
}

}  // namespace

absl::StatusOr<std::vector<float>> ComputeEsfDescriptor(
    const PointCloud& cloud) {
  if (absl::Status spread = CheckReferenceFrameSpread(cloud); !spread.ok()) {
    return spread;
  }
  pcl::ESFEstimation<pcl::PointXYZ, pcl::ESFSignature640> esf;
  esf.setInputCloud(ToPcl(cloud));
  pcl::PointCloud<pcl::ESFSignature640> result;
  esf.compute(result);
  return SingleHistogram<pcl::ESFSignature640, kEsfSize>(result, "ESF");
}

absl::StatusOr<std::vector<float>> ComputeVfhDescriptor(const PointCloud& cloud,
                                                        double normal_radius) {
  if (!(normal_radius > 0) || !std::isfinite(normal_radius)) {
    return absl::InvalidArgumentError(
        absl::StrCat("vfh normal_radius is ", normal_radius,
                     "; it must be a finite value > 0 (metres)"));
  }
  if (absl::Status spread = CheckReferenceFrameSpread(cloud); !spread.ok()) {
    return spread;
  }
  const pcl::PointCloud<pcl::PointXYZ>::Ptr points = ToPcl(cloud);
  auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  auto normals = std::make_shared<pcl::PointCloud<pcl::Normal>>();
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> estimation;
  estimation.setInputCloud(points);
  estimation.setSearchMethod(tree);
  estimation.setRadiusSearch(normal_radius);
  estimation.compute(*normals);
  // Points without a neighbourhood get NaN normals; VFH must not see them.
  auto valid_points = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  auto valid_normals = std::make_shared<pcl::PointCloud<pcl::Normal>>();
  for (size_t i = 0; i < normals->size(); ++i) {
    if (pcl::isFinite((*normals)[i])) {
      valid_points->push_back((*points)[i]);
      valid_normals->push_back((*normals)[i]);
    }
  }
  if (valid_points->size() < kMinPoints) {
    return absl::InvalidArgumentError(absl::StrCat(
        "only ", valid_points->size(), " points have a normal within radius ",
        normal_radius, " m; at least ", kMinPoints, " are required for VFH"));
  }
  pcl::VFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::VFHSignature308> vfh;
  vfh.setInputCloud(valid_points);
  vfh.setInputNormals(valid_normals);
  vfh.setSearchMethod(std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>());
  pcl::PointCloud<pcl::VFHSignature308> result;
  vfh.compute(result);
  return SingleHistogram<pcl::VFHSignature308, kVfhSize>(result, "VFH");
}

}  // namespace objmem
