#include "tests/benchmarks/scene_frames.h"

#include <pcl/ModelCoefficients.h>
#include <pcl/PointIndices.h>
#include <pcl/filters/project_inliers.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>
#include <pcl/surface/convex_hull.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>

#include "cloud_io/cloud_io.h"
#include "evaluation/synthetic_scene.h"
#include "tests/test_data.h"

namespace objmem::testing {
namespace {

// u = fx · x / z + cx and v = fy · y / z + cy, fitted by least squares to an
// organized frame's finite pixels.
struct Pinhole {
  double fx = 525, cx = 319.5, fy = 525, cy = 239.5;
};

Pinhole FitPinhole(const SceneCloud& frame) {
  // Sums of a, a², p, a·p for a = x / z against p = u, and b = y / z
  // against q = v.
  double n = 0, a = 0, aa = 0, p = 0, ap = 0, b = 0, bb = 0, q = 0, bq = 0;
  for (uint32_t v = 0; v < frame.height; ++v) {
    for (uint32_t u = 0; u < frame.width; ++u) {
      const float* xyz = &frame.points.xyz[3 * (size_t{v} * frame.width + u)];
      if (!std::isfinite(xyz[2]) || xyz[2] <= 0) continue;
      const double x = xyz[0] / xyz[2], y = xyz[1] / xyz[2];
      n += 1;
      a += x;
      aa += x * x;
      p += u;
      ap += x * u;
      b += y;
      bb += y * y;
      q += v;
      bq += y * v;
    }
  }
  Pinhole pinhole;
  if (n < 100) return pinhole;
  pinhole.fx = (n * ap - a * p) / (n * aa - a * a);
  pinhole.cx = (p - pinhole.fx * a) / n;
  pinhole.fy = (n * bq - b * q) / (n * bb - b * b);
  pinhole.cy = (q - pinhole.fy * b) / n;
  return pinhole;
}

// A frame's table, found with PCL's own modules (not the segmentation
// under measurement, so that a change to it leaves the frames as they
// were): the points within 2.1 m, VoxelGrid 1 cm, the largest plane
// (RANSAC, 2 cm), its convex
// hull; and the voxels 1 to 50 cm above it, inside the hull.
struct Table {
  Eigen::Vector3d normal;  // toward the sensor
  double offset = 0;       // normal · x + offset = 0
  std::vector<Eigen::Vector3d> hull;
  std::vector<Eigen::Vector3d> occupied;
};

std::optional<Table> FindTable(const SceneCloud& frame) {
  using Cloud = pcl::PointCloud<pcl::PointXYZ>;
  Cloud::Ptr finite(new Cloud);
  for (size_t i = 0; i < frame.size(); ++i) {
    const float* p = &frame.points.xyz[3 * i];
    // Within 2.1 m, as the segmentation's max_range (RACE's).
    if (std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]) &&
        p[0] * p[0] + p[1] * p[1] + p[2] * p[2] <= 2.1 * 2.1) {
      finite->push_back({p[0], p[1], p[2]});
    }
  }
  Cloud::Ptr voxels(new Cloud);
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(finite);
  grid.setLeafSize(0.01f, 0.01f, 0.01f);
  grid.filter(*voxels);
  pcl::SACSegmentation<pcl::PointXYZ> sac;
  sac.setOptimizeCoefficients(true);
  sac.setModelType(pcl::SACMODEL_PLANE);
  sac.setMethodType(pcl::SAC_RANSAC);
  sac.setMaxIterations(1000);
  sac.setDistanceThreshold(0.02);
  sac.setInputCloud(voxels);
  pcl::PointIndices::Ptr inliers(new pcl::PointIndices);
  pcl::ModelCoefficients::Ptr model(new pcl::ModelCoefficients);
  sac.segment(*inliers, *model);
  if (inliers->indices.size() < 3 || model->values.size() != 4) {
    return std::nullopt;
  }
  Table table;
  table.normal =
      Eigen::Vector3d(model->values[0], model->values[1], model->values[2]);
  table.offset = model->values[3] / table.normal.norm();
  table.normal.normalize();
  if (table.offset < 0) {
    table.normal = -table.normal;
    table.offset = -table.offset;
  }
  Cloud::Ptr projected(new Cloud), hull(new Cloud);
  pcl::ProjectInliers<pcl::PointXYZ> project;
  project.setModelType(pcl::SACMODEL_PLANE);
  project.setInputCloud(voxels);
  project.setIndices(inliers);
  project.setModelCoefficients(model);
  project.filter(*projected);
  pcl::ConvexHull<pcl::PointXYZ> convex;
  convex.setDimension(2);
  convex.setInputCloud(projected);
  convex.reconstruct(*hull);
  for (const pcl::PointXYZ& corner : *hull) {
    table.hull.emplace_back(corner.x, corner.y, corner.z);
  }
  if (table.hull.size() < 3) return std::nullopt;
  for (const pcl::PointXYZ& voxel : *voxels) {
    const Eigen::Vector3d at(voxel.x, voxel.y, voxel.z);
    const double height = table.normal.dot(at) + table.offset;
    if (height > 0.01 && height < 0.5) {
      table.occupied.push_back(at - height * table.normal);
    }
  }
  return table;
}

