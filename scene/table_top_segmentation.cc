#include "scene/table_top_segmentation.h"

#include <pcl/ModelCoefficients.h>
#include <pcl/PointIndices.h>
#include <pcl/common/centroid.h>
#include <pcl/common/eigen.h>
#include <pcl/console/print.h>
#include <pcl/filters/project_inliers.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/extract_polygonal_prism_data.h>
#include <pcl/segmentation/lccp_segmentation.h>
#include <pcl/segmentation/sac_segmentation.h>
#include <pcl/segmentation/supervoxel_clustering.h>
#include <pcl/surface/convex_hull.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <optional>
#include <set>

#include "absl/strings/str_cat.h"

namespace objmem {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Clock = std::chrono::steady_clock;

// PCL reports degenerate input (too few points for a plane, a hull of
// collinear voxels) on its console as well as in its results; the result is
// the one place it is reported here. The console's verbosity is
// process-global and unguarded, so it is set once, while the program starts
// (before main, on one thread), never from a request's thread.
[[maybe_unused]] const bool kPclConsoleQuiet = [] {
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  return true;
}();

// Runs one step of the chain and adds its milliseconds to `stage`: the
// chain's one timer, so that a step can be swapped without its timing.
template <typename Step>
auto Timed(double& stage, Step&& step) {
  const Clock::time_point start = Clock::now();
  auto result = step();
  stage +=
      std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  return result;
}

// The first planes tried, largest first, when the largest has nothing on it
// (a wall behind the table, the floor below it).
constexpr int kMaxPlanesTried = 3;

// The most voxels a plane hypothesis is scored on (NextPlane).
constexpr size_t kPlaneScoringVoxels = 1500;

// `up` as a unit vector.
Eigen::Vector3f UnitUp(const std::array<float, 3>& up) {
  return Eigen::Vector3f(up[0], up[1], up[2]).normalized();
}

// The scene as PCL's cloud, point for point, with the points beyond
// max_range (or not finite) set to NaN; and the indices of the others.
struct PclScene {
  Cloud::Ptr cloud{new Cloud};
  pcl::IndicesPtr finite{new pcl::Indices};
};

PclScene ToPcl(const SceneCloud& scene, double max_range) {
  PclScene out;
  const size_t n = scene.size();
  out.cloud->width = static_cast<uint32_t>(n);
  out.cloud->height = 1;
  out.cloud->is_dense = false;
  out.cloud->resize(n);
  out.finite->reserve(n);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const double range2 = max_range * max_range;
  const float* xyz = scene.points.xyz.data();
  for (size_t i = 0; i < n; ++i) {
    pcl::PointXYZ& p = (*out.cloud)[i];
    const float x = xyz[3 * i], y = xyz[3 * i + 1], z = xyz[3 * i + 2];
    const double r2 = double{x} * x + double{y} * y + double{z} * z;
    if (std::isfinite(x) && std::isfinite(y) && std::isfinite(z) &&
        r2 <= range2) {
      p.x = x;
      p.y = y;
      p.z = z;
      out.finite->push_back(static_cast<int>(i));
    } else {
      p.x = p.y = p.z = nan;
    }
  }
  return out;
}

// A plane candidate: coefficients oriented up, its input points, the
// voxels on it (which its hull is built from) and their spread about it.
struct PlaneCandidate {
  Eigen::Vector4f coefficients;
  int64_t inliers = 0;
  Cloud::Ptr hull_source{new Cloud};
  HeightNoise noise;
};

// The fewest voxels a band of HeightNoise needs to be measured.
constexpr size_t kMinNoiseVoxels = 30;

// 1.4826 × the median absolute deviation of `heights` (which it reorders):
// the standard deviation of Gaussian noise, unmoved by the minority of
// voxels that are objects' bottoms rather than table.
double RobustSpread(std::vector<double>& heights) {
  const auto median_of = [](std::vector<double>& values) {
    const auto middle = values.begin() + values.size() / 2;
    std::nth_element(values.begin(), middle, values.end());
    return *middle;
  };
  const double median = median_of(heights);
  for (double& h : heights) h = std::abs(h - median);
  return 1.4826 * median_of(heights);
}

// The table's HeightNoise from its voxels' ranges and heights.
HeightNoise MeasureHeightNoise(const std::vector<double>& ranges,
                               const std::vector<double>& heights) {
  std::vector<std::vector<double>> bands;
  for (size_t i = 0; i < ranges.size(); ++i) {
    const auto band = static_cast<size_t>(ranges[i] / HeightNoise::kBand);
    if (band >= bands.size()) bands.resize(band + 1);
    bands[band].push_back(heights[i]);
  }
  HeightNoise noise;
  std::vector<bool> measured(bands.size(), false);
  noise.spread.assign(bands.size(), 0);
  for (size_t band = 0; band < bands.size(); ++band) {
    if (bands[band].size() < kMinNoiseVoxels) continue;
    noise.spread[band] = RobustSpread(bands[band]);
    measured[band] = true;
  }
  // Each unmeasured band: the larger of its nearest measured neighbours.
  std::vector<double> below(bands.size(), -1), above(bands.size(), -1);
  for (size_t band = 0; band < bands.size(); ++band) {
    if (measured[band])
      below[band] = noise.spread[band];
    else if (band > 0)
      below[band] = below[band - 1];
  }
  for (size_t band = bands.size(); band-- > 0;) {
    if (measured[band])
      above[band] = noise.spread[band];
    else if (band + 1 < bands.size())
      above[band] = above[band + 1];
  }
  for (size_t band = 0; band < bands.size(); ++band) {
    noise.spread[band] = std::max({below[band], above[band], 0.0});
  }
  if (std::find(measured.begin(), measured.end(), true) == measured.end()) {
    noise.spread.clear();
  }
  return noise;
}

// The band's floor at `range`: the options' rule with the table's noise.
double BandFloor(const SceneOptions& options, const HeightNoise& noise,
                 double range) {
  return std::clamp(options.min_height_sigmas * noise.At(range),
                    options.min_height, options.min_height_cap);
}

// Orients the plane's normal up: along `up` when given, else toward the
// sensor at the origin. False when `up` is given and the plane tilts more
// than the options allow.
bool OrientPlane(Eigen::Vector4f& plane, const SceneOptions& options) {
  plane /= plane.head<3>().norm();
  if (options.up) {
    const Eigen::Vector3f up = UnitUp(*options.up);
    if (plane.head<3>().dot(up) < 0) plane = -plane;
    const double cos_tilt = plane.head<3>().dot(up);
    return cos_tilt >=
           std::cos(options.max_plane_tilt_degrees * M_PI / 180.0) - 1e-6;
  }
  // The sensor (the origin) lies on the positive side: d > 0.
  if (plane[3] < 0) plane = -plane;
  return true;
}

// The plane's convex hull (ConvexHull of its points projected onto it).
Cloud::Ptr PlaneHull(const PlaneCandidate& plane) {
  pcl::ModelCoefficients::Ptr model(new pcl::ModelCoefficients);
  model->values.assign(plane.coefficients.data(),
                       plane.coefficients.data() + 4);
  Cloud::Ptr projected(new Cloud);
  pcl::ProjectInliers<pcl::PointXYZ> project;
  project.setModelType(pcl::SACMODEL_PLANE);
  project.setInputCloud(plane.hull_source);
  project.setModelCoefficients(model);
  project.filter(*projected);
  Cloud::Ptr hull(new Cloud);
  pcl::ConvexHull<pcl::PointXYZ> convex;
  convex.setDimension(2);
  convex.setInputCloud(projected);
  convex.reconstruct(*hull);
  return hull;
}

// The points in the prism above the hull, between min_height (the band's
// lowest floor) and max_height (ExtractPolygonalPrismData, "above" toward
// its viewpoint).
pcl::Indices PrismPoints(const Cloud::Ptr& cloud, const pcl::IndicesPtr& among,
                         const Cloud::Ptr& hull, const PlaneCandidate& plane,
                         const SceneOptions& options) {
  pcl::ExtractPolygonalPrismData<pcl::PointXYZ> prism;
  prism.setInputCloud(cloud);
  prism.setIndices(among);
  prism.setInputPlanarHull(hull);
  prism.setHeightLimits(options.min_height, options.max_height);
  // The viewpoint is on the side the normal points to: a point above the
  // hull's first corner.
  const Eigen::Vector3f view =
      (*hull)[0].getVector3fMap() + plane.coefficients.head<3>();
  prism.setViewPoint(view.x(), view.y(), view.z());
  pcl::PointIndices inside;
  prism.segment(inside);
  return std::move(inside.indices);
}

// A cluster of the prism's voxels and the input points in them.
struct Cluster {
  size_t voxels = 0;
  std::vector<int> points;  // input indices, ascending
};

// The clusters kept as objects, and the counts of those that were not.
struct KeptObjects {
  std::vector<std::vector<int>> objects;
  int beyond_max_objects = 0;
  int too_small = 0;
  int too_large = 0;
};

// Applies the size limits (in voxels), the nearest-first order and
// max_objects.
KeptObjects KeepObjects(std::vector<Cluster> clusters, const Cloud& cloud,
                        const SceneOptions& options) {
  KeptObjects result;
  std::vector<std::pair<double, std::vector<int>>> kept;
  for (Cluster& cluster : clusters) {
    const auto voxels = static_cast<int64_t>(cluster.voxels);
    if (voxels < options.min_object_voxels || cluster.points.empty()) {
      // A single stray voxel is noise, not an object too small to see.
      if (voxels > 1) ++result.too_small;
      continue;
    }
    if (voxels > options.max_object_voxels) {
      ++result.too_large;
      continue;
    }
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int i : cluster.points)
      sum += cloud[i].getVector3fMap().cast<double>();
    kept.emplace_back((sum / static_cast<double>(cluster.points.size())).norm(),
                      std::move(cluster.points));
  }
  std::sort(kept.begin(), kept.end(), [](const auto& a, const auto& b) {
    if (a.first != b.first) return a.first < b.first;
    return a.second.front() < b.second.front();
  });
  for (auto& [distance, points] : kept) {
    if (static_cast<int>(result.objects.size()) < options.max_objects) {
      result.objects.push_back(std::move(points));
    } else {
      ++result.beyond_max_objects;
    }
  }
  return result;
}

