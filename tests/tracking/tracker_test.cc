// The tracking room on hand-made frames, where every answer is known: the
// assignment's optimum, the pose's arithmetic, the options' limits, the
// fusion's evidence and hysteresis, and the tracker's promises (ids stable
// and never reused, lost tracks kept for as long as told, re-identification
// by views, the camera's motion taken out, refusals that change nothing).
#include "tracking/tracker.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "tracking/camera_pose.h"
#include "tracking/label_fusion.h"
#include "tracking/linear_assignment.h"
#include "tracking/tracker_options.h"

namespace objmem {
namespace {

// Whether `text` holds `part`, saying both when not.
::testing::AssertionResult Mentions(const std::string& text,
                                    const std::string& part) {
  if (text.find(part) != std::string::npos) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure()
         << "\"" << text << "\" lacks \"" << part << "\"";
}

constexpr double kX = kForbidden;

TEST(AssignLeastCostTest, FindsTheLeastTotalWhereGreedyWouldNot) {
  // Greedy takes (0, 0) at 1 and then pays 10 for (1, 1); the optimum
  // pays 2 + 2.
  EXPECT_EQ(AssignLeastCost({{1, 2}, {2, 10}}), (std::vector<int>{1, 0}));
  // The textbook 3 × 3: 4 + 1 + 2... checked against every permutation.
  const std::vector<std::vector<double>> cost = {
      {4, 1, 3}, {2, 0, 5}, {3, 2, 2}};
  const std::vector<int> assigned = AssignLeastCost(cost);
  double total = 0;
  for (int r = 0; r < 3; ++r) total += cost[r][assigned[r]];
  std::vector<int> permutation = {0, 1, 2};
  double least = 1e9;
  do {
    double sum = 0;
    for (int r = 0; r < 3; ++r) sum += cost[r][permutation[r]];
    least = std::min(least, sum);
  } while (std::next_permutation(permutation.begin(), permutation.end()));
  EXPECT_EQ(total, least);
}

TEST(AssignLeastCostTest, PairsAsManyAsTheAllowedPairsPermit) {
  // Row 0 could take column 0 cheaply, but then row 1 (which may only take
  // column 0) is left: two pairs beat one cheap pair.
  EXPECT_EQ(AssignLeastCost({{0.1, 5}, {1, kX}}), (std::vector<int>{1, 0}));
  // A row with no allowed pair stays unassigned.
  EXPECT_EQ(AssignLeastCost({{kX, kX}, {1, 2}}), (std::vector<int>{-1, 0}));
  // More rows than columns, and the reverse.
  EXPECT_EQ(AssignLeastCost({{3}, {1}, {2}}), (std::vector<int>{-1, 0, -1}));
  EXPECT_EQ(AssignLeastCost({{3, 1, 2}}), (std::vector<int>{1}));
  EXPECT_EQ(AssignLeastCost({}), std::vector<int>{});
  EXPECT_EQ(AssignLeastCost({{}, {}}), (std::vector<int>{-1, -1}));
  // Negative costs are costs too; NaN is forbidden.
  EXPECT_EQ(AssignLeastCost({{-5, 0}, {0, -5}}), (std::vector<int>{0, 1}));
  EXPECT_EQ(AssignLeastCost({{NAN, 1}, {1, NAN}}), (std::vector<int>{1, 0}));
  EXPECT_EQ(AssignLeastCost({{-100, kX}, {kX, kX}}), (std::vector<int>{0, -1}));
}

TEST(CameraPoseTest, RefusesWhatIsNotARigidMotionNamingTheField) {
  CameraPose pose;
  EXPECT_TRUE(ValidateCameraPose(pose, "camera_pose").ok());
  pose.orientation = {0, 0, 0, 2};
  absl::Status status = ValidateCameraPose(pose, "camera_pose");
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(Mentions(std::string(status.message()),
                       "camera_pose.orientation has norm 2"));
  pose.orientation = {0, 0, 0, NAN};
  EXPECT_TRUE(Mentions(std::string(ValidateCameraPose(pose, "p").message()),
                       "p.orientation is not finite"));
  pose.orientation = {0, 0, 0, 1};
  pose.position = {0, INFINITY, 0};
  EXPECT_TRUE(Mentions(std::string(ValidateCameraPose(pose, "p").message()),
                       "p.position is not finite"));
}

TEST(CameraPoseTest, MovesPointsAndBoxesIntoTheFixedFrame) {
  // A quarter turn about z, then 1 m along x: (1, 0, 0) goes to (1, 1, 0).
  const double h = std::sqrt(0.5);
  const CameraPose pose{{1, 0, 0}, {0, 0, h, h}};
  const std::array<float, 3> moved =
      ToFixedFrame(pose, std::array<float, 3>{1, 0, 0});
  EXPECT_NEAR(moved[0], 1, 1e-6);
  EXPECT_NEAR(moved[1], 1, 1e-6);
  EXPECT_NEAR(moved[2], 0, 1e-6);
  SceneObjectGeometry box{};
  box.centroid = {1, 0, 0};
  box.min = {0.9f, -0.2f, 0};
  box.max = {1.1f, 0.2f, 0.3f};
  box.box_center = {1, 0, 0.15f};
  box.box_orientation = {0, 0, 0, 1};
  box.box_extents = {0.2f, 0.4f, 0.3f};
  const SceneObjectGeometry fixed = ToFixedFrame(pose, box);
  EXPECT_NEAR(fixed.min[0], 0.8, 1e-6);  // y's ±0.2 became x's
  EXPECT_NEAR(fixed.max[0], 1.2, 1e-6);
  EXPECT_NEAR(fixed.min[1], 0.9, 1e-6);
  EXPECT_NEAR(fixed.max[1], 1.1, 1e-6);
  EXPECT_NEAR(fixed.box_orientation[2], h, 1e-6);
  EXPECT_NEAR(fixed.box_orientation[3], h, 1e-6);
  EXPECT_EQ(fixed.box_extents, box.box_extents);
}

TEST(TrackerOptionsTest, EveryFieldIsRefusedOutsideItsLimitsByName) {
  EXPECT_TRUE(ValidateTrackerOptions({}).ok());
  for (const TrackerOptionField& field : TrackerOptionFields()) {
    TrackerOptions options;
    if (field.real != nullptr) {
      options.*field.real = field.low_open ? field.low : field.low - 1;
    } else {
      options.*field.count = static_cast<int>(field.low) - 1;
    }
    const absl::Status status = ValidateTrackerOptions(options);
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << field.name;
    EXPECT_TRUE(Mentions(std::string(status.message()),
                         std::string(field.name) + " is"));
    if (field.real != nullptr) {
      options = {};
      options.*field.real = NAN;
      EXPECT_FALSE(ValidateTrackerOptions(options).ok()) << field.name;
    }
  }
  TrackerOptions options;
  options.confirm_frames = 101;
  const absl::Status status = ValidateTrackerOptions(
      options,
      [](std::string_view name) { return "--track-" + std::string(name); });
  EXPECT_EQ(status.message(),
            "--track-confirm_frames is 101; it must be in [1, 100] (frames)");
}

RecognitionResult Answer(std::vector<Neighbour> neighbours) {
  RecognitionResult result;
  result.known = !neighbours.empty();
  if (result.known) {
    result.label = neighbours.front().label;
    result.distance = neighbours.front().distance;
  }
  result.neighbours = std::move(neighbours);
  return result;
}

TEST(LabelFusionTest, AViewsEvidenceSpreadsByItsNeighboursDistances) {
  // One neighbour: all of it.
  std::vector<CategoryEvidence> one =
      ViewEvidence(Answer({{1, "cup", 2}}), 0.1);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].label, "cup");
  EXPECT_DOUBLE_EQ(one[0].evidence, 1);
  // Two categories, the second 10 % farther at temperature 0.1: e^-1.
  const std::vector<CategoryEvidence> two = ViewEvidence(
      Answer({{1, "cup", 2}, {2, "cup", 2.1f}, {3, "mug", 2.2f}}), 0.1);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0].label, "cup");
  EXPECT_NEAR(two[1].evidence / two[0].evidence, std::exp(-1.0), 1e-5);
  EXPECT_NEAR(two[0].evidence + two[1].evidence, 1, 1e-12);
  // An unknown answer speaks for nothing, nor does a distance that
  // measures nothing.
  EXPECT_TRUE(ViewEvidence(Answer({}), 0.1).empty());
  EXPECT_TRUE(
      ViewEvidence(Answer({{1, "cup", NAN}, {2, "mug", -1}}), 0.1).empty());
  const std::vector<CategoryEvidence> kept =
      ViewEvidence(Answer({{1, "cup", INFINITY}, {2, "mug", 1}}), 0.1);
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0].label, "mug");
  RecognitionResult beyond = Answer({{1, "cup", 9}});
  beyond.known = false;
  EXPECT_TRUE(ViewEvidence(beyond, 0.1).empty());
}

