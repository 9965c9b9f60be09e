#include "scene/scene_detection.h"

#include <algorithm>
#include <chrono>
#include <map>
#include <optional>
#include <set>
#include <utility>

#include "recognition/cloud_validation.h"

namespace objmem {

namespace {

// One object's points prepared, described and posed; InvalidArgument when
// it cannot be (its points on one line).
absl::StatusOr<DetectedObject> Describe(
    const SceneCloud& scene, std::vector<int> indices,
    const RecognitionOptions& recognition,
    const std::optional<std::array<float, 3>>& table_normal) {
  const GoodOptions good = recognition.shape.kind == ShapeDescriptorKind::kGood
                               ? recognition.shape.good
                               : GoodOptions{};
  absl::StatusOr<PointCloud> prepared =
      PrepareCloud(ObjectPoints(scene, indices));
  if (!prepared.ok()) return prepared.status();
  absl::StatusOr<PrincipalAxes> frame = ObjectFrame(*prepared, table_normal);
  if (!frame.ok()) return frame.status();
  absl::StatusOr<ObjectView> view = DescribePreparedCloud(
      *prepared, recognition, table_normal ? &*frame : nullptr);
  if (!view.ok()) return view.status();
  absl::StatusOr<SceneObjectGeometry> geometry =
      ComputeSceneObjectGeometry(*prepared, *frame, good);
  if (!geometry.ok()) return geometry.status();
  return DetectedObject{std::move(indices), *std::move(prepared),
                        *std::move(view), *geometry};
}

// A cut stands when its parts are known at least this much nearer than
// the whole, on average over their points: more than a memory's distance
// moves between two looks at one object. Cuts the memory did not need (the
// real stereo mug beside a memory of the restaurant set, single objects
// five centimetres apart) lowered the cost by 0.8–1.2 %; in clusters of
// touching objects, 36 of 41 cuts lowered it by more than 10 % and up to
// 78 % (docs/RESULTS.md, "Touching objects").
constexpr double kMinCutGain = 0.1;

// A group of an object's parts, described, and how near the memory knows
// it: its cost is that distance times its points, so that a grouping's
// cost is its points' mean distance times the object's points.
struct Group {
  DetectedObject object;
  double cost = 0;
};

// `indices` described and judged; nullopt when it cannot be described or
// the memory knows nothing.
absl::StatusOr<std::optional<Group>> Judged(
    const SceneCloud& scene, std::vector<int> indices,
    const RecognitionOptions& recognition,
    const std::optional<std::array<float, 3>>& table_normal,
    const NearestDistance& nearest) {
  absl::StatusOr<DetectedObject> object =
      Describe(scene, std::move(indices), recognition, table_normal);
  if (!object.ok()) return std::nullopt;
  absl::StatusOr<std::optional<float>> distance = nearest(*object);
  if (!distance.ok()) return distance.status();
  if (!*distance) return std::nullopt;
  const double cost = **distance * static_cast<double>(object->indices.size());
  return Group{*std::move(object), cost};
}

// The objects an object's parts make, as the memory knows them best:
// starting from the parts, the two touching groups whose union the memory
// knows best against the two apart (the largest fall in cost) are joined,
// again and again while a join lowers the cost; the groups left stand
// alone when they cost at least kMinCutGain less than the whole. nullopt
// keeps the whole (a part that cannot be described, or a memory that knows
// nothing).
absl::StatusOr<std::optional<std::vector<DetectedObject>>> StandingGroups(
    const SceneCloud& scene, const DetectedObject& whole, ObjectParts parts,
    const RecognitionOptions& recognition,
    const std::optional<std::array<float, 3>>& table_normal,
    const NearestDistance& nearest) {
  absl::StatusOr<std::optional<float>> whole_distance = nearest(whole);
  if (!whole_distance.ok()) return whole_distance.status();
  if (!*whole_distance) return std::nullopt;
  const double whole_cost =
      **whole_distance * static_cast<double>(whole.indices.size());
  // Groups by id (a join makes a new id); the touching pairs between live
  // groups, and each pair's union judged once.
  std::map<int, Group> groups;
  for (std::vector<int>& points : parts.points) {
    absl::StatusOr<std::optional<Group>> group =
        Judged(scene, std::move(points), recognition, table_normal, nearest);
    if (!group.ok()) return group.status();
    if (!*group) return std::nullopt;
    groups.emplace(static_cast<int>(groups.size()), **std::move(group));
  }
  std::set<std::pair<int, int>> touching(parts.adjacent.begin(),
                                         parts.adjacent.end());
  std::map<std::pair<int, int>, std::optional<Group>> unions;
  int next_id = static_cast<int>(groups.size());
  while (groups.size() > 1) {
    std::optional<std::pair<int, int>> best;
    double best_fall = 0;
    for (const std::pair<int, int>& pair : touching) {
      auto known = unions.find(pair);
      if (known == unions.end()) {
        std::vector<int> points = groups.at(pair.first).object.indices;
        const std::vector<int>& other = groups.at(pair.second).object.indices;
        points.insert(points.end(), other.begin(), other.end());
        std::sort(points.begin(), points.end());
        absl::StatusOr<std::optional<Group>> joined = Judged(
            scene, std::move(points), recognition, table_normal, nearest);
        if (!joined.ok()) return joined.status();
        known = unions.emplace(pair, *std::move(joined)).first;
      }
      if (!known->second) continue;
      const double fall = groups.at(pair.first).cost +
                          groups.at(pair.second).cost - known->second->cost;
      if (fall > best_fall) {
        best_fall = fall;
        best = pair;
      }
    }
    if (!best) break;
    const int id = next_id++;
    groups.emplace(id, *std::move(unions.at(*best)));
    groups.erase(best->first);
    groups.erase(best->second);
    std::set<std::pair<int, int>> still;
    for (auto [a, b] : touching) {
      if (a == best->first || a == best->second) a = id;
      if (b == best->first || b == best->second) b = id;
      if (a != b) still.insert({std::min(a, b), std::max(a, b)});
    }
    touching = std::move(still);
  }
  double cost = 0;
  for (const auto& [id, group] : groups) cost += group.cost;
  if (groups.size() < 2 || cost >= (1 - kMinCutGain) * whole_cost) {
    return std::nullopt;
  }
  std::vector<DetectedObject> standing;
  for (auto& [id, group] : groups) standing.push_back(std::move(group.object));
  return standing;
}

}  // namespace

absl::StatusOr<DetectedScene> DetectSceneObjects(
    const SceneCloud& scene, const SceneOptions& options,
    const RecognitionOptions& recognition, const NearestDistance& nearest) {
  if (recognition.color.space != ColorSpace::kNone &&
      !scene.points.has_color() && scene.size() > 0) {
    return absl::InvalidArgumentError(
        "cloud.rgb is empty; the memory describes colour, so a scene needs "
        "3 rgb values per point");
  }
  absl::StatusOr<TableTopSegmentation> segmentation =
      SegmentTableTop(scene, options);
  if (!segmentation.ok()) return segmentation.status();
  const auto start = std::chrono::steady_clock::now();
  DetectedScene detected;
  std::optional<std::array<float, 3>> table_normal;
  if (options.table_aligned_frame && segmentation->plane) {
    const auto& c = segmentation->plane->coefficients;
    table_normal = std::array<float, 3>{c[0], c[1], c[2]};
  }
  for (size_t k = 0; k < segmentation->objects.size(); ++k) {
    absl::StatusOr<DetectedObject> object = Describe(
        scene, std::move(segmentation->objects[k]), recognition, table_normal);
    if (!object.ok()) {
      ++detected.objects_not_described;
      continue;
    }
    if (nearest && k < segmentation->parts.size() &&
        !segmentation->parts[k].points.empty()) {
      absl::StatusOr<std::optional<std::vector<DetectedObject>>> parts =
          StandingGroups(scene, *object, std::move(segmentation->parts[k]),
                         recognition, table_normal, nearest);
      if (!parts.ok()) return parts.status();
      if (*parts) {
        ++detected.objects_split;
        for (DetectedObject& part : **parts) {
          detected.objects.push_back(std::move(part));
        }
        continue;
      }
    }
    detected.objects.push_back(*std::move(object));
  }
  segmentation->objects.clear();
  segmentation->parts.clear();
  detected.segmentation = *std::move(segmentation);
  detected.describe_ms = std::chrono::duration<double, std::milli>(
                             std::chrono::steady_clock::now() - start)
                             .count();
  return detected;
}

}  // namespace objmem