std::string PlaneReason(int64_t largest, size_t finite,
                        const SceneOptions& options) {
  if (largest == 0) {
    return absl::StrCat("no plane: none of the ", finite,
                        " points within max_range ", options.max_range,
                        " m lies on a plane",
                        options.up ? " perpendicular to up" : "");
  }
  return absl::StrCat("no plane: the largest plane has ", largest,
                      " points, fewer than min_plane_points ",
                      options.min_plane_points);
}

std::string NoObjectReason(const KeptObjects& result,
                           const SceneOptions& options) {
  return absl::StrCat(
      "no object on the plane: between the floor (min_height_sigmas ",
      options.min_height_sigmas, " × the table's spread, within min_height ",
      options.min_height, " and min_height_cap ", options.min_height_cap,
      " m) and max_height ", options.max_height, " m above it, ",
      result.too_small, " clusters have fewer than min_object_voxels ",
      options.min_object_voxels, " and ", result.too_large,
      " more than max_object_voxels ", options.max_object_voxels);
}

// The scene thinned by VoxelGrid, remembering which voxel each input point
// fell in.
struct Voxels {
  Cloud::Ptr cloud{new Cloud};
  pcl::VoxelGrid<pcl::PointXYZ> grid;
};

// The first step: the finite points in voxels of voxel_size.
std::unique_ptr<Voxels> Downsample(const PclScene& scene,
                                   const SceneOptions& options) {
  auto voxels = std::make_unique<Voxels>();
  const auto leaf = static_cast<float>(options.voxel_size);
  voxels->grid.setLeafSize(leaf, leaf, leaf);
  voxels->grid.setSaveLeafLayout(true);
  voxels->grid.setInputCloud(scene.cloud);
  voxels->grid.setIndices(scene.finite);
  voxels->grid.filter(*voxels->cloud);
  return voxels;
}