TEST(LabelFusionTest, OneBadFrameDoesNotFlipTheFusedLabel) {
  LabelFusion fusion(/*window=*/10, /*hysteresis=*/0.1);
  for (int i = 0; i < 6; ++i) fusion.Add({{"cup", 1}});
  EXPECT_EQ(fusion.label(), "cup");
  EXPECT_DOUBLE_EQ(fusion.confidence(), 1);
  fusion.Add({{"mug", 1}});
  EXPECT_EQ(fusion.label(), "cup");
  EXPECT_NEAR(fusion.confidence(), 6.0 / 7, 1e-12);
  ASSERT_EQ(fusion.votes().size(), 2u);
  EXPECT_EQ(fusion.votes()[1].label, "mug");
  // Sustained evidence moves it, once the lead passes the hysteresis: with
  // the window full of 5 cups and 5 mugs it holds, with 4 against 6 it
  // moves.
  for (int i = 0; i < 3; ++i) fusion.Add({{"mug", 1}});  // 6 cup, 4 mug
  EXPECT_EQ(fusion.label(), "cup");
  fusion.Add({{"mug", 1}});  // 5 against 5 (the oldest cup left)
  EXPECT_EQ(fusion.label(), "cup");
  fusion.Add({{"mug", 1}});  // 4 against 6
  EXPECT_EQ(fusion.label(), "mug");
  EXPECT_NEAR(fusion.confidence(), 0.6, 1e-12);
  // A view that speaks for nothing lowers the confidence, not the label.
  fusion.Add({});
  EXPECT_EQ(fusion.label(), "mug");
  EXPECT_NEAR(fusion.confidence(), 0.6, 1e-12);  // 6 of 10 still
  // Taught: the next answer says it, without waiting.
  fusion.Teach("bowl");
  EXPECT_EQ(fusion.label(), "bowl");
  // Every view of the track is of what it was taught, the one that spoke
  // for nothing too.
  EXPECT_DOUBLE_EQ(fusion.confidence(), 1);
}