// Whether `point` (on the plane) lies inside the convex `hull`, seen along
// `normal`.
bool InsideHull(const std::vector<Eigen::Vector3d>& hull,
                const Eigen::Vector3d& normal, const Eigen::Vector3d& point) {
  int sign = 0;
  for (size_t k = 0; k < hull.size(); ++k) {
    const Eigen::Vector3d& a = hull[k];
    const Eigen::Vector3d& b = hull[(k + 1) % hull.size()];
    const double side = (b - a).cross(point - a).dot(normal);
    const int s = side > 0 ? 1 : -1;
    if (sign == 0) sign = s;
    if (s != sign) return false;
  }
  return true;
}

// A carton's surface, w × d × h metres, its six faces sampled every 4 mm,
// in one colour: object-centred with z up, as the dataset's views.
PointCloud Carton(double w, double d, double h, std::array<uint8_t, 3> rgb) {
  PointCloud carton;
  const double step = 0.004;
  const auto add = [&](double x, double y, double z) {
    carton.xyz.insert(carton.xyz.end(),
                      {static_cast<float>(x - w / 2),
                       static_cast<float>(y - d / 2), static_cast<float>(z)});
    carton.rgb.insert(carton.rgb.end(), rgb.begin(), rgb.end());
  };
  for (double a = 0; a <= w; a += step) {
    for (double b = 0; b <= d; b += step) {
      add(a, b, 0);
      add(a, b, h);
    }
    for (double c = 0; c <= h; c += step) {
      add(a, 0, c);
      add(a, d, c);
    }
  }
  for (double b = 0; b <= d; b += step) {
    for (double c = 0; c <= h; c += step) {
      add(0, b, c);
      add(w, b, c);
    }
  }
  return carton;
}

}  // namespace