// The voxels among `among` within `distance` of `plane` (unit normal).
pcl::Indices WithinDistance(const Cloud& voxels, const pcl::Indices& among,
                            const Eigen::Vector4f& plane, double distance) {
  pcl::Indices within;
  for (int i : among) {
    if (std::abs(plane.head<3>().dot(voxels[i].getVector3fMap()) + plane[3]) <=
        distance) {
      within.push_back(i);
    }
  }
  return within;
}

// The least-squares plane through `points`, as SACSegmentation's
// optimized coefficients are: PCL's covariance and its least eigenvector
// (the free functions, not SampleConsensusModelPlane, whose instantiation
// in this translation unit would free PCL's own models with another
// allocator than theirs: an alloc-dealloc mismatch under AddressSanitizer).
Eigen::Vector4f FittedPlane(const Cloud& voxels, const pcl::Indices& points) {
  Eigen::Matrix3f covariance = Eigen::Matrix3f::Zero();
  Eigen::Vector4f centroid = Eigen::Vector4f::Zero();
  pcl::computeMeanAndCovarianceMatrix(voxels, points, covariance, centroid);
  float least = 0;
  Eigen::Vector3f normal;
  pcl::eigen33(covariance, least, normal);
  normal.normalize();
  return Eigen::Vector4f(normal.x(), normal.y(), normal.z(),
                         -normal.dot(centroid.head<3>()));
}