// A view of `label` whose shape is `value` everywhere (the distance between
// two is 4·|a − b| under Manhattan over 4 bins).
TrackedView View(std::array<float, 3> centroid, float value,
                 const std::string& label, std::string ref = "") {
  TrackedView view;
  view.geometry.centroid = centroid;
  for (int axis = 0; axis < 3; ++axis) {
    view.geometry.min[axis] = centroid[axis] - 0.01f;
    view.geometry.max[axis] = centroid[axis] + 0.01f;
  }
  view.geometry.box_center = centroid;
  view.geometry.box_orientation = {0, 0, 0, 1};
  view.geometry.box_extents = {0.02f, 0.02f, 0.02f};
  view.view.shape.assign(4, value);
  view.recognition = Answer({{1, label, 0.5f}});
  view.view_ref = std::move(ref);
  return view;
}

std::vector<TrackId> Ids(const TrackedFrame& frame) {
  std::vector<TrackId> ids;
  for (const TrackSummary& object : frame.objects)
    ids.push_back(object.track_id);
  return ids;
}

TEST(TrackerTest, StillObjectsKeepTheirIdsAndAreConfirmedAfterThreeFrames) {
  Tracker tracker({}, {});
  for (int frame = 0; frame < 5; ++frame) {
    // Listed in another order each frame, with a millimetre of noise.
    std::vector<TrackedView> views = {
        View({0.3f + 0.001f * frame, 0, 1}, 0.10f, "cup"),
        View({0, 0, 1}, 0.50f, "bowl"), View({-0.3f, 0, 1}, 0.90f, "plate")};
    if (frame % 2 == 1) std::swap(views[0], views[2]);
    absl::StatusOr<TrackedFrame> tracked =
        tracker.Update(frame / 15.0, std::nullopt, std::move(views));
    ASSERT_TRUE(tracked.ok()) << tracked.status();
    std::vector<TrackId> expected = {1, 2, 3};
    if (frame % 2 == 1) std::swap(expected[0], expected[2]);
    EXPECT_EQ(Ids(*tracked), expected) << "frame " << frame;
    for (const TrackSummary& object : tracked->objects) {
      EXPECT_EQ(object.frames_seen, frame + 1);
      EXPECT_EQ(object.state,
                frame >= 2 ? TrackState::kConfirmed : TrackState::kTentative);
      EXPECT_DOUBLE_EQ(object.first_stamp, 0);
      EXPECT_DOUBLE_EQ(object.last_stamp, frame / 15.0);
      EXPECT_DOUBLE_EQ(object.confidence, 1);
    }
    EXPECT_EQ(tracked->objects[1].fused_label, "bowl");
    EXPECT_TRUE(tracked->ended.empty());
  }
}

