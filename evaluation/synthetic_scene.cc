#include "evaluation/synthetic_scene.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "absl/strings/str_cat.h"

namespace objmem {
namespace {

struct Vec {
  double x = 0, y = 0, z = 0;
  Vec operator+(const Vec& o) const { return {x + o.x, y + o.y, z + o.z}; }
  Vec operator-(const Vec& o) const { return {x - o.x, y - o.y, z - o.z}; }
  Vec operator*(double s) const { return {x * s, y * s, z * s}; }
  double dot(const Vec& o) const { return x * o.x + y * o.y + z * o.z; }
  Vec cross(const Vec& o) const {
    return {y * o.z - z * o.y, z * o.x - x * o.z, x * o.y - y * o.x};
  }
  Vec unit() const { return *this * (1 / std::sqrt(dot(*this))); }
};

// The world: table top z = 0, x to the right, y away from the camera.
constexpr double kTableMinX = -0.6, kTableMaxX = 0.6;
constexpr double kTableMinY = -0.35, kTableMaxY = 0.45;
constexpr double kFloorZ = -0.72;
constexpr double kRowY = 0.05;
const Vec kCamera{0, -0.75, 0.6};
const Vec kTarget{0, 0.1, 0};

// The camera's optical frame (x right, y down, z forward) in the world.
struct Camera {
  Vec position;
  Vec x, y, z;
  Vec ToCamera(const Vec& world) const {
    const Vec d = world - position;
    return {x.dot(d), y.dot(d), z.dot(d)};
  }
  Vec ToWorldDirection(const Vec& c) const {
    return x * c.x + y * c.y + z * c.z;
  }
};

// The default camera turned `azimuth` (radians) about the vertical through
// the target.
Camera LookAtTable(double azimuth) {
  Camera camera;
  const Vec from = kCamera - kTarget;
  // Unturned, exactly the default (kTarget + from need not round back to
  // it), so that renders without azimuth stay bit for bit as they were.
  camera.position =
      azimuth == 0
          ? kCamera
          : kTarget +
                Vec{std::cos(azimuth) * from.x - std::sin(azimuth) * from.y,
                    std::sin(azimuth) * from.x + std::cos(azimuth) * from.y,
                    from.z};
  camera.z = (kTarget - camera.position).unit();
  camera.x = camera.z.cross(Vec{0, 0, 1}).unit();
  camera.y = camera.z.cross(camera.x);
  return camera;
}

// The rotation whose columns are the camera's axes in the world, as a unit
// quaternion (x, y, z, w).
std::array<double, 4> Orientation(const Camera& c) {
  const double m00 = c.x.x, m01 = c.y.x, m02 = c.z.x;
  const double m10 = c.x.y, m11 = c.y.y, m12 = c.z.y;
  const double m20 = c.x.z, m21 = c.y.z, m22 = c.z.z;
  const double trace = m00 + m11 + m22;
  double x, y, z, w;
  if (trace > 0) {
    const double s = 0.5 / std::sqrt(trace + 1);
    w = 0.25 / s;
    x = (m21 - m12) * s;
    y = (m02 - m20) * s;
    z = (m10 - m01) * s;
  } else if (m00 > m11 && m00 > m22) {
    const double s = 2 * std::sqrt(1 + m00 - m11 - m22);
    w = (m21 - m12) / s;
    x = 0.25 * s;
    y = (m01 + m10) / s;
    z = (m02 + m20) / s;
  } else if (m11 > m22) {
    const double s = 2 * std::sqrt(1 + m11 - m00 - m22);
    w = (m02 - m20) / s;
    x = (m01 + m10) / s;
    y = 0.25 * s;
    z = (m12 + m21) / s;
  } else {
    const double s = 2 * std::sqrt(1 + m22 - m00 - m11);
    w = (m10 - m01) / s;
    x = (m02 + m20) / s;
    y = (m12 + m21) / s;
    z = 0.25 * s;
  }
  const double n = std::sqrt(x * x + y * y + z * z + w * w);
  return {x / n, y / n, z / n, w / n};
}

// Mean distance from a sample of points to their nearest neighbour.
double PointSpacing(const PointCloud& view) {
  const size_t n = view.size();
  const size_t step = std::max<size_t>(1, n / 200);
  double sum = 0;
  int count = 0;
  for (size_t i = 0; i < n; i += step) {
    double best = std::numeric_limits<double>::infinity();
    for (size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      double d2 = 0;
      for (int c = 0; c < 3; ++c) {
        const double d = view.xyz[3 * i + c] - view.xyz[3 * j + c];
        d2 += d * d;
      }
      if (d2 > 0) best = std::min(best, d2);
    }
    if (std::isfinite(best)) {
      sum += std::sqrt(best);
      ++count;
    }
  }
  return count > 0 ? sum / count : 0.005;
}

struct Placed {
  double x, y;  // footprint centre on the table
};

}  // namespace

absl::StatusOr<SyntheticScene> RenderSyntheticScene(
    const std::vector<const PointCloud*>& views,
    const SyntheticSceneOptions& options) {
  if (!(options.gap >= 0) || !std::isfinite(options.gap)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "gap is ", options.gap, "; it must be a finite value >= 0 (metres)"));
  }
  if (!(options.sensor.noise >= 0) || !std::isfinite(options.sensor.noise)) {
    return absl::InvalidArgumentError(
        absl::StrCat("sensor.noise is ", options.sensor.noise,
                     "; it must be a finite value >= 0 (Kinects)"));
  }
  if (!options.positions.empty() && options.positions.size() != views.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat("positions has ", options.positions.size(), " for ",
                     views.size(), " views; give one per view or none"));
  }
  struct Extent {
    double min[3], max[3];
  };
  std::vector<Extent> extents;
  for (size_t k = 0; k < views.size(); ++k) {
    const PointCloud& view = *views[k];
    if (view.size() == 0) {
      return absl::InvalidArgumentError(
          absl::StrCat("view ", k, " has no points"));
    }
    Extent e;
    for (int c = 0; c < 3; ++c) {
      e.min[c] = std::numeric_limits<double>::infinity();
      e.max[c] = -std::numeric_limits<double>::infinity();
    }
    for (size_t i = 0; i < view.size(); ++i) {
      for (int c = 0; c < 3; ++c) {
        e.min[c] = std::min<double>(e.min[c], view.xyz[3 * i + c]);
        e.max[c] = std::max<double>(e.max[c], view.xyz[3 * i + c]);
      }
    }
    extents.push_back(e);
  }

  // The row(s): footprints side by side along x, `gap` apart, wrapped to a
  // second row behind when the table is too narrow; centred, with a
  // millimetre jitter along y.
  std::mt19937_64 random(options.seed);
  std::uniform_real_distribution<double> jitter(-0.01, 0.01);
  std::vector<Placed> placed(views.size());
  const double usable = (kTableMaxX - kTableMinX) - 0.1;
  size_t first = 0;
  double row_y = options.at_edge ? kTableMinY : kRowY;
  while (first < views.size()) {
    size_t last = first;
    double width = 0;
    while (last < views.size()) {
      const double w = extents[last].max[0] - extents[last].min[0];
      const double next = width + (last > first ? options.gap : 0) + w;
      if (last > first && next > usable) break;
      width = next;
      ++last;
    }
    double x = -width / 2;
    double deepest = 0;
    for (size_t k = first; k < last; ++k) {
      const double w = extents[k].max[0] - extents[k].min[0];
      const double d = extents[k].max[1] - extents[k].min[1];
      deepest = std::max(deepest, d);
      placed[k].x = x + w / 2;
      placed[k].y =
          options.at_edge ? kTableMinY + 0.005 + d / 2 : row_y + jitter(random);
      x += w + options.gap;
    }
    row_y += deepest + std::max(options.gap, 0.05);
    first = last;
  }
  for (size_t k = 0; k < options.positions.size(); ++k) {
    placed[k] = {options.positions[k][0], options.positions[k][1]};
  }

  const SensorModel& sensor = options.sensor;
  const Camera camera =
      LookAtTable(options.camera_azimuth_degrees * M_PI / 180);
  const Vec& eye = camera.position;
  const size_t pixels = static_cast<size_t>(sensor.width) * sensor.height;
  std::vector<double> depth(pixels, std::numeric_limits<double>::infinity());
  std::vector<int> owner(pixels, -2);  // -2 nothing, -1 table/floor, k view
  std::vector<std::array<uint8_t, 3>> color(pixels, {0, 0, 0});

  // Table and floor: each pixel's ray against the two planes.
  for (int v = 0; v < sensor.height; ++v) {
    for (int u = 0; u < sensor.width; ++u) {
      const Vec ray = camera.ToWorldDirection(
          {(u - sensor.cx) / sensor.fx, (v - sensor.cy) / sensor.fy, 1});
      if (ray.z >= 0) continue;
      const size_t p = static_cast<size_t>(v) * sensor.width + u;
      const double t_table = -eye.z / ray.z;
      const Vec hit = eye + ray * t_table;
      if (hit.x >= kTableMinX && hit.x <= kTableMaxX && hit.y >= kTableMinY &&
          hit.y <= kTableMaxY) {
        depth[p] = t_table;  // ray has camera z = 1: t is the depth
        owner[p] = -1;
        color[p] = {150, 140, 130};
        continue;
      }
      const double t_floor = (kFloorZ - eye.z) / ray.z;
      depth[p] = t_floor;
      owner[p] = -1;
      color[p] = {90, 90, 90};
    }
  }

  // The occluder: each pixel's ray against the box (the slab method).
  const std::array<double, 3>& lo = options.occluder_min;
  const std::array<double, 3>& hi = options.occluder_max;
  if (lo[0] < hi[0] && lo[1] < hi[1] && lo[2] < hi[2]) {
    for (int v = 0; v < sensor.height; ++v) {
      for (int u = 0; u < sensor.width; ++u) {
        const Vec ray = camera.ToWorldDirection(
            {(u - sensor.cx) / sensor.fx, (v - sensor.cy) / sensor.fy, 1});
        const double origin[3] = {eye.x, eye.y, eye.z};
        const double direction[3] = {ray.x, ray.y, ray.z};
        double enter = 0, leave = std::numeric_limits<double>::infinity();
        for (int a = 0; a < 3; ++a) {
          if (direction[a] == 0) {
            if (origin[a] < lo[a] || origin[a] > hi[a]) enter = leave + 1;
            continue;
          }
          double t0 = (lo[a] - origin[a]) / direction[a];
          double t1 = (hi[a] - origin[a]) / direction[a];
          if (t0 > t1) std::swap(t0, t1);
          enter = std::max(enter, t0);
          leave = std::min(leave, t1);
        }
        const size_t p = static_cast<size_t>(v) * sensor.width + u;
        if (enter <= leave && enter > 0 && enter < depth[p]) {
          depth[p] = enter;  // ray has camera z = 1: t is the depth
          owner[p] = -1;
          color[p] = {200, 170, 150};
        }
      }
    }
  }

  // The views, as discs as wide as their point spacing.
  for (size_t k = 0; k < views.size(); ++k) {
    const PointCloud& view = *views[k];
    const Extent& e = extents[k];
    const Vec offset{placed[k].x - (e.min[0] + e.max[0]) / 2,
                     placed[k].y - (e.min[1] + e.max[1]) / 2, -e.min[2]};
    const double spacing = PointSpacing(view);
    for (size_t i = 0; i < view.size(); ++i) {
      const Vec world =
          Vec{view.xyz[3 * i], view.xyz[3 * i + 1], view.xyz[3 * i + 2]} +
          offset;
      const Vec c = camera.ToCamera(world);
      if (c.z <= 0.1) continue;
      const double u = sensor.fx * c.x / c.z + sensor.cx;
      const double v = sensor.fy * c.y / c.z + sensor.cy;
      const int radius = std::max(
          0, static_cast<int>(std::ceil(0.6 * spacing * sensor.fx / c.z)) - 1);
      const int u0 = static_cast<int>(std::lround(u));
      const int v0 = static_cast<int>(std::lround(v));
      for (int dv = -radius; dv <= radius; ++dv) {
        for (int du = -radius; du <= radius; ++du) {
          if (du * du + dv * dv > radius * radius) continue;
          const int pu = u0 + du, pv = v0 + dv;
          if (pu < 0 || pv < 0 || pu >= sensor.width || pv >= sensor.height) {
            continue;
          }
          const size_t p = static_cast<size_t>(pv) * sensor.width + pu;
          if (c.z >= depth[p]) continue;
          depth[p] = c.z;
          owner[p] = static_cast<int>(k);
          if (view.has_color()) {
            color[p] = {view.rgb[3 * i], view.rgb[3 * i + 1],
                        view.rgb[3 * i + 2]};
          } else {
            color[p] = {128, 128, 128};
          }
        }
      }
    }
  }

  SyntheticScene scene;
  scene.truth.resize(views.size());
  scene.cloud.width = static_cast<uint32_t>(sensor.width);
  scene.cloud.height = static_cast<uint32_t>(sensor.height);
  scene.cloud.points.xyz.resize(3 * pixels);
  scene.cloud.points.rgb.resize(3 * pixels);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::normal_distribution<double> unit_noise(0, 1);
  for (size_t p = 0; p < pixels; ++p) {
    float* xyz = &scene.cloud.points.xyz[3 * p];
    std::copy(color[p].begin(), color[p].end(),
              scene.cloud.points.rgb.begin() + 3 * p);
    if (owner[p] == -2) {
      xyz[0] = xyz[1] = xyz[2] = nan;
      continue;
    }
    double z = depth[p];
    if (sensor.noise > 0) {
      const double sigma = 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4);
      z += sensor.noise * sigma * unit_noise(random);
    }
    const int u = static_cast<int>(p % sensor.width);
    const int v = static_cast<int>(p / sensor.width);
    xyz[0] = static_cast<float>((u - sensor.cx) / sensor.fx * z);
    xyz[1] = static_cast<float>((v - sensor.cy) / sensor.fy * z);
    xyz[2] = static_cast<float>(z);
    if (owner[p] >= 0) scene.truth[owner[p]].push_back(static_cast<int>(p));
  }
  const Vec up = camera.ToCamera(eye + Vec{0, 0, 1});
  scene.up = {static_cast<float>(up.x), static_cast<float>(up.y),
              static_cast<float>(up.z)};
  scene.camera_position = {eye.x, eye.y, eye.z};
  scene.camera_orientation = Orientation(camera);
  return scene;
}

}  // namespace objmem