// The next largest plane among the `remaining` voxels (which loses its
// voxels), oriented up, with its input inliers counted; nullopt when no
// plane is left or it tilts too far from `up`.
std::optional<PlaneCandidate> NextPlane(const PclScene& scene,
                                        const Voxels& voxels,
                                        const pcl::IndicesPtr& remaining,
                                        const SceneOptions& options) {
  if (remaining->size() < 3) return std::nullopt;
  // RANSAC scores each hypothesis on every voxel it is given, and a crowded
  // table (a quarter of the voxels on it) takes it to its 1,000 iterations:
  // 15 ms on 6,000 voxels. The hypotheses are scored on an even sample of
  // at most kPlaneScoringVoxels (every k-th: the inlier fraction, which
  // sets the iterations RANSAC needs, is the sample's too), and the plane
  // is then refitted to all its inliers among the remaining voxels.
  const size_t every =
      (remaining->size() + kPlaneScoringVoxels - 1) / kPlaneScoringVoxels;
  pcl::IndicesPtr scored(new pcl::Indices);
  for (size_t k = 0; k < remaining->size(); k += every) {
    scored->push_back((*remaining)[k]);
  }
  pcl::SACSegmentation<pcl::PointXYZ> sac;
  sac.setOptimizeCoefficients(true);
  sac.setMethodType(pcl::SAC_RANSAC);
  sac.setDistanceThreshold(options.plane_distance);
  sac.setMaxIterations(1000);
  if (options.up) {
    sac.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
    sac.setAxis(UnitUp(*options.up));
    sac.setEpsAngle(options.max_plane_tilt_degrees * M_PI / 180.0);
  } else {
    sac.setModelType(pcl::SACMODEL_PLANE);
  }
  sac.setInputCloud(voxels.cloud);
  sac.setIndices(scored);
  pcl::PointIndices on_plane;
  pcl::ModelCoefficients model;
  sac.segment(on_plane, model);
  if (on_plane.indices.size() < 3 || model.values.size() != 4) {
    return std::nullopt;
  }
  if (every > 1) {
    Eigen::Vector4f plane(model.values[0], model.values[1], model.values[2],
                          model.values[3]);
    on_plane.indices = WithinDistance(*voxels.cloud, *remaining, plane,
                                      options.plane_distance);
    if (on_plane.indices.size() < 3) return std::nullopt;
    plane = FittedPlane(*voxels.cloud, on_plane.indices);
    on_plane.indices = WithinDistance(*voxels.cloud, *remaining, plane,
                                      options.plane_distance);
    for (int c = 0; c < 4; ++c) model.values[c] = plane[c];
  }
  std::vector<bool> taken(voxels.cloud->size(), false);
  for (int i : on_plane.indices) taken[i] = true;
  std::erase_if(*remaining, [&](int i) { return taken[i]; });

  PlaneCandidate candidate;
  for (int c = 0; c < 4; ++c) candidate.coefficients[c] = model.values[c];
  if (!OrientPlane(candidate.coefficients, options)) return std::nullopt;
  const Eigen::Vector3f normal = candidate.coefficients.head<3>();
  for (int i : *scene.finite) {
    const float distance = normal.dot((*scene.cloud)[i].getVector3fMap()) +
                           candidate.coefficients[3];
    if (std::abs(distance) <= options.plane_distance) ++candidate.inliers;
  }
  std::vector<double> ranges, heights;
  ranges.reserve(on_plane.indices.size());
  heights.reserve(on_plane.indices.size());
  for (int i : on_plane.indices) {
    const pcl::PointXYZ& voxel = (*voxels.cloud)[i];
    candidate.hull_source->push_back(voxel);
    ranges.push_back(voxel.getVector3fMap().norm());
    heights.push_back(normal.dot(voxel.getVector3fMap()) +
                      candidate.coefficients[3]);
  }
  candidate.noise = MeasureHeightNoise(ranges, heights);
  return candidate;
}