TEST(TrackerTest, ALostTrackIsKeptForAsLongAsToldAndIdsAreNeverReused) {
  TrackerOptions options;
  options.max_lost_frames = 3;
  Tracker tracker(options, {});
  double stamp = 0;
  auto both = [&] {
    return std::vector<TrackedView>{View({0, 0, 1}, 0.1f, "cup"),
                                    View({0.3f, 0, 1}, 0.5f, "bowl")};
  };
  for (int i = 0; i < 3; ++i)
    ASSERT_TRUE(tracker.Update(stamp++, {}, both()).ok());
  // The bowl is hidden for two frames: lost, then found again where it was.
  for (int i = 0; i < 2; ++i) {
    absl::StatusOr<TrackedFrame> hidden =
        tracker.Update(stamp++, {}, {View({0, 0, 1}, 0.1f, "cup")});
    ASSERT_TRUE(hidden.ok());
    EXPECT_EQ(Ids(*hidden), std::vector<TrackId>{1});
    EXPECT_TRUE(hidden->ended.empty());
  }
  absl::StatusOr<TrackedFrame> back = tracker.Update(stamp++, {}, both());
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(Ids(*back), (std::vector<TrackId>{1, 2}));
  EXPECT_EQ(back->objects[1].state, TrackState::kConfirmed);
  EXPECT_EQ(back->objects[1].frames_seen, 4);
  // Hidden for three frames: it ends in the third.
  for (int i = 0; i < 3; ++i) {
    absl::StatusOr<TrackedFrame> hidden =
        tracker.Update(stamp++, {}, {View({0, 0, 1}, 0.1f, "cup")});
    ASSERT_TRUE(hidden.ok());
    EXPECT_EQ(hidden->ended,
              i == 2 ? std::vector<TrackId>{2} : std::vector<TrackId>{});
  }
  EXPECT_EQ(tracker.track_count(), 1u);
  // Back after its end: a new track, with a new id.
  absl::StatusOr<TrackedFrame> again = tracker.Update(stamp++, {}, both());
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(Ids(*again), (std::vector<TrackId>{1, 3}));
  EXPECT_EQ(again->objects[1].state, TrackState::kTentative);
  // A tentative track not seen ends at once.
  absl::StatusOr<TrackedFrame> gone =
      tracker.Update(stamp++, {}, {View({0, 0, 1}, 0.1f, "cup")});
  ASSERT_TRUE(gone.ok());
  EXPECT_EQ(gone->ended, std::vector<TrackId>{3});
}

TEST(TrackerTest, ALostTrackEndsAfterItsSecondsToo) {
  TrackerOptions options;
  options.confirm_frames = 1;
  options.max_lost_seconds = 1;
  Tracker tracker(options, {});
  ASSERT_TRUE(tracker.Update(0, {}, {View({0, 0, 1}, 0.1f, "cup")}).ok());
  absl::StatusOr<TrackedFrame> soon = tracker.Update(0.5, {}, {});
  ASSERT_TRUE(soon.ok());
  EXPECT_TRUE(soon->ended.empty());
  absl::StatusOr<TrackedFrame> late = tracker.Update(1.5, {}, {});
  ASSERT_TRUE(late.ok());
  EXPECT_EQ(late->ended, std::vector<TrackId>{1});
}

