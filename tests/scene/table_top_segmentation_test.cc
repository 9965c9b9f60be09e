#include "scene/table_top_segmentation.h"

#include <gtest/gtest.h>
#include <pcl/console/print.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <random>

#include "cloud_io/cloud_io.h"
#include "evaluation/synthetic_scene.h"
#include "recognition/good_descriptor.h"
#include "recognition/object_view.h"
#include "recognition/recognition_options.h"
#include "scene/scene_detection.h"
#include "scene/scene_object.h"
#include "tests/test_data.h"

namespace objmem {
namespace {

// Signed height of a point above the plane.
float Height(const SupportPlane& plane, const float* p) {
  const auto& c = plane.coefficients;
  return c[0] * p[0] + c[1] * p[1] + c[2] * p[2] + c[3];
}

// PCL's console verbosity is process-global and unguarded: the scene room
// (the one that runs PCL; cloud_io reads files without it) quiets it once,
// as the program starts, and no call writes it (a call from a request's
// thread would race PCL's reads of it on another).
TEST(TableTopSegmentationTest, PclConsoleIsQuietFromTheStartAndNoCallSetsIt) {
  EXPECT_EQ(pcl::console::getVerbosityLevel(), pcl::console::L_ALWAYS);
  pcl::console::setVerbosityLevel(pcl::console::L_WARN);
  SceneCloud empty;
  ASSERT_TRUE(SegmentTableTop(empty, SceneOptions{}).ok());
  EXPECT_EQ(pcl::console::getVerbosityLevel(), pcl::console::L_WARN);
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
}

// The real frame (shared/datasets/scenes): one table seen at an angle, one
// mug with its handle on it, a wall behind. Organized as it comes, and the
// same points as an unorganized cloud.
TEST(TableTopSegmentationTest, TheRealSceneHasATableAndOneMugOnIt) {
  OBJMEM_REQUIRE_REAL_SCENE(path);
  absl::StatusOr<SceneCloud> scene = LoadSceneFile(*path);
  ASSERT_TRUE(scene.ok()) << scene.status();
  ASSERT_TRUE(scene->organized());
  EXPECT_EQ(scene->width, 640u);
  EXPECT_EQ(scene->height, 480u);
  for (const bool organized : {true, false}) {
    SCOPED_TRACE(organized ? "organized" : "unorganized");
    SceneCloud input = *scene;
    if (!organized) {
      input.width = static_cast<uint32_t>(input.size());
      input.height = 1;
    }
    absl::StatusOr<TableTopSegmentation> found =
        SegmentTableTop(input, SceneOptions{});
    ASSERT_TRUE(found.ok()) << found.status();
    ASSERT_TRUE(found->plane.has_value()) << found->reason;
    EXPECT_TRUE(found->reason.empty()) << found->reason;
    // A table seen from above at an angle: its normal points up (camera
    // y is down) and toward the camera; most of the frame is on it.
    const SupportPlane& table = *found->plane;
    EXPECT_LT(table.coefficients[1], -0.7f);
    EXPECT_GT(table.coefficients[3], 0.0f);
    EXPECT_GE(table.inliers, 100'000);
    EXPECT_GE(table.hull.size(), 3u);
    for (const auto& corner : table.hull) {
      EXPECT_NEAR(Height(table, corner.data()), 0.0f, 0.02f);
    }
    ASSERT_EQ(found->objects.size(), 1u);
    EXPECT_EQ(found->objects_not_recognized, 0);

    // The mug: some 15,000 points from the band's floor (within 2 mm and
    // 1 cm, three of the table's spreads at their range) to 12 cm above the
    // table, its box about 8–14 cm on each side (body and handle), every
    // point inside the box.
    const PointCloud mug = ObjectPoints(input, found->objects[0]);
    EXPECT_GT(mug.size(), 10'000u);
    EXPECT_LT(mug.size(), 25'000u);
    EXPECT_TRUE(
        std::is_sorted(found->objects[0].begin(), found->objects[0].end()));
    EXPECT_EQ(mug.rgb.size(), mug.xyz.size());
    for (size_t i = 0; i < mug.size(); ++i) {
      const float* p = &mug.xyz[3 * i];
      const float h = Height(table, p);
      const double range = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
      ASSERT_GE(h, std::clamp(3 * table.noise.At(range), 0.002, 0.01) - 1e-6);
      ASSERT_LE(h, 0.13f);
    }
    absl::StatusOr<PrincipalAxes> frame = ObjectFrame(mug, std::nullopt);
    ASSERT_TRUE(frame.ok()) << frame.status();
    absl::StatusOr<SceneObjectGeometry> box =
        ComputeSceneObjectGeometry(mug, *frame, GoodOptions{});
    ASSERT_TRUE(box.ok()) << box.status();
    for (float side : box->box_extents) {
      EXPECT_GT(side, 0.06f);
      EXPECT_LT(side, 0.16f);
    }
    for (size_t i = 0; i < mug.size(); ++i) {
      for (int c = 0; c < 3; ++c) {
        ASSERT_GE(mug.xyz[3 * i + c], box->min[c]);
        ASSERT_LE(mug.xyz[3 * i + c], box->max[c]);
      }
    }
    // The table-aligned frame: the box's third axis is the table's normal.
    const std::array<float, 3> up = {
        table.coefficients[0], table.coefficients[1], table.coefficients[2]};
    absl::StatusOr<PrincipalAxes> aligned = ObjectFrame(mug, up);
    ASSERT_TRUE(aligned.ok()) << aligned.status();
    absl::StatusOr<SceneObjectGeometry> upright =
        ComputeSceneObjectGeometry(mug, *aligned, GoodOptions{});
    ASSERT_TRUE(upright.ok());
    const auto& q = upright->box_orientation;
    // The rotation's third column (the box's Z in the sensor frame).
    const float zx = 2 * (q[0] * q[2] + q[3] * q[1]);
    const float zy = 2 * (q[1] * q[2] - q[3] * q[0]);
    const float zz = 1 - 2 * (q[0] * q[0] + q[1] * q[1]);
    EXPECT_NEAR(std::abs(zx * up[0] + zy * up[1] + zz * up[2]), 1.0f, 1e-3f);
    EXPECT_NEAR(upright->box_extents[2], 0.11f, 0.02f);  // the mug's height
  }
}

// With the robot's up, the plane is searched perpendicular to it only: the
// real scene's table along the table's up, and for any other up a plane
// whose normal is within max_plane_tilt_degrees of it, or none.
TEST(TableTopSegmentationTest, UpPicksThePlanePerpendicularToIt) {
  OBJMEM_REQUIRE_REAL_SCENE(path);
  absl::StatusOr<SceneCloud> scene = LoadSceneFile(*path);
  ASSERT_TRUE(scene.ok());
  const std::array<float, 3> ups[] = {
      {0.0f, -2.0f, -1.4f}, {1.0f, 0.0f, 0.0f}, {0.0f, 0.0f, -1.0f}};
  for (const auto& up : ups) {
    SCOPED_TRACE(::testing::Message() << up[0] << " " << up[1] << " " << up[2]);
    SceneOptions options;
    options.up = up;
    absl::StatusOr<TableTopSegmentation> found =
        SegmentTableTop(*scene, options);
    ASSERT_TRUE(found.ok());
    if (&up == &ups[0]) {
      ASSERT_TRUE(found->plane.has_value()) << found->reason;
      EXPECT_EQ(found->objects.size(), 1u);
    }
    if (!found->plane) {
      EXPECT_NE(found->reason.find("no plane"), std::string::npos);
      continue;
    }
    const auto& c = found->plane->coefficients;
    const float length =
        std::sqrt(up[0] * up[0] + up[1] * up[1] + up[2] * up[2]);
    const float cosine = (c[0] * up[0] + c[1] * up[1] + c[2] * up[2]) / length;
    EXPECT_GE(cosine, std::cos(15 * M_PI / 180) - 1e-3);
  }
}

// A synthetic table: a 1 × 0.6 m grid of points 0.8 m below and in front of
// the sensor (camera axes: y down), and boxes standing on it.
SceneCloud TableWithBoxes(int boxes, float box_side, float spacing,
                          float table_step = 0.004f) {
  SceneCloud scene;
  auto add = [&](float x, float y, float z) {
    scene.points.xyz.insert(scene.points.xyz.end(), {x, y, z});
    scene.points.rgb.insert(scene.points.rgb.end(), {200, 120, 40});
  };
  for (float x = -0.5f; x <= 0.5f; x += table_step) {
    for (float z = 0.7f; z <= 1.3f; z += table_step) add(x, 0.4f, z);
  }
  for (int b = 0; b < boxes; ++b) {
    const float x0 = -0.45f + static_cast<float>(b % 10) * spacing;
    const float z0 = 0.75f + static_cast<float>(b / 10) * spacing;
    // The box's top and its front face (what the sensor sees).
    for (float u = 0; u <= box_side; u += 0.003f) {
      for (float v = 0; v <= box_side; v += 0.003f) {
        add(x0 + u, 0.4f - box_side, z0 + v);
        add(x0 + u, 0.4f - 0.012f - v * (box_side - 0.012f) / box_side, z0);
      }
    }
  }
  scene.width = static_cast<uint32_t>(scene.size());
  scene.height = 1;
  return scene;
}

TEST(TableTopSegmentationTest, ObjectsComeNearestFirstAndTheRestAreCounted) {
  // 40 boxes of 5 cm, 10 cm apart: the nearest 32 are kept, 8 counted.
  const SceneCloud scene = TableWithBoxes(40, 0.05f, 0.1f);
  absl::StatusOr<TableTopSegmentation> found =
      SegmentTableTop(scene, SceneOptions{});
  ASSERT_TRUE(found.ok()) << found.status();
  ASSERT_TRUE(found->plane.has_value()) << found->reason;
  ASSERT_EQ(found->objects.size(), 32u);
  EXPECT_EQ(found->objects_not_recognized, 8);
  double previous = 0;
  for (const std::vector<int>& object : found->objects) {
    const PointCloud points = ObjectPoints(scene, object);
    double c[3] = {0, 0, 0};
    for (size_t i = 0; i < points.size(); ++i) {
      for (int k = 0; k < 3; ++k) c[k] += points.xyz[3 * i + k];
    }
    const double distance = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]) /
                            static_cast<double>(points.size());
    EXPECT_GE(distance, previous);
    previous = distance;
  }
  SceneOptions few;
  few.max_objects = 3;
  found = SegmentTableTop(scene, few);
  ASSERT_TRUE(found.ok());
  EXPECT_EQ(found->objects.size(), 3u);
  EXPECT_EQ(found->objects_not_recognized, 37);
}

// An object with no reference frame (a perfectly straight upright rod) is
// counted, not an error: the box beside it is still described.
TEST(SceneDetectionTest, AnObjectWithoutAFrameIsCountedNotAnError) {
  SceneCloud scene = TableWithBoxes(1, 0.05f, 0.1f);
  for (float y = 0.39f; y > 0.05f; y -= 0.003f) {
    scene.points.xyz.insert(scene.points.xyz.end(), {0.3f, y, 1.0f});
    scene.points.rgb.insert(scene.points.rgb.end(), {10, 200, 10});
  }
  scene.width = static_cast<uint32_t>(scene.size());
  absl::StatusOr<DetectedScene> detected = DetectSceneObjects(
      scene, SceneOptions{}, ServiceDefaultRecognitionOptions());
  ASSERT_TRUE(detected.ok()) << detected.status();
  EXPECT_EQ(detected->objects.size(), 1u);
  EXPECT_EQ(detected->objects_not_described, 1);
  EXPECT_FALSE(detected->objects[0].view.shape.empty());
}

// split_touching on the real frame's mug: LCCP proposes parts that
// together are the mug (each ascending, at least min_object_voxels, the
// touching pairs among them), and DetectSceneObjects takes them exactly
// where the judge says the parts are known better: a judge that knows
// small pieces best (distance = points) splits the mug, one that knows
// large ones best (1 / points) keeps it whole, as do no judge, a memory
// that knows nothing and the switch off; pieces stand only when known at
// least a tenth nearer than the whole; the judge's error is the call's.
TEST(SceneDetectionTest, SplitTouchingProposesPartsAndTheMemoryDecides) {
  OBJMEM_REQUIRE_REAL_SCENE(path);
  absl::StatusOr<SceneCloud> scene = LoadSceneFile(*path);
  ASSERT_TRUE(scene.ok()) << scene.status();
  SceneOptions split;
  split.split_touching = true;
  absl::StatusOr<TableTopSegmentation> plain =
      SegmentTableTop(*scene, SceneOptions{});
  absl::StatusOr<TableTopSegmentation> found = SegmentTableTop(*scene, split);
  ASSERT_TRUE(plain.ok() && found.ok());
  EXPECT_TRUE(plain->parts.empty());
  ASSERT_EQ(found->objects, plain->objects);
  ASSERT_EQ(found->parts.size(), 1u);
  const ObjectParts& parts = found->parts[0];
  ASSERT_GE(parts.points.size(), 2u) << "the mug's handle and body";
  std::vector<int> all;
  for (const std::vector<int>& part : parts.points) {
    EXPECT_TRUE(std::is_sorted(part.begin(), part.end()));
    // At 1 cm voxels a part of min_object_voxels has at least as many
    // points as voxels.
    EXPECT_GE(part.size(), static_cast<size_t>(split.min_object_voxels));
    all.insert(all.end(), part.begin(), part.end());
  }
  std::sort(all.begin(), all.end());
  EXPECT_EQ(all, found->objects[0]);
  ASSERT_FALSE(parts.adjacent.empty());
  for (const auto& [a, b] : parts.adjacent) {
    EXPECT_LT(a, b);
    EXPECT_LT(static_cast<size_t>(b), parts.points.size());
  }

  const RecognitionOptions recognition = ServiceDefaultRecognitionOptions();
  const auto detect = [&](const SceneOptions& options,
                          const NearestDistance& nearest) {
    absl::StatusOr<DetectedScene> detected =
        DetectSceneObjects(*scene, options, recognition, nearest);
    EXPECT_TRUE(detected.ok()) << detected.status();
    return detected.ok() ? *std::move(detected) : DetectedScene{};
  };
  // Known at a distance of the object's points to the power `exponent`.
  const auto by_points = [](float exponent) -> NearestDistance {
    return [exponent](const DetectedObject& object) {
      return absl::StatusOr<std::optional<float>>(
          std::pow(static_cast<float>(object.indices.size()), exponent));
    };
  };
  const DetectedScene small_best = detect(split, by_points(1));
  EXPECT_EQ(small_best.objects_split, 1);
  ASSERT_EQ(small_best.objects.size(), parts.points.size());
  std::vector<int> standing;
  for (const DetectedObject& object : small_best.objects) {
    EXPECT_FALSE(object.view.shape.empty());
    standing.insert(standing.end(), object.indices.begin(),
                    object.indices.end());
  }
  std::sort(standing.begin(), standing.end());
  EXPECT_EQ(standing, found->objects[0]);

  // The margin: pieces known 15 % nearer than the whole stand, 5 % do not
  // (no union is nearer than its pieces, so none is joined).
  const size_t whole_points = found->objects[0].size();
  const auto pieces_nearer = [whole_points](float factor) -> NearestDistance {
    return [whole_points, factor](const DetectedObject& object) {
      return absl::StatusOr<std::optional<float>>(
          object.indices.size() == whole_points ? 1.0f : factor);
    };
  };
  EXPECT_EQ(detect(split, pieces_nearer(0.85f)).objects.size(),
            parts.points.size());
  EXPECT_EQ(detect(split, pieces_nearer(0.95f)).objects.size(), 1u);

  const DetectedScene large_best = detect(split, by_points(-1));
  EXPECT_EQ(large_best.objects_split, 0);
  ASSERT_EQ(large_best.objects.size(), 1u);
  EXPECT_EQ(large_best.objects[0].indices, found->objects[0]);
  EXPECT_EQ(detect(split, nullptr).objects.size(), 1u);
  EXPECT_EQ(detect(split,
                   [](const DetectedObject&) {
                     return absl::StatusOr<std::optional<float>>(std::nullopt);
                   })
                .objects.size(),
            1u);
  int asked = 0;
  const NearestDistance counting = [&](const DetectedObject& object) {
    ++asked;
    return by_points(1)(object);
  };
  EXPECT_EQ(detect(SceneOptions{}, counting).objects.size(), 1u);
  EXPECT_EQ(asked, 0) << "no proposal, no search";

  absl::StatusOr<DetectedScene> failed =
      DetectSceneObjects(*scene, split, recognition, [](const DetectedObject&) {
        return absl::StatusOr<std::optional<float>>(
            absl::UnavailableError("the memory is gone"));
      });
  EXPECT_EQ(failed.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_EQ(failed.status().message(), "the memory is gone");
}

// The columns of a unit quaternion's (x, y, z, w) rotation.
std::array<std::array<float, 3>, 3> Axes(const std::array<float, 4>& q) {
  const float x = q[0], y = q[1], z = q[2], w = q[3];
  return {
      {{1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w)},
       {2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w)},
       {2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y)}}};
}

// With table_aligned_frame, each object is posed and described on the
// paper's table-aligned frame: one axis of its box along the table's
// normal, and its GOOD the single view's on that frame; without, on its
// own principal axes. On the real frame and on a synthetic one of five
// restaurant views, and the option changes at least one description.
TEST(SceneDetectionTest, TheTableAlignedFrameIsTheTablesWhenAsked) {
  std::vector<SceneCloud> scenes;
  if (std::optional<std::string> real = testing::RealScenePath()) {
    scenes.push_back(*LoadSceneFile(*real));
  } else if (testing::DatasetRequired()) {
    FAIL() << "real scene required (OBJMEM_REQUIRE_DATASET=1) but absent";
  }
  std::vector<PointCloud> views;
  for (const char* view : {"cup/cup_0", "cocacola/cocacola_0", "pepsi/pepsi_0",
                           "plate/plate_0", "fork/fork_0"}) {
    views.push_back(
        *LoadPointCloudFile(testing::SampleDataDir() + "/" + view + ".pcd"));
  }
  std::vector<const PointCloud*> placed;
  for (const PointCloud& view : views) placed.push_back(&view);
  scenes.push_back(RenderSyntheticScene(placed, {})->cloud);

  const RecognitionOptions recognition = ServiceDefaultRecognitionOptions();
  int objects = 0, changed = 0;
  for (const SceneCloud& scene : scenes) {
    SceneOptions aligned;
    aligned.table_aligned_frame = true;
    absl::StatusOr<DetectedScene> on =
        DetectSceneObjects(scene, aligned, recognition);
    absl::StatusOr<DetectedScene> off =
        DetectSceneObjects(scene, SceneOptions{}, recognition);
    ASSERT_TRUE(on.ok()) << on.status();
    ASSERT_TRUE(off.ok()) << off.status();
    ASSERT_TRUE(on->segmentation.plane.has_value());
    const auto& c = on->segmentation.plane->coefficients;
    const std::array<float, 3> normal = {c[0], c[1], c[2]};
    ASSERT_EQ(on->objects.size(), off->objects.size());
    ASSERT_FALSE(on->objects.empty());
    for (size_t k = 0; k < on->objects.size(); ++k) {
      const DetectedObject& object = on->objects[k];
      float best = 0;
      for (const auto& axis : Axes(object.geometry.box_orientation)) {
        best =
            std::max(best, std::fabs(axis[0] * normal[0] + axis[1] * normal[1] +
                                     axis[2] * normal[2]));
      }
      EXPECT_GT(best, 0.9999f) << "object " << k << "'s box is off the table";
      absl::StatusOr<PrincipalAxes> frame = ObjectFrame(object.cloud, normal);
      ASSERT_TRUE(frame.ok()) << frame.status();
      absl::StatusOr<ObjectView> single =
          DescribePreparedCloud(object.cloud, recognition, &*frame);
      ASSERT_TRUE(single.ok()) << single.status();
      EXPECT_EQ(object.view.shape, single->shape) << "object " << k;
      absl::StatusOr<ObjectView> own =
          DescribePreparedCloud(off->objects[k].cloud, recognition, nullptr);
      ASSERT_TRUE(own.ok()) << own.status();
      EXPECT_EQ(off->objects[k].view.shape, own->shape) << "object " << k;
      ++objects;
      changed += object.view.shape != off->objects[k].view.shape;
    }
  }
  EXPECT_GT(changed, 0) << "the option changed none of " << objects
                        << " descriptions";
}

// The real table without its mug: the mug's pixels blanked, nothing stands
// on the table, however low the floor follows the table's own spread.
TEST(TableTopSegmentationTest, TheRealTableAloneHasNothingOnIt) {
  OBJMEM_REQUIRE_REAL_SCENE(path);
  absl::StatusOr<SceneCloud> scene = LoadSceneFile(*path);
  ASSERT_TRUE(scene.ok()) << scene.status();
  absl::StatusOr<TableTopSegmentation> found =
      SegmentTableTop(*scene, SceneOptions{});
  ASSERT_TRUE(found.ok()) << found.status();
  ASSERT_EQ(found->objects.size(), 1u);
  // The spread a stereo camera's table has: under a millimetre at 1 m,
  // above nothing.
  const HeightNoise& noise = found->plane->noise;
  EXPECT_GT(noise.At(1.0), 0.0001);
  EXPECT_LT(noise.At(1.0), 0.001);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int i : found->objects[0]) {
    std::fill_n(scene->points.xyz.begin() + 3 * i, 3, nan);
  }
  found = SegmentTableTop(*scene, SceneOptions{});
  ASSERT_TRUE(found.ok()) << found.status();
  ASSERT_TRUE(found->plane.has_value()) << found->reason;
  EXPECT_TRUE(found->objects.empty()) << found->objects.size() << " objects";
  EXPECT_NE(found->reason.find("no object on the plane"), std::string::npos)
      << found->reason;
}