// The clusters standing on `plane`: EuclideanClusterExtraction of the
// voxels in the prism above its hull, each with the input points of its
// voxels that lie in the height band.
std::vector<Cluster> ClustersOnPlane(const PclScene& scene,
                                     const Voxels& voxels,
                                     const PlaneCandidate& plane,
                                     const Cloud::Ptr& hull,
                                     const SceneOptions& options) {
  pcl::IndicesPtr all(new pcl::Indices(voxels.cloud->size()));
  std::iota(all->begin(), all->end(), 0);
  pcl::IndicesPtr prism(
      new pcl::Indices(PrismPoints(voxels.cloud, all, hull, plane, options)));
  const Eigen::Vector3f normal = plane.coefficients.head<3>();
  const auto below_floor = [&](const pcl::PointXYZ& p) {
    const Eigen::Vector3f at = p.getVector3fMap();
    return normal.dot(at) + plane.coefficients[3] <
           BandFloor(options, plane.noise, at.norm());
  };
  std::erase_if(*prism, [&](int v) { return below_floor((*voxels.cloud)[v]); });
  if (prism->empty()) return {};
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(
      new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(voxels.cloud, prism);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> extraction;
  extraction.setClusterTolerance(options.cluster_tolerance);
  extraction.setMinClusterSize(1);
  extraction.setMaxClusterSize(std::numeric_limits<int>::max());
  extraction.setSearchMethod(tree);
  extraction.setInputCloud(voxels.cloud);
  extraction.setIndices(prism);
  std::vector<pcl::PointIndices> found;
  extraction.extract(found);

  std::vector<Cluster> clusters(found.size());
  std::vector<int> cluster_of(voxels.cloud->size(), -1);
  for (size_t c = 0; c < found.size(); ++c) {
    clusters[c].voxels = found[c].indices.size();
    for (int v : found[c].indices) cluster_of[v] = static_cast<int>(c);
  }
  for (int i : *scene.finite) {
    const pcl::PointXYZ& p = (*scene.cloud)[i];
    const float height = normal.dot(p.getVector3fMap()) + plane.coefficients[3];
    // Cheapest first: the band's widest bounds, then the point's voxel,
    // then the floor at its range.
    if (height < options.min_height || height > options.max_height) continue;
    const int voxel = voxels.grid.getCentroidIndex(p);
    if (voxel < 0 || cluster_of[voxel] < 0 || below_floor(p)) continue;
    clusters[cluster_of[voxel]].points.push_back(i);
  }
  return clusters;
}

// LCCP's supervoxels and its concavity test, as docs/RESULTS.md ("Touching
// objects") measured them: voxels of 8 mm seeded every 3 cm see the crease
// where two objects meet (1 cm voxels' normals blur it, 5 cm seeds leave
// fragments); shape alone (colour importance 0, since a stereo camera's
// colours are a projected texture, and colour cut labelled cans); a
// junction concave by more than 15° separates, and one convex only through
// a single neighbour (extended convexity, k = 1) does too, so that cuts are
// proposed freely: the memory decides which stand (DetectSceneObjects);
// segments of fewer than 3 supervoxels join their neighbour.
constexpr float kSupervoxelResolution = 0.008f;
constexpr float kSupervoxelSeed = 0.03f;
constexpr float kConcavityToleranceDegrees = 15;
constexpr uint32_t kConvexityNeighbours = 1;
constexpr uint32_t kMinSegmentSupervoxels = 3;

// The parts LCCP cuts an object (its input points, ascending) into: two or
// more, each of at least min_object_voxels voxels (a smaller segment joins
// the largest segment next to it), their points the object's, and which
// of them touch (LCCP's segment adjacency); none when it is one convex
// whole.
ObjectParts ConvexParts(const Cloud& cloud, const Voxels& voxels,
                        const std::vector<int>& points,
                        const SceneOptions& options) {
  using Point = pcl::PointXYZ;
  pcl::PointCloud<Point>::Ptr object(new pcl::PointCloud<Point>);
  object->reserve(points.size());
  for (int i : points) object->push_back(cloud[i]);
  pcl::SupervoxelClustering<Point> supervoxels(kSupervoxelResolution,
                                               kSupervoxelSeed);
  supervoxels.setUseSingleCameraTransform(false);
  supervoxels.setColorImportance(0);
  supervoxels.setSpatialImportance(1);
  supervoxels.setNormalImportance(4);
  supervoxels.setInputCloud(object);
  std::map<uint32_t, pcl::Supervoxel<Point>::Ptr> clusters;
  supervoxels.extract(clusters);
  if (clusters.size() < 2) return {};
  std::multimap<uint32_t, uint32_t> adjacency;
  supervoxels.getSupervoxelAdjacency(adjacency);
  pcl::LCCPSegmentation<Point> lccp;
  lccp.setConcavityToleranceThreshold(kConcavityToleranceDegrees);
  lccp.setSanityCheck(true);
  lccp.setSmoothnessCheck(true, kSupervoxelResolution, kSupervoxelSeed);
  lccp.setKFactor(kConvexityNeighbours);
  lccp.setMinSegmentSize(kMinSegmentSupervoxels);
  lccp.setInputSupervoxels(clusters, adjacency);
  lccp.segment();
  pcl::PointCloud<pcl::PointXYZL>::Ptr labelled = supervoxels.getLabeledCloud();
  lccp.relabelCloud(*labelled);
  std::map<uint32_t, std::set<uint32_t>> neighbours;
  lccp.getSegmentAdjacencyMap(neighbours);

  // Each segment's points and voxels; a point no supervoxel took (label 0)
  // stays with the largest segment.
  std::map<uint32_t, std::vector<int>> segments;
  for (size_t k = 0; k < points.size(); ++k) {
    segments[(*labelled)[k].label].push_back(points[k]);
  }
  const auto voxel_count = [&](const std::vector<int>& part) {
    std::vector<int> in;
    in.reserve(part.size());
    for (int i : part) in.push_back(voxels.grid.getCentroidIndex(cloud[i]));
    std::sort(in.begin(), in.end());
    return std::unique(in.begin(), in.end()) - in.begin();
  };
  std::map<uint32_t, int64_t> size;
  for (const auto& [label, part] : segments) {
    if (label != 0) size[label] = voxel_count(part);
  }
  if (size.size() < 2) return {};
  const auto largest_of = [&](const auto& labels) {
    uint32_t best = 0;
    for (uint32_t label : labels) {
      if (size.contains(label) && (best == 0 || size[label] > size[best])) {
        best = label;
      }
    }
    return best;
  };
  std::vector<uint32_t> all;
  for (const auto& [label, voxels_in] : size) all.push_back(label);
  // Segments below the size limit join, smallest first, the largest
  // segment next to them (or the largest of all when none is).
  std::vector<uint32_t> by_size = all;
  std::sort(by_size.begin(), by_size.end(),
            [&](uint32_t a, uint32_t b) { return size[a] < size[b]; });
  std::map<uint32_t, uint32_t> joined_to;
  const auto root = [&](uint32_t label) {
    while (joined_to.contains(label)) label = joined_to[label];
    return label;
  };
  for (uint32_t label : by_size) {
    if (size[label] >= options.min_object_voxels) continue;
    std::set<uint32_t> next;
    for (uint32_t n : neighbours[label]) {
      if (root(n) != label) next.insert(root(n));
    }
    std::vector<uint32_t> others;
    for (uint32_t l : all) {
      if (root(l) == l && l != label) others.push_back(l);
    }
    const uint32_t into = next.empty() ? largest_of(others) : largest_of(next);
    if (into == 0) break;
    joined_to[label] = into;
    size[into] += size[label];
  }
  std::vector<uint32_t> roots;
  for (uint32_t label : all) {
    if (root(label) == label) roots.push_back(label);
  }
  const uint32_t largest = largest_of(roots);
  std::map<uint32_t, std::vector<int>> parts;
  for (auto& [label, part] : segments) {
    const uint32_t into = label == 0 ? largest : root(label);
    std::vector<int>& to = parts[into];
    to.insert(to.end(), part.begin(), part.end());
  }
  if (parts.size() < 2) return {};
  ObjectParts result;
  std::map<uint32_t, int> number;
  for (auto& [label, part] : parts) {
    std::sort(part.begin(), part.end());
    number[label] = static_cast<int>(result.points.size());
    result.points.push_back(std::move(part));
  }
  std::set<std::pair<int, int>> adjacent;
  for (const auto& [label, next] : neighbours) {
    for (uint32_t n : next) {
      const int a = number[root(label)], b = number[root(n)];
      if (a != b) adjacent.insert({std::min(a, b), std::max(a, b)});
    }
  }
  result.adjacent.assign(adjacent.begin(), adjacent.end());
  return result;
}

// The plane as the result reports it.
SupportPlane SupportOf(const PlaneCandidate& plane, const Cloud& hull) {
  SupportPlane support;
  for (int c = 0; c < 4; ++c) support.coefficients[c] = plane.coefficients[c];
  support.inliers = plane.inliers;
  support.noise = plane.noise;
  for (const pcl::PointXYZ& corner : hull) {
    support.hull.push_back({corner.x, corner.y, corner.z});
  }
  return support;
}

// The chain: Downsample; then, for each of the largest planes in turn,
// NextPlane and PlaneHull, then ClustersOnPlane and KeepObjects. The first
// plane with an object on it is the table; with none, the largest plane
// with the reason.
TableTopSegmentation Segment(const PclScene& scene,
                             const SceneOptions& options) {
  SceneStageTimes times;
  const std::unique_ptr<Voxels> voxels =
      Timed(times.voxels, [&] { return Downsample(scene, options); });
  pcl::IndicesPtr remaining(new pcl::Indices(voxels->cloud->size()));
  std::iota(remaining->begin(), remaining->end(), 0);

  int64_t largest = 0;
  std::optional<TableTopSegmentation> first;
  for (int tried = 0; tried < kMaxPlanesTried; ++tried) {
    const std::optional<PlaneCandidate> plane = Timed(times.plane, [&] {
      return NextPlane(scene, *voxels, remaining, options);
    });
    if (plane) largest = std::max(largest, plane->inliers);
    if (!plane || plane->inliers < options.min_plane_points) break;
    const Cloud::Ptr hull =
        Timed(times.plane, [&] { return PlaneHull(*plane); });
    if (hull->size() < 3) continue;
    KeptObjects kept = Timed(times.objects, [&] {
      return KeepObjects(ClustersOnPlane(scene, *voxels, *plane, hull, options),
                         *scene.cloud, options);
    });
    TableTopSegmentation on_plane;
    on_plane.plane = SupportOf(*plane, *hull);
    on_plane.too_small = kept.too_small;
    on_plane.too_large = kept.too_large;
    on_plane.objects_not_recognized = kept.beyond_max_objects;
    if (kept.objects.empty()) {
      on_plane.reason = NoObjectReason(kept, options);
      if (!first) first = std::move(on_plane);
      continue;
    }
    on_plane.objects = std::move(kept.objects);
    if (options.split_touching) {
      on_plane.parts = Timed(times.objects, [&] {
        std::vector<ObjectParts> parts;
        for (const std::vector<int>& object : on_plane.objects) {
          parts.push_back(ConvexParts(*scene.cloud, *voxels, object, options));
        }
        return parts;
      });
    }
    on_plane.times = times;
    return on_plane;
  }
  TableTopSegmentation result;
  if (first) {
    result = *std::move(first);
  } else {
    result.reason = PlaneReason(largest, scene.finite->size(), options);
  }
  result.times = times;
  return result;
}

}  // namespace