TEST(TrackerTest, AnObjectPutDownElsewhereIsReidentifiedByItsViews) {
  Tracker tracker({}, {});
  double stamp = 0;
  // The cup's views differ a little from frame to frame (4 × 0.01 apart,
  // against 0.5 to the memory's nearest instance); the bowl's are far.
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(tracker
                    .Update(stamp++, {},
                            {View({0, 0, 1}, 0.10f + 0.01f * (i % 2), "cup"),
                             View({0.3f, 0, 1}, 0.6f, "bowl")})
                    .ok());
  }
  // Picked up (gone for a frame), put down 40 cm away and seen from another
  // side: its nearest kept view is 4 × 0.18 away, farther than the memory's
  // nearest (0.5) and within twice it (reidentify_factor).
  ASSERT_TRUE(
      tracker.Update(stamp++, {}, {View({0.3f, 0, 1}, 0.6f, "bowl")}).ok());
  absl::StatusOr<TrackedFrame> moved = tracker.Update(
      stamp++, {},
      {View({-0.4f, 0, 1}, 0.29f, "cup"), View({0.3f, 0, 1}, 0.6f, "bowl")});
  ASSERT_TRUE(moved.ok());
  EXPECT_EQ(Ids(*moved), (std::vector<TrackId>{1, 2}));
  EXPECT_TRUE(moved->objects[0].reidentified);
  EXPECT_FALSE(moved->objects[1].reidentified);
  EXPECT_NEAR(moved->objects[0].geometry.centroid[0], -0.4, 1e-6);
  // A cup that does not look like this one (or says another label) is a
  // new track, even where the old one was.
  absl::StatusOr<TrackedFrame> other = tracker.Update(
      stamp++, {},
      {View({-0.4f, 0, 1}, 0.29f, "cup"), View({0.3f, 0, 1}, 0.6f, "bowl"),
       View({0.8f, 0, 1}, 0.3f, "cup")});
  ASSERT_TRUE(other.ok());
  EXPECT_EQ(Ids(*other), (std::vector<TrackId>{1, 2, 3}));
  // With re-identification off, or a reach of the memory's nearest alone,
  // the moved cup starts afresh.
  for (double factor : {0.0, 1.0}) {
    TrackerOptions options;
    options.reidentify_factor = factor;
    Tracker plain(options, {});
    for (int i = 0; i < 5; ++i) {
      ASSERT_TRUE(
          plain.Update(i, {}, {View({0, 0, 1}, 0.10f + 0.01f * (i % 2), "cup")})
              .ok());
    }
    absl::StatusOr<TrackedFrame> fresh =
        plain.Update(5, {}, {View({-0.4f, 0, 1}, 0.29f, "cup")});
    ASSERT_TRUE(fresh.ok());
    EXPECT_EQ(Ids(*fresh), std::vector<TrackId>{2}) << "factor " << factor;
  }
}

TEST(TrackerTest, NeighboursInsideOneGateAreToldApartByTheirViews) {
  TrackerOptions options;
  options.max_centroid_distance = 0.2;  // both objects in each other's gate
  Tracker tracker(options, {});
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(tracker
                    .Update(i, {},
                            {View({0, 0, 1}, 0.10f + 0.01f * (i % 2), "cup"),
                             View({0.1f, 0, 1}, 0.5f + 0.01f * (i % 2), "mug")})
                    .ok());
  }
  // Both shift 5 cm toward each other's place: by position alone the
  // pairing is a tie; the views decide it.
  absl::StatusOr<TrackedFrame> shifted =
      tracker.Update(4, {},
                     {View({0.05f, 0, 1}, 0.505f, "mug"),
                      View({0.05f, 0, 1.001f}, 0.105f, "cup")});
  ASSERT_TRUE(shifted.ok());
  EXPECT_EQ(Ids(*shifted), (std::vector<TrackId>{2, 1}));
}