// The band's floor follows the sensor: an empty synthetic table seen
// through no noise, a Kinect's and 1.5 times it, has a measured spread
// that grows with the noise (none without), and nothing on it. A plate
// (1.9 cm high) on it is found through a Kinect's noise, with the floor at
// three spreads: more than half its pixels, where the fixed centimetre
// keeps less than half (the evaluation's "missed").
TEST(TableTopSegmentationTest, TheFloorFollowsTheTablesSpread) {
  double spread_before = -1;
  for (const double noise : {0.0, 1.0, 1.5}) {
    SCOPED_TRACE(noise);
    SyntheticSceneOptions rendering;
    rendering.sensor.noise = noise;
    absl::StatusOr<SyntheticScene> empty = RenderSyntheticScene({}, rendering);
    ASSERT_TRUE(empty.ok()) << empty.status();
    absl::StatusOr<TableTopSegmentation> found =
        SegmentTableTop(empty->cloud, SceneOptions{});
    ASSERT_TRUE(found.ok()) << found.status();
    ASSERT_TRUE(found->plane.has_value()) << found->reason;
    EXPECT_TRUE(found->objects.empty()) << found->objects.size() << " objects";
    const double spread = found->plane->noise.At(1.0);
    if (noise == 0) {
      EXPECT_LT(spread, 1e-5);
    } else {
      EXPECT_GT(spread, 1.5 * spread_before);
    }
    spread_before = std::max(spread, 1e-5);
  }

  absl::StatusOr<PointCloud> plate =
      LoadPointCloudFile(testing::SampleDataDir() + "/plate/plate_0.pcd");
  ASSERT_TRUE(plate.ok()) << plate.status();
  absl::StatusOr<SyntheticScene> scene =
      RenderSyntheticScene({&*plate}, SyntheticSceneOptions{});
  ASSERT_TRUE(scene.ok()) << scene.status();
  absl::StatusOr<TableTopSegmentation> found =
      SegmentTableTop(scene->cloud, SceneOptions{});
  ASSERT_TRUE(found.ok()) << found.status();
  ASSERT_EQ(found->objects.size(), 1u) << found->reason;
  const size_t pixels = scene->truth[0].size();
  std::vector<int> common;
  std::set_intersection(found->objects[0].begin(), found->objects[0].end(),
                        scene->truth[0].begin(), scene->truth[0].end(),
                        std::back_inserter(common));
  EXPECT_GT(common.size(), pixels / 2) << common.size() << " of " << pixels;
  // Each point kept lies above the floor at its range.
  const SupportPlane& table = *found->plane;
  for (int i : found->objects[0]) {
    const float* p = &scene->cloud.points.xyz[3 * i];
    const double range = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    ASSERT_GE(Height(table, p),
              std::clamp(3 * table.noise.At(range), 0.002, 0.01) - 1e-6);
  }
  SceneOptions fixed;
  fixed.min_height = 0.01;
  fixed.min_height_sigmas = 0;
  absl::StatusOr<TableTopSegmentation> above_a_centimetre =
      SegmentTableTop(scene->cloud, fixed);
  ASSERT_TRUE(above_a_centimetre.ok()) << above_a_centimetre.status();
  const size_t kept = above_a_centimetre->objects.empty()
                          ? 0
                          : above_a_centimetre->objects[0].size();
  EXPECT_LT(kept, pixels / 2) << "the fixed centimetre keeps " << kept;
}

