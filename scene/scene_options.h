#ifndef OBJMEM_SCENE_SCENE_OPTIONS_H_
#define OBJMEM_SCENE_SCENE_OPTIONS_H_

// The scene room: a whole frame in, the objects standing on its table out
// (the paper's Object Detection step, before Representation and
// Recognition). It may use the cloud and recognition rooms and, privately,
// PCL's segmentation, filters, sample consensus and surface modules; it
// knows nothing of memories, storage or gRPC.

#include <array>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "absl/status/status.h"

namespace objmem {

inline constexpr int kMaxSceneObjects = 256;

// How a scene is cut into the table and the objects on it. Every default is
// set here once, with the anchor it comes from, and every field's name,
// unit and limits once in SceneOptionFields; a request may override any of
// them, a server sets its own defaults with flags of the same names.
struct SceneOptions {
  // The direction away from gravity in the sensor frame (from the robot's
  // TF), any length > 0. When set, the support plane must be perpendicular
  // to it (within max_plane_tilt_degrees) and "above" is along it; when
  // unset, the support plane is the largest plane with objects on it and
  // "above" is the side the sensor sees it from.
  std::optional<std::array<float, 3>> up;
  // How far from the support plane a point may be and still lie on it
  // (metres, > 0): 0.02 as ORK's tabletop and RACE.
  double plane_distance = 0.02;
  // The fewest points the support plane may have (>= 3): 10,000, as PCL's
  // organized segmentation demo asks of a 640 × 480 frame. A smaller
  // largest plane is "no plane" with that reason.
  int min_plane_points = 10'000;
  // With `up`: the largest angle between the plane's normal and up.
  double max_plane_tilt_degrees = 15;
  // The band above the plane objects stand in (metres), up to 0.5 m as
  // ORK's tabletop. Its floor follows the sensor: at a point's range it is
  // min_height_sigmas times the table's own spread about its plane there
  // (SupportPlane::noise), never below min_height and never above
  // min_height_cap (0 <= min_height <= min_height_cap < max_height).
  // Three spreads, the usual 3-sigma rule: 99.9 % of the table's voxels
  // lie below it, the few above are scattered single voxels far below
  // min_object_voxels, and a plate 1.9 cm high keeps all but its bottom
  // 2–3 mm on a Kinect at 1 m. The cap is ORK's fixed centimetre, so that
  // a camera noisier than a Kinect (whose three spreads would cut real
  // objects) gets no higher floor than that rule gave; min_height's 2 mm
  // is a guard for noise-free frames (a simulator's), where the spread is
  // nil.
  // docs/RESULTS.md, "Objects that lie flat", has the evidence.
  double min_height = 0.002;
  double min_height_sigmas = 3;
  double min_height_cap = 0.01;
  double max_height = 0.5;
  // Points of one object are closer than this to each other (metres, > 0):
  // 0.02 as PCL's cluster extraction tutorial.
  double cluster_tolerance = 0.02;
  // An object covers this many voxels (of voxel_size) at least and at most
  // (1 <= min <= max), so that the limits mean the same surface at any
  // sensor resolution and range. At least 30: about 30 cm² of visible
  // surface at 1 cm voxels, as ORK's tabletop asks (300 points of 3 mm
  // voxels); PCL's tutorial's 100 (of 1 cm voxels) would miss a small cup.
  // At most 25,000 as PCL's cluster extraction tutorial. Clusters outside
  // are counted, not recognized.
  int min_object_voxels = 30;
  int max_object_voxels = 25'000;
  // Points farther from the sensor are ignored (metres, > 0): 2.1 as RACE
  // (a Kinect's depth is unreliable beyond).
  double max_range = 2.1;
  // The most objects recognized in one scene (1 to kMaxSceneObjects): the
  // nearest 32;
  // the rest are counted.
  int max_objects = 32;
  // Unorganized frames are thinned to one point per cube of this side
  // (metres, > 0, at most cluster_tolerance) before the plane and the
  // clusters are searched; each object keeps all its input points.
  double voxel_size = 0.01;
  // The paper's constraint for objects on a table: GOOD's third axis
  // follows the table's normal instead of the object's least principal
  // axis, both for the object's pose and for its description (when the
  // memory describes with GOOD). Off: each object is described exactly as a
  // Recognize of its points would describe it (docs/RESULTS.md, "Scenes",
  // has the evidence for this default).
  bool table_aligned_frame = false;
  // Objects that touch are one Euclidean cluster. With this on, each
  // cluster is also cut where two convex surfaces meet in a concave crease
  // (PCL's supervoxels and LCCP), and the memory decides which parts stand
  // alone (DetectSceneObjects): a cup cut from the bottle it touches is a
  // cup the memory knows, a bowl cut into its inside and outside is two
  // pieces it knows worse than the bowl. It finds 82–89 % of touching
  // objects where the Euclidean path finds 14–32 %, and cuts nothing that
  // stands 3–5 cm apart; off by default for its cost, 2–5 ms a frame per
  // object and 17 ms per carton (a VGA frame with 5 objects goes from 22 to
  // 34 ms through the server, over the 33 ms budget). docs/RESULTS.md,
  // "Touching objects", has the evidence; BENCHMARKS.md the cost.
  bool split_touching = false;

  bool operator==(const SceneOptions&) const = default;
};

// One field of SceneOptions, as every door names and checks it: the flags
// (--name-with-dashes), the wire (objmem.v1.SceneOptions' field of the same
// name and type), the JSON and query names (the wire's), and the errors.
// The table of them is the one list of the options; the defaults are
// SceneOptions' own.
struct SceneOptionField {
  enum class Kind { kVector, kReal, kCount, kSwitch };
  std::string_view name;
  Kind kind;
  // The member it names: one of these, by kind (none for kVector: `up`).
  double SceneOptions::*real = nullptr;
  int SceneOptions::*count = nullptr;
  bool SceneOptions::*on = nullptr;
  // A value's limits: at least `low` (above it, with low_open) and at most
  // `high`; a real is also finite.
  double low = 0;
  bool low_open = false;
  double high = 0;
  std::string_view unit;  // "metres", "degrees", "points", "voxels", ""
  std::string_view help;  // what it is, for a flag's help
};
// Every field, `up` first, in objmem.v1.SceneOptions' order.
std::span<const SceneOptionField> SceneOptionFields();

// How a door names an option in its errors ("--cluster-tolerance" for
// "cluster_tolerance"); the name itself by default.
using OptionNamer = std::function<std::string(std::string_view field)>;

// InvalidArgument naming the option (as `name` spells it) and its limit,
// e.g. "cluster_tolerance is -1; it must be a finite value > 0 (metres)":
// each field's limits from SceneOptionFields, then the limits between
// fields (min_height at most min_height_cap, which is below max_height,
// voxel_size at most
// cluster_tolerance and at least max_range / 500, max_object_voxels at
// least min_object_voxels).
absl::Status ValidateSceneOptions(const SceneOptions& options,
                                  const OptionNamer& name = nullptr);

}  // namespace objmem

#endif  // OBJMEM_SCENE_SCENE_OPTIONS_H_