TEST(TrackerTest, APartlyHiddenObjectKeepsItsTrack) {
  // A 20 cm box; then only its right 6 cm are in view (a hand hides the
  // rest), its centroid 7 cm away, past the 5 cm gate; then whole again.
  const auto box = [](float low, float high) {
    TrackedView view = View({(low + high) / 2, 0, 1}, 0.1f, "box");
    view.geometry.min = {low, -0.05f, 0.95f};
    view.geometry.max = {high, 0.05f, 1.05f};
    return view;
  };
  Tracker tracker({}, {});
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(tracker.Update(i, {}, {box(-0.1f, 0.1f)}).ok());
  }
  absl::StatusOr<TrackedFrame> part = tracker.Update(3, {}, {box(0.04f, 0.1f)});
  ASSERT_TRUE(part.ok());
  EXPECT_EQ(Ids(*part), std::vector<TrackId>{1});
  // Hidden, then the hand moves on and uncovers the left 6 cm first: 14 cm
  // from the part seen last, and outside its box grown by the gate, but in
  // the whole box the track still keeps.
  ASSERT_TRUE(tracker.Update(3.5, {}, {}).ok());
  absl::StatusOr<TrackedFrame> other_part =
      tracker.Update(3.7, {}, {box(-0.1f, -0.04f)});
  ASSERT_TRUE(other_part.ok());
  EXPECT_EQ(Ids(*other_part), std::vector<TrackId>{1});
  EXPECT_FALSE(other_part->objects[0].reidentified);
  absl::StatusOr<TrackedFrame> whole =
      tracker.Update(4, {}, {box(-0.1f, 0.1f)});
  ASSERT_TRUE(whole.ok());
  EXPECT_EQ(Ids(*whole), std::vector<TrackId>{1});
  // A small object elsewhere on the table is not a part of it.
  absl::StatusOr<TrackedFrame> other =
      tracker.Update(5, {}, {box(-0.1f, 0.1f), box(0.3f, 0.36f)});
  ASSERT_TRUE(other.ok());
  EXPECT_EQ(Ids(*other), (std::vector<TrackId>{1, 2}));
}

TEST(TrackerTest, TheCamerasMotionIsTakenOut) {
  Tracker tracker({}, {});
  const double h = std::sqrt(0.5);
  // The cup stands at (1, 0, 0) in the map. The camera first sits at the
  // origin looking along x; then it moved 0.5 m along x and turned a
  // quarter about z, so the cup is at (0, -0.5, 0) in the camera's frame.
  ASSERT_TRUE(
      tracker.Update(0, CameraPose{}, {View({1, 0, 0}, 0.1f, "cup")}).ok());
  absl::StatusOr<TrackedFrame> moved =
      tracker.Update(1, CameraPose{{0.5, 0, 0}, {0, 0, h, h}},
                     {View({0, -0.5f, 0}, 0.1f, "cup")});
  ASSERT_TRUE(moved.ok());
  EXPECT_EQ(Ids(*moved), std::vector<TrackId>{1});
  EXPECT_NEAR(moved->objects[0].geometry.centroid[0], 1, 1e-6);
  EXPECT_NEAR(moved->objects[0].geometry.centroid[1], 0, 1e-6);
  // Without the pose the same view is 1.1 m away: another object.
  Tracker fixed({}, {});
  ASSERT_TRUE(
      fixed.Update(0, std::nullopt, {View({1, 0, 0}, 0.1f, "cup")}).ok());
  absl::StatusOr<TrackedFrame> unposed =
      fixed.Update(1, std::nullopt, {View({0, -0.5f, 0}, 0.3f, "cup")});
  ASSERT_TRUE(unposed.ok());
  EXPECT_EQ(Ids(*unposed), std::vector<TrackId>{2});
}