TEST(TableTopSegmentationTest, FiveHundredClustersAreCountedNotDropped) {
  // 500 boxes of 3 cm, 5 cm apart, on a larger table.
  SceneCloud scene;
  for (float x = -0.7f; x <= 0.7f; x += 0.005f) {
    for (float z = 0.5f; z <= 2.0f; z += 0.005f) {
      scene.points.xyz.insert(scene.points.xyz.end(), {x, 0.4f, z});
    }
  }
  int placed = 0;
  for (int row = 0; row < 25 && placed < 500; ++row) {
    for (int column = 0; column < 20 && placed < 500; ++column, ++placed) {
      const float x0 = -0.6f + static_cast<float>(column) * 0.06f;
      const float z0 = 0.55f + static_cast<float>(row) * 0.055f;
      for (float u = 0; u <= 0.03f; u += 0.002f) {
        for (float v = 0; v <= 0.03f; v += 0.002f) {
          scene.points.xyz.insert(scene.points.xyz.end(),
                                  {x0 + u, 0.37f, z0 + v});
          scene.points.xyz.insert(scene.points.xyz.end(),
                                  {x0 + u, 0.385f - v * 0.4f, z0});
        }
      }
    }
  }
  scene.width = static_cast<uint32_t>(scene.size());
  SceneOptions options;
  options.min_object_voxels = 5;
  absl::StatusOr<TableTopSegmentation> found = SegmentTableTop(scene, options);
  ASSERT_TRUE(found.ok()) << found.status();
  ASSERT_TRUE(found->plane.has_value()) << found->reason;
  EXPECT_EQ(found->objects.size(), 32u);
  EXPECT_EQ(found->objects.size() + found->objects_not_recognized, 500u);
}

