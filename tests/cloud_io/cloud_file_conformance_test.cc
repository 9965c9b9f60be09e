// objmem's own PCD and PLY readers against PCL's, the reference they
// replace: each cloud is written by PCL in every encoding PCL writes, then
// read back by both; the points must agree bit for bit (NaN for NaN) and the
// colours byte for byte. PCL appears here only, as the oracle.
#include <gtest/gtest.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "cloud_io/cloud_io.h"
#include "tests/test_data.h"

namespace objmem {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZRGB>;

// PCL's PLY reader reports each property it skips (the camera element its
// writer adds) on its console.
[[maybe_unused]] const bool kPclConsoleQuiet = [] {
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  return true;
}();

bool SameBits(float a, float b) {
  return std::memcmp(&a, &b, sizeof(a)) == 0 ||
         (std::isnan(a) && std::isnan(b));
}

// What PCL's reader gives for the file, in objmem's layout.
SceneCloud ReadWithPcl(const std::string& path, bool ply) {
  Cloud cloud;
  const int rc = ply ? pcl::io::loadPLYFile(path, cloud)
                     : pcl::io::loadPCDFile(path, cloud);
  EXPECT_EQ(rc, 0) << path;
  SceneCloud scene;
  scene.width = cloud.width;
  scene.height = cloud.height;
  scene.points.xyz.resize(3 * cloud.size());
  scene.points.rgb.resize(3 * cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    const pcl::PointXYZRGB& p = cloud[i];
    std::memcpy(&scene.points.xyz[3 * i], p.data, 3 * sizeof(float));
    scene.points.rgb[3 * i] = p.r;
    scene.points.rgb[3 * i + 1] = p.g;
    scene.points.rgb[3 * i + 2] = p.b;
  }
  return scene;
}

void ExpectSame(const SceneCloud& ours, const SceneCloud& pcl,
                const std::string& what) {
  ASSERT_EQ(ours.width, pcl.width) << what;
  ASSERT_EQ(ours.height, pcl.height) << what;
  ASSERT_EQ(ours.points.xyz.size(), pcl.points.xyz.size()) << what;
  // Bit for bit at once; point by point (NaN for NaN) where that fails.
  size_t differing = 0;
  if (std::memcmp(ours.points.xyz.data(), pcl.points.xyz.data(),
                  ours.points.xyz.size() * sizeof(float)) != 0) {
    for (size_t i = 0; i < ours.points.xyz.size(); ++i) {
      differing += !SameBits(ours.points.xyz[i], pcl.points.xyz[i]);
    }
  }
  EXPECT_EQ(differing, 0u) << what << ": coordinates differ";
  EXPECT_EQ(ours.points.rgb, pcl.points.rgb) << what;
}

// Every encoding PCL writes: PCD ascii, binary and binary_compressed, PLY
// ascii and binary; each read back by both readers.
void CheckEveryEncoding(const Cloud& cloud, const std::string& what) {
  testing::TempDir dir;
  const std::string stem = dir.path() + "/cloud";
  pcl::PCDWriter pcd;
  ASSERT_EQ(pcd.writeASCII(stem + "_ascii.pcd", cloud, 8), 0);
  ASSERT_EQ(pcd.writeBinary(stem + "_binary.pcd", cloud), 0);
  ASSERT_EQ(pcd.writeBinaryCompressed(stem + "_compressed.pcd", cloud), 0);
  pcl::PLYWriter ply;
  ASSERT_EQ(ply.write(stem + "_ascii.ply", cloud, false), 0);
  ASSERT_EQ(ply.write(stem + "_binary.ply", cloud, true), 0);
  for (const char* encoding : {"_ascii.pcd", "_binary.pcd", "_compressed.pcd",
                               "_ascii.ply", "_binary.ply"}) {
    const std::string path = stem + encoding;
    const bool is_ply = std::string(encoding).ends_with(".ply");
    absl::StatusOr<SceneCloud> ours = LoadSceneFile(path);
    ASSERT_TRUE(ours.ok()) << what << encoding << ": " << ours.status();
    SceneCloud pcl_read = ReadWithPcl(path, is_ply);
    if (is_ply) {
      // PCL's PLY reader drops an organized cloud's shape; so does objmem's,
      // since PLY has none.
      pcl_read.width = static_cast<uint32_t>(pcl_read.size());
      pcl_read.height = 1;
    }
    ExpectSame(*ours, pcl_read, what + encoding);
    // Received bytes read as the file does.
    const std::string bytes = testing::ReadTextFile(path);
    absl::StatusOr<SceneCloud> parsed = ParseSceneFile(bytes, "upload");
    ASSERT_TRUE(parsed.ok()) << parsed.status();
    ExpectSame(*parsed, *ours, what + encoding + " as bytes");
  }
}

Cloud FromScene(const SceneCloud& scene) {
  Cloud cloud;
  cloud.width = scene.width;
  cloud.height = scene.height;
  cloud.is_dense = false;
  for (size_t i = 0; i < scene.size(); ++i) {
    pcl::PointXYZRGB p;
    p.x = scene.points.xyz[3 * i];
    p.y = scene.points.xyz[3 * i + 1];
    p.z = scene.points.xyz[3 * i + 2];
    if (scene.points.has_color()) {
      p.r = scene.points.rgb[3 * i];
      p.g = scene.points.rgb[3 * i + 1];
      p.b = scene.points.rgb[3 * i + 2];
    }
    cloud.push_back(p);
  }
  cloud.width = scene.width;
  cloud.height = scene.height;
  return cloud;
}

TEST(CloudFileConformanceTest, DatasetViewsReadAsPclReadsThem) {
  for (const char* view : {"/cup/cup_0.pcd", "/fork/fork_0.pcd",
                           "/plate/plate_0.pcd", "/pepsi/pepsi_0.pcd"}) {
    const std::string path = testing::SampleDataDir() + view;
    absl::StatusOr<SceneCloud> ours = LoadSceneFile(path);
    ASSERT_TRUE(ours.ok()) << ours.status();
    ExpectSame(*ours, ReadWithPcl(path, false), view);
    CheckEveryEncoding(FromScene(*ours), view);
  }
}

// The real organized frame (binary_compressed, with NaNs where the camera
// saw nothing), as it is and re-encoded.
TEST(CloudFileConformanceTest, TheRealFrameReadsAsPclReadsIt) {
  OBJMEM_REQUIRE_REAL_SCENE(path);
  absl::StatusOr<SceneCloud> ours = LoadSceneFile(*path);
  ASSERT_TRUE(ours.ok()) << ours.status();
  EXPECT_EQ(ours->width, 640u);
  EXPECT_EQ(ours->height, 480u);
  ExpectSame(*ours, ReadWithPcl(*path, false), "real frame");
  CheckEveryEncoding(FromScene(*ours), "real frame");
}

// A synthetic frame with what files carry: NaN rows and columns, negative
// and tiny and large coordinates, every colour channel value.
TEST(CloudFileConformanceTest, SyntheticFramesReadAsPclReadsThem) {
  std::mt19937 random(7);
  std::uniform_real_distribution<float> coordinate(-50.0f, 50.0f);
  Cloud cloud(37, 23);
  for (size_t i = 0; i < cloud.size(); ++i) {
    pcl::PointXYZRGB& p = cloud[i];
    if (i % 37 == 5 || i / 37 == 11) {
      p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
    } else {
      p.x = coordinate(random);
      p.y = coordinate(random) * 1e-6f;
      p.z = coordinate(random) * 1e6f;
    }
    p.r = static_cast<uint8_t>(i);
    p.g = static_cast<uint8_t>(255 - i);
    p.b = static_cast<uint8_t>(i * 7);
  }
  cloud.is_dense = false;
  CheckEveryEncoding(cloud, "synthetic organized");
  Cloud flat = cloud;
  flat.width = static_cast<uint32_t>(flat.size());
  flat.height = 1;
  CheckEveryEncoding(flat, "synthetic unorganized");
}

// Files with more fields than objmem reads (normals, curvature), written
// by PCL from its own point types: the extra fields are skipped.
TEST(CloudFileConformanceTest, ExtraFieldsAreSkipped) {
  pcl::PointCloud<pcl::PointXYZRGBNormal> normals;
  for (int i = 0; i < 50; ++i) {
    pcl::PointXYZRGBNormal p;
    p.x = 0.01f * i;
    p.y = -0.02f * i;
    p.z = 1.0f + 0.001f * i;
    p.r = static_cast<uint8_t>(5 * i);
    p.g = 17;
    p.b = static_cast<uint8_t>(200 - i);
    p.normal_x = 1;
    p.normal_y = p.normal_z = 0;
    p.curvature = 0.5f;
    normals.push_back(p);
  }
  testing::TempDir dir;
  pcl::PCDWriter writer;
  for (int mode = 0; mode < 3; ++mode) {
    const std::string path = dir.path() + "/normals.pcd";
    ASSERT_EQ(mode == 0   ? writer.writeASCII(path, normals)
              : mode == 1 ? writer.writeBinary(path, normals)
                          : writer.writeBinaryCompressed(path, normals),
              0);
    absl::StatusOr<SceneCloud> ours = LoadSceneFile(path);
    ASSERT_TRUE(ours.ok()) << ours.status();
    ExpectSame(*ours, ReadWithPcl(path, false),
               "normals, mode " + std::to_string(mode));
  }
}

}  // namespace
}  // namespace objmem