TEST(TrackerTest, RefusesBadFramesAndStaysAsItWas) {
  Tracker tracker({}, {});
  ASSERT_TRUE(tracker.Update(1, {}, {View({0, 0, 1}, 0.1f, "cup")}).ok());
  absl::StatusOr<TrackedFrame> back =
      tracker.Update(0.5, {}, {View({0, 0, 1}, 0.1f, "cup")});
  EXPECT_EQ(back.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(Mentions(std::string(back.status().message()),
                       "stamp is 0.5; it must not go back"));
  EXPECT_TRUE(
      Mentions(std::string(tracker.Update(NAN, {}, {}).status().message()),
               "stamp is nan"));
  CameraPose skewed;
  skewed.orientation = {0.5, 0, 0, 1};
  EXPECT_TRUE(
      Mentions(std::string(tracker.Update(2, skewed, {}).status().message()),
               "camera_pose.orientation"));
  // Nothing changed: the next good frame continues the track.
  absl::StatusOr<TrackedFrame> next =
      tracker.Update(1, {}, {View({0, 0, 1}, 0.1f, "cup")});
  ASSERT_TRUE(next.ok());
  EXPECT_EQ(Ids(*next), std::vector<TrackId>{1});
  EXPECT_EQ(next->objects[0].frames_seen, 2);
}

TEST(TrackerTest, TheLongestLostTrackMakesRoomForANewOne) {
  TrackerOptions options;
  options.max_tracks = 256;
  options.confirm_frames = 1;
  Tracker tracker(options, {});
  std::vector<TrackedView> row;
  for (int i = 0; i < 256; ++i) {
    row.push_back(View({0.2f * i, 0, 1}, 0.001f * i, "cup"));
  }
  ASSERT_TRUE(tracker.Update(0, {}, row).ok());
  ASSERT_TRUE(tracker.Update(1, {}, {}).ok());  // all lost
  absl::StatusOr<TrackedFrame> one =
      tracker.Update(2, {}, {View({-1, 0, 1}, 7, "plate")});
  ASSERT_TRUE(one.ok());
  EXPECT_EQ(one->ended, std::vector<TrackId>{1});
  EXPECT_EQ(Ids(*one), std::vector<TrackId>{257});
  EXPECT_EQ(tracker.track_count(), 256u);
  row.push_back(View({-2, 0, 1}, 8, "plate"));
  EXPECT_TRUE(
      Mentions(std::string(tracker.Update(3, {}, row).status().message()),
               "a frame has 257 objects; max_tracks is 256"));
}

TEST(TrackerTest, TeachingATrackChoosesViewsUnlikeOneAnother) {
  TrackerOptions options;
  options.views_per_track = 4;
  Tracker tracker(options, {});
  // Views 0.1, 0.1, 0.1, 0.5, 0.1, 0.9, 0.1: the kept four spread out.
  const float values[] = {0.1f, 0.1f, 0.1f, 0.5f, 0.1f, 0.9f, 0.1f};
  for (int i = 0; i < 7; ++i) {
    ASSERT_TRUE(
        tracker
            .Update(i, {},
                    {View({0, 0, 1}, values[i], "cup", absl::StrCat("v", i))})
            .ok());
  }
  absl::StatusOr<std::vector<ViewToTeach>> chosen = tracker.ViewsToTeach(1, 3);
  ASSERT_TRUE(chosen.ok()) << chosen.status();
  // The latest first (0.1), then the farthest from it (0.9), then 0.5, each
  // with its frame's stamp.
  std::vector<std::string> refs;
  std::vector<double> stamps;
  for (const ViewToTeach& view : *chosen) {
    refs.push_back(view.view_ref);
    stamps.push_back(view.stamp);
  }
  EXPECT_EQ(refs, (std::vector<std::string>{"v6", "v5", "v3"}));
  EXPECT_EQ(stamps, (std::vector<double>{6, 5, 3}));
  absl::StatusOr<std::vector<ViewToTeach>> all = tracker.ViewsToTeach(1, 64);
  ASSERT_TRUE(all.ok());
  EXPECT_LE(all->size(), 5u);  // the kept four and the latest
  EXPECT_EQ(tracker.ViewsToTeach(9, 1).status().code(),
            absl::StatusCode::kNotFound);
  EXPECT_TRUE(Mentions(
      std::string(tracker.ViewsToTeach(9, 1).status().message()), "track 9"));
  EXPECT_EQ(tracker.ViewsToTeach(1, 0).status().code(),
            absl::StatusCode::kInvalidArgument);
  // Taught "mug": the next frame says mug, though its view still says cup.
  ASSERT_TRUE(tracker.Taught(1, "mug").ok());
  absl::StatusOr<TrackedFrame> next =
      tracker.Update(7, {}, {View({0, 0, 1}, 0.1f, "cup", "v7")});
  ASSERT_TRUE(next.ok());
  EXPECT_EQ(next->objects[0].fused_label, "mug");
  EXPECT_EQ(tracker.Taught(9, "mug").code(), absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace objmem