double HeightNoise::At(double range) const {
  if (spread.empty()) return 0;
  const auto band = static_cast<size_t>(std::max(range, 0.0) / kBand);
  return spread[std::min(band, spread.size() - 1)];
}

absl::StatusOr<TableTopSegmentation> SegmentTableTop(
    const SceneCloud& scene, const SceneOptions& options) {
  if (absl::Status valid = ValidateSceneOptions(options); !valid.ok()) {
    return valid;
  }
  const PointCloud& points = scene.points;
  if (points.xyz.size() % 3 != 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "xyz has ", points.xyz.size(), " values; it must hold 3 per point"));
  }
  if (!points.rgb.empty() && points.rgb.size() != points.xyz.size()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "rgb has ", points.rgb.size(), " values for ", points.size(),
        " points; it must be empty or hold 3 per point"));
  }
  if (uint64_t{scene.width} * scene.height != scene.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat("width × height is ", scene.width, " × ", scene.height,
                     " = ", uint64_t{scene.width} * scene.height,
                     "; it must equal the ", scene.size(), " points"));
  }
  const PclScene pcl_scene = ToPcl(scene, options.max_range);
  if (pcl_scene.finite->size() < 3) {
    TableTopSegmentation result;
    result.reason = absl::StrCat(
        "no plane: the scene has ", pcl_scene.finite->size(),
        " finite points within max_range ", options.max_range, " m");
    return result;
  }
  return Segment(pcl_scene, options);
}

}  // namespace objmem