TEST(TableTopSegmentationTest, AllTooSmallIsAPlaneWithNoObjectsAndTheReason) {
  const SceneCloud scene = TableWithBoxes(5, 0.02f, 0.15f);
  absl::StatusOr<TableTopSegmentation> found =
      SegmentTableTop(scene, SceneOptions{});
  ASSERT_TRUE(found.ok()) << found.status();
  ASSERT_TRUE(found->plane.has_value()) << found->reason;
  EXPECT_TRUE(found->objects.empty());
  EXPECT_EQ(found->too_small, 5);
  EXPECT_NE(found->reason.find("5 clusters have fewer than min_object_voxels"),
            std::string::npos)
      << found->reason;
}

TEST(TableTopSegmentationTest, NoPlaneIsAnAnswerWithTheReason) {
  // All NaN.
  SceneCloud nan_frame;
  nan_frame.width = 64;
  nan_frame.height = 48;
  nan_frame.points.xyz.assign(3 * 64 * 48,
                              std::numeric_limits<float>::quiet_NaN());
  absl::StatusOr<TableTopSegmentation> found =
      SegmentTableTop(nan_frame, SceneOptions{});
  ASSERT_TRUE(found.ok()) << found.status();
  EXPECT_FALSE(found->plane.has_value());
  EXPECT_TRUE(found->objects.empty());
  EXPECT_NE(found->reason.find("0 finite points"), std::string::npos)
      << found->reason;

  // A small table: its plane is smaller than min_plane_points.
  SceneCloud small;
  for (float x = 0; x < 0.2f; x += 0.01f) {
    for (float z = 0.8f; z < 1.0f; z += 0.01f) {
      small.points.xyz.insert(small.points.xyz.end(), {x, 0.4f, z});
    }
  }
  small.width = static_cast<uint32_t>(small.size());
  found = SegmentTableTop(small, SceneOptions{});
  ASSERT_TRUE(found.ok());
  EXPECT_FALSE(found->plane.has_value());
  EXPECT_NE(found->reason.find("fewer than min_plane_points 10000"),
            std::string::npos)
      << found->reason;

  // Random points in a cube: no plane at all.
  SceneCloud noise;
  std::mt19937 random(7);
  std::uniform_real_distribution<float> coordinate(-0.5f, 0.5f);
  for (int i = 0; i < 20'000; ++i) {
    noise.points.xyz.insert(
        noise.points.xyz.end(),
        {coordinate(random), coordinate(random), 1.0f + coordinate(random)});
  }
  noise.width = static_cast<uint32_t>(noise.size());
  found = SegmentTableTop(noise, SceneOptions{});
  ASSERT_TRUE(found.ok());
  EXPECT_FALSE(found->plane.has_value());
  EXPECT_FALSE(found->reason.empty());
}