SceneCloud CompositeOnTable(const SceneCloud& frame,
                            const std::vector<const PointCloud*>& views) {
  const std::optional<Table> table = FindTable(frame);
  if (!table) return frame;
  const Eigen::Vector3d& normal = table->normal;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& corner : table->hull) centre += corner;
  centre /= static_cast<double>(table->hull.size());
  // Across the image (the camera's x on the table), and away from it.
  const Eigen::Vector3d across =
      (Eigen::Vector3d::UnitX() - normal.dot(Eigen::Vector3d::UnitX()) * normal)
          .normalized();
  const Eigen::Vector3d along = normal.cross(across);
  // What stands there already, and each view's spot once placed.
  std::vector<Eigen::Vector3d> taken = table->occupied;
  // Spots 15 cm apart on the table, nearest the hull's centre first.
  std::vector<Eigen::Vector3d> spots;
  for (int row = -2; row <= 2; ++row) {
    for (int column = -4; column <= 4; ++column) {
      spots.push_back(centre + 0.15 * column * across + 0.15 * row * along);
    }
  }
  std::stable_sort(spots.begin(), spots.end(),
                   [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
                     return (a - centre).norm() < (b - centre).norm();
                   });

  const Pinhole pinhole = FitPinhole(frame);
  SceneCloud out = frame;
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<float> depth(out.size(), inf);
  for (size_t i = 0; i < out.size(); ++i) {
    if (std::isfinite(out.points.xyz[3 * i + 2])) {
      depth[i] = out.points.xyz[3 * i + 2];
    }
  }
  if (out.points.rgb.size() != out.points.xyz.size()) {
    out.points.rgb.assign(out.points.xyz.size(), 128);
  }
  size_t next_spot = 0;
  for (const PointCloud* view : views) {
    std::optional<Eigen::Vector3d> spot;
    while (next_spot < spots.size() && !spot) {
      const Eigen::Vector3d candidate = spots[next_spot++];
      const bool free = std::all_of(taken.begin(), taken.end(),
                                    [&](const Eigen::Vector3d& other) {
                                      return (other - candidate).norm() >= 0.14;
                                    });
      if (free && InsideHull(table->hull, normal, candidate)) spot = candidate;
    }
    if (!spot) break;
    taken.push_back(*spot);
    Eigen::Vector3d low(inf, inf, inf), high(-inf, -inf, -inf);
    for (size_t i = 0; i < view->size(); ++i) {
      const Eigen::Vector3d p(view->xyz[3 * i], view->xyz[3 * i + 1],
                              view->xyz[3 * i + 2]);
      low = low.cwiseMin(p);
      high = high.cwiseMax(p);
    }
    const Eigen::Vector2d middle = (low.head<2>() + high.head<2>()) / 2;
    for (size_t i = 0; i < view->size(); ++i) {
      const Eigen::Vector3d at = *spot +
                                 across * (view->xyz[3 * i] - middle.x()) +
                                 along * (view->xyz[3 * i + 1] - middle.y()) +
                                 normal * (view->xyz[3 * i + 2] - low.z());
      if (at.z() <= 0) continue;
      const double u0 = pinhole.fx * at.x() / at.z() + pinhole.cx;
      const double v0 = pinhole.fy * at.y() / at.z() + pinhole.cy;
      // A disc of about 3 mm: the views' point spacing.
      const int reach = std::max(
          1, static_cast<int>(std::lround(0.0015 * pinhole.fx / at.z())));
      for (int dv = -reach; dv <= reach; ++dv) {
        for (int du = -reach; du <= reach; ++du) {
          const long u = std::lround(u0) + du, v = std::lround(v0) + dv;
          if (u < 0 || v < 0 || u >= out.width || v >= out.height) continue;
          const size_t pixel = static_cast<size_t>(v) * out.width + u;
          const auto z = static_cast<float>(at.z());
          if (z >= depth[pixel]) continue;
          depth[pixel] = z;
          float* xyz = &out.points.xyz[3 * pixel];
          xyz[0] = static_cast<float>((u - pinhole.cx) / pinhole.fx * z);
          xyz[1] = static_cast<float>((v - pinhole.cy) / pinhole.fy * z);
          xyz[2] = z;
          if (!view->rgb.empty()) {
            std::copy_n(view->rgb.begin() + 3 * i, 3,
                        out.points.rgb.begin() + 3 * pixel);
          }
        }
      }
    }
  }
  return out;
}

std::vector<SceneFrame> SceneFrameSet(const std::vector<PointCloud>& views) {
  std::vector<const PointCloud*> all;
  for (const PointCloud& view : views) all.push_back(&view);
  const auto first = [&](size_t n, size_t from = 0) {
    return std::vector<const PointCloud*>(all.begin() + from,
                                          all.begin() + from + n);
  };
  std::vector<SceneFrame> frames;
  SyntheticSceneOptions apart;
  apart.gap = 0.05;
  const SceneCloud five = RenderSyntheticScene(first(5), apart)->cloud;
  const std::optional<std::string> path = RealScenePath();
  const SceneCloud real = path ? *LoadSceneFile(*path) : five;
  frames.push_back({"real", real});
  for (const size_t n : {3, 5, 10}) {
    frames.push_back({"synthetic-" + std::to_string(n),
                      RenderSyntheticScene(first(n), apart)->cloud});
  }
  frames.push_back({"real+3", CompositeOnTable(real, first(3))});
  frames.push_back({"real+6", CompositeOnTable(real, first(6, 3))});
  // What a desk holds: cartons larger than any restaurant view, many
  // voxels each (the objects stage's cost grows with them).
  const PointCloud cartons[] = {Carton(0.30, 0.20, 0.15, {180, 140, 90}),
                                Carton(0.25, 0.25, 0.20, {200, 200, 190}),
                                Carton(0.35, 0.25, 0.03, {60, 60, 70})};
  frames.push_back(
      {"real+cartons",
       CompositeOnTable(real, {&cartons[0], &cartons[1], &cartons[2]})});
  SyntheticSceneOptions cluttered;
  cluttered.gap = 0.03;
  cluttered.camera_azimuth_degrees = 40;
  frames.push_back(
      {"cluttered-10", RenderSyntheticScene(first(10), cluttered)->cloud});
  return frames;
}

}  // namespace objmem::testing
