#ifndef OBJMEM_TESTS_BENCHMARKS_SCENE_FRAMES_H_
#define OBJMEM_TESTS_BENCHMARKS_SCENE_FRAMES_H_

#include <string>
#include <vector>

#include "cloud/point_cloud.h"
#include "cloud/scene_cloud.h"

namespace objmem::testing {

// One frame of the set the scene benchmarks measure over (issue 44 §0): a
// speed figure taken on one frame holds for that frame only.
struct SceneFrame {
  std::string name;
  SceneCloud cloud;
};

// The set, every frame 640 × 480 and organized:
//   - "real": the shared stereo frame, one mug (or, without ../shared, a
//     synthetic frame of the samples);
//   - "synthetic-3", "-5", "-10": RenderSyntheticScene of that many views
//     5 cm apart (two rows for ten), Kinect noise;
//   - "real+3", "real+6": the real frame with that many views composited
//     onto its table (CompositeOnTable); "real+cartons": three cartons
//     (30 × 20 × 15, 25 × 25 × 20 and a laptop-like 35 × 25 × 3 cm) on it;
//   - "cluttered-10": ten views 3 cm apart seen from 40° around the
//     table, so that its corner and the floor beyond are in view.
// `views`: at least ten views (the dataset's, one per category, or the
// samples repeated). Deterministic.
std::vector<SceneFrame> SceneFrameSet(const std::vector<PointCloud>& views);

// `frame` with `views` standing on its table (found with PCL's modules, not
// the segmentation under measurement):
// each view, upright in its own frame (z up, as the restaurant set's), is
// turned so that its z follows the table's normal, its lowest point put on
// the table 15 cm apart along a line through the hull's centre, away from
// what already stands there, and drawn into the frame's pixels with a
// z-buffer through the frame's own pinhole (fitted to its organized
// points). Views that fall off the table are left out; the frame is
// returned unchanged when it has no table.
SceneCloud CompositeOnTable(const SceneCloud& frame,
                            const std::vector<const PointCloud*>& views);

}  // namespace objmem::testing

#endif  // OBJMEM_TESTS_BENCHMARKS_SCENE_FRAMES_H_