TEST(TableTopSegmentationTest, BadInputNamesTheFieldAndTheLimit) {
  SceneCloud scene = TableWithBoxes(1, 0.05f, 0.1f);
  scene.height = 2;  // width × height no longer the point count
  absl::StatusOr<TableTopSegmentation> found =
      SegmentTableTop(scene, SceneOptions{});
  ASSERT_EQ(found.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(found.status().message().find("width × height"), std::string::npos);
  scene.height = 1;
  scene.points.rgb.pop_back();
  found = SegmentTableTop(scene, SceneOptions{});
  ASSERT_EQ(found.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(found.status().message().find("rgb"), std::string::npos);
}

TEST(SceneOptionsTest, EachBadOptionIsNamedWithItsLimit) {
  struct Case {
    void (*set)(SceneOptions&);
    std::string message;
  };
  const Case cases[] = {
      {[](SceneOptions& o) { o.cluster_tolerance = -1; }, "cluster_tolerance"},
      {[](SceneOptions& o) { o.plane_distance = 0; }, "plane_distance"},
      {[](SceneOptions& o) { o.max_range = std::nan(""); }, "max_range"},
      {[](SceneOptions& o) { o.min_height = 0.6; },
       "min_height is 0.6; it must be at most min_height_cap (0.01)"},
      {[](SceneOptions& o) { o.min_height_cap = 0.6; },
       "min_height_cap is 0.6; it must be below max_height (0.5)"},
      {[](SceneOptions& o) { o.min_height = -0.1; }, "min_height"},
      {[](SceneOptions& o) { o.min_height_sigmas = -1; },
       "min_height_sigmas is -1; it must be in [0, 100]"},
      {[](SceneOptions& o) { o.min_height_sigmas = std::nan(""); },
       "min_height_sigmas"},
      {[](SceneOptions& o) { o.min_object_voxels = 0; }, "min_object_voxels"},
      {[](SceneOptions& o) { o.max_object_voxels = 10; },
       "at least min_object_voxels"},
      {[](SceneOptions& o) { o.max_objects = 0; }, "max_objects"},
      {[](SceneOptions& o) { o.max_objects = 257; }, "max_objects"},
      {[](SceneOptions& o) { o.min_plane_points = 2; }, "min_plane_points"},
      {[](SceneOptions& o) { o.voxel_size = 0.03; }, "cluster_tolerance"},
      {[](SceneOptions& o) { o.voxel_size = 0.001; }, "max_range / 500"},
      {[](SceneOptions& o) { o.max_plane_tilt_degrees = 91; },
       "max_plane_tilt_degrees"},
      {[](SceneOptions& o) {
         o.up = std::array<float, 3>{0, 0, 0};
       },
       "up is (0, 0, 0)"},
      {[](SceneOptions& o) {
         o.up = std::array<float, 3>{0, std::nanf(""), 1};
       },
       "up"},
  };
  EXPECT_TRUE(ValidateSceneOptions(SceneOptions{}).ok());
  for (const Case& c : cases) {
    SceneOptions options;
    c.set(options);
    const absl::Status status = ValidateSceneOptions(options);
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << c.message;
    EXPECT_NE(status.message().find(c.message), std::string::npos)
        << status.message();
  }
}

}  // namespace
}  // namespace objmem
