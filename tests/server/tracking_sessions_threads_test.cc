// TrackingSessions without gRPC, so that ThreadSanitizer sees its locking
// (deploy/sanitize.sh tsan): many robots' frames at once, two threads on
// one session's frames, teaching and releasing beside them. The answers
// must be those of one frame at a time per session: ids stable, frames
// counted once each, stamps that lose the race refused, never a torn
// session.
#include <gtest/gtest.h>

#include <atomic>
#include <future>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "evaluation/synthetic_scene.h"
#include "objmem/cloud_proto.h"
#include "server/sighting_recorder.h"
#include "server/tracking_sessions.h"
#include "storage/storage.h"
#include "tests/server/server_test_support.h"

namespace objmem::server {
namespace {

using testing::SampleCloud;

struct World {
  World() {
    for (const char* category : {"cup", "pepsi", "cocacola"}) {
      for (int i = 0; i < 2; ++i) {
        EXPECT_TRUE(memory
                        ->Teach(category,
                                *DescribeObjectView(SampleCloud(category, i),
                                                    memory->options()),
                                Provenance{})
                        .ok());
      }
    }
    const PointCloud cup = SampleCloud("cup", 1), can = SampleCloud("pepsi", 1);
    const absl::StatusOr<SyntheticScene> scene =
        RenderSyntheticScene({&cup, &can}, SyntheticSceneOptions{});
    EXPECT_TRUE(scene.ok());
    frame.mutable_cloud()->CopyFrom(CloudToProto(scene->cloud.points));
    frame.set_width(scene->cloud.width);
    frame.set_height(scene->cloud.height);
    frame.mutable_options()->mutable_up()->set_x(scene->up[0]);
    frame.mutable_options()->mutable_up()->set_y(scene->up[1]);
    frame.mutable_options()->mutable_up()->set_z(scene->up[2]);
  }

  // One frame of `robot`'s `session`, waited for.
  absl::StatusOr<v1::TrackFrameResponse> Track(const std::string& robot,
                                               const std::string& session,
                                               double stamp) {
    v1::TrackFrameRequest request;
    request.set_session(session);
    request.set_stamp(stamp);
    *request.mutable_scene() = frame;
    v1::TrackFrameResponse response;
    std::promise<absl::Status> done;
    sessions.Track(robot, request, 1, nullptr, response,
                   [&](const absl::Status& status) { done.set_value(status); });
    const absl::Status status = done.get_future().get();
    if (!status.ok()) return status;
    return response;
  }

  // Made first: the members after it take its options.
  std::unique_ptr<PerceptualMemory> memory =
      *PerceptualMemory::Create(ServiceDefaultRecognitionOptions());
  RecognitionBatcher batcher{*memory, RecognitionBatcher::Options{}};
  RecognitionCache cache{1000, std::chrono::seconds(60)};
  SceneRecognizer scenes{*memory, batcher, cache, 1'000'000, SceneOptions{}};
  // The sightings, in a real SQLite folder.
  testing::TempDir dir;
  storage::Storage storage = [this] {
    storage::StorageLocation location;
    location.data_dir = dir.path();
    return *storage::OpenStorage(location);
  }();
  SightingRecorder sightings{*storage.sightings, SightingOptions{}};
  // The sessions' clock, which a test moves.
  std::atomic<int64_t> seconds{0};
  TrackingSessions sessions{scenes,
                            sightings,
                            memory->options(),
                            SessionLimits{},
                            TrackerOptions{},
                            {},
                            [this] {
                              return TrackingSessions::Clock::time_point(
                                  std::chrono::seconds(seconds.load()));
                            }};
  v1::RecognizeSceneRequest frame;
};

TEST(TrackingSessionsThreadsTest, ManyRobotsAndOneSessionsFramesAtOnce) {
  World world;
  constexpr int kRobots = 4, kFrames = 6;
  std::vector<std::thread> robots;
  std::atomic<int> failures{0};
  for (int r = 0; r < kRobots; ++r) {
    robots.emplace_back([&, r] {
      std::set<int64_t> ids;
      for (int f = 0; f < kFrames; ++f) {
        absl::StatusOr<v1::TrackFrameResponse> answer =
            world.Track(absl::StrCat("robot-", r), "table", f);
        if (!answer.ok() || answer->objects_size() != 2 ||
            answer->frame() != static_cast<uint64_t>(f)) {
          ++failures;
          continue;
        }
        for (const v1::TrackedObject& object : answer->objects()) {
          ids.insert(object.track_id());
        }
      }
      if (ids.size() != 2) ++failures;  // each robot's two objects, kept
    });
  }
  // Two threads on one shared session: each frame is tracked once, the
  // later stamp never before the earlier one, so of each pair one is
  // refused or both pass in order.
  std::atomic<int> tracked{0}, refused{0};
  std::vector<std::thread> racers;
  for (int t = 0; t < 2; ++t) {
    racers.emplace_back([&, t] {
      for (int f = 0; f < kFrames; ++f) {
        absl::StatusOr<v1::TrackFrameResponse> answer =
            world.Track("shared", "race", 2.0 * f + t);
        if (answer.ok()) {
          ++tracked;
        } else if (answer.status().code() ==
                   absl::StatusCode::kInvalidArgument) {
          ++refused;
        } else {
          ++failures;
        }
        // And teaching beside the frames.
        (void)world.sessions.ViewsToTeach("shared", "race", 1, 2);
        (void)world.sessions.Taught("shared", "race", 1, "cup");
      }
    });
  }
  for (std::thread& robot : robots) robot.join();
  for (std::thread& racer : racers) racer.join();
  EXPECT_EQ(failures.load(), 0);
  EXPECT_EQ(tracked + refused, 2 * kFrames);
  EXPECT_GE(tracked.load(), 1);
  // The shared session counted each tracked frame once.
  absl::StatusOr<v1::TrackFrameResponse> last =
      world.Track("shared", "race", 100);
  ASSERT_TRUE(last.ok()) << last.status();
  EXPECT_EQ(last->frame(), static_cast<uint64_t>(tracked.load()));
  EXPECT_EQ(world.sessions.size(), static_cast<size_t>(kRobots + 1));
  // Each robot's two confirmed tracks left one sighting each.
  for (int r = 0; r < kRobots; ++r) {
    storage::SightingQuery query;
    query.robot_id = absl::StrCat("robot-", r);
    absl::StatusOr<std::vector<storage::Sighting>> seen =
        world.sightings.Find(query);
    ASSERT_TRUE(seen.ok()) << seen.status();
    EXPECT_EQ(seen->size(), 2u) << query.robot_id;
  }
}

// A track leaves its sighting once confirmed with a label, one per track
// however many frames see it, at its last position; a session reopened
// under its name is another session, whose tracks leave their own.
TEST(TrackingSessionsThreadsTest, ConfirmedTracksLeaveOneSightingEach) {
  World world;
  auto seen = [&world] {
    storage::SightingQuery query;
    query.robot_id = "r";
    absl::StatusOr<std::vector<storage::Sighting>> found =
        world.sightings.Find(query);
    EXPECT_TRUE(found.ok()) << found.status();
    return found.ok() ? *found : std::vector<storage::Sighting>{};
  };
  absl::StatusOr<v1::TrackFrameResponse> answer = world.Track("r", "desk", 0);
  ASSERT_TRUE(answer.ok()) << answer.status();
  EXPECT_TRUE(seen().empty());  // tentative tracks are not sightings
  for (int f = 1; f < 5; ++f) {
    answer = world.Track("r", "desk", f);
    ASSERT_TRUE(answer.ok()) << answer.status();
  }
  std::vector<storage::Sighting> first = seen();
  ASSERT_EQ(first.size(), 2u);
  for (const storage::Sighting& sighting : first) {
    SCOPED_TRACE(sighting.track_id);
    const v1::TrackedObject* track = nullptr;
    for (const v1::TrackedObject& object : answer->objects()) {
      if (object.track_id() == sighting.track_id) track = &object;
    }
    ASSERT_NE(track, nullptr);
    EXPECT_EQ(sighting.label, track->fused_label());
    EXPECT_FALSE(sighting.label.empty());
    EXPECT_EQ(sighting.confidence, track->confidence());
    EXPECT_FLOAT_EQ(sighting.position[0], track->centroid().x());
    EXPECT_FLOAT_EQ(sighting.position[2], track->centroid().z());
    EXPECT_EQ(sighting.first_stamp, 0);
    EXPECT_EQ(sighting.last_stamp, 4);
    EXPECT_EQ(sighting.session, "desk");
    // First seen as long before the first write as the stamps spanned then
    // (the track confirmed at stamp 2, or later when the recorder's thread
    // wrote nothing before), and kept by later writes: from 2 s before last
    // seen to the whole span plus the time the frames took.
    const int64_t seen_for =
        sighting.last_seen_unix_micros - sighting.first_seen_unix_micros;
    EXPECT_GE(seen_for, 2'000'000);
    EXPECT_LE(seen_for, 4'000'000 + 60'000'000);
  }
  world.seconds = 61;  // the session expires; its name opens another
  for (int f = 0; f < 4; ++f) {
    answer = world.Track("r", "desk", 10 + f);
    ASSERT_TRUE(answer.ok()) << answer.status();
    EXPECT_EQ(answer->session_opened(), f == 0);
  }
  EXPECT_EQ(seen().size(), 4u);
}

// A session keeps its frames' points only while someone watches: from a
// Get with include_cloud for kWatchedFor, each later frame's; after that
// none, until the next such Get. Watching keeps the points, not the
// session: unwatched or watched, it expires when no frame comes.
TEST(TrackingSessionsThreadsTest, PointsAreKeptOnlyWhileWatched) {
  World world;
  ASSERT_TRUE(world.Track("r", "desk", 0).ok());
  const auto points = [&](uint64_t after) -> int {
    absl::StatusOr<v1::GetSessionResponse> got =
        world.sessions.Get("r", "desk", true, after);
    EXPECT_TRUE(got.ok()) << got.status();
    return got.ok() ? got->cloud().xyz_size() / 3 : -1;
  };
  EXPECT_EQ(points(0), 0);  // frame 0 is not newer than 0
  ASSERT_TRUE(world.Track("r", "desk", 1).ok());
  EXPECT_GT(points(0), 1000);  // frame 1, after the watch began
  world.seconds = 9;           // within kWatchedFor of that Get
  ASSERT_TRUE(world.Track("r", "desk", 2).ok());
  // Only a Get without the cloud now: the watch lapses.
  EXPECT_TRUE(world.sessions.Get("r", "desk", false, 1).ok());
  world.seconds = 9 + 11;
  ASSERT_TRUE(world.Track("r", "desk", 3).ok());
  absl::StatusOr<v1::GetSessionResponse> lapsed =
      world.sessions.Get("r", "desk", false, 2);
  ASSERT_TRUE(lapsed.ok());
  EXPECT_EQ(lapsed->latest().frame(), 3u);
  EXPECT_EQ(points(2), 0);  // frame 3 came after the watch lapsed
  ASSERT_TRUE(world.Track("r", "desk", 4).ok());
  EXPECT_GT(points(3), 1000);  // that Get watched again
  world.seconds = 20 + 61;     // no frame for over a minute
  EXPECT_EQ(world.sessions.Get("r", "desk", true, std::nullopt).status().code(),
            absl::StatusCode::kNotFound);
  EXPECT_TRUE(world.sessions.List("").empty());
}

// A TrackFrame session no frame reached for --session-idle-seconds ends:
// its tracks cannot be taught, and the next frame opens it afresh.
TEST(TrackingSessionsThreadsTest, AnIdleSessionExpires) {
  World world;
  absl::StatusOr<v1::TrackFrameResponse> first = world.Track("r", "desk", 0);
  ASSERT_TRUE(first.ok()) << first.status();
  ASSERT_GE(first->objects_size(), 1);
  const int64_t track = first->objects(0).track_id();
  world.seconds = 59;  // within the 60 s: still open
  absl::StatusOr<v1::TrackFrameResponse> kept = world.Track("r", "desk", 1);
  ASSERT_TRUE(kept.ok());
  EXPECT_FALSE(kept->session_opened());
  EXPECT_TRUE(world.sessions.ViewsToTeach("r", "desk", track, 1).ok());
  world.seconds = 59 + 61;
  const absl::StatusOr<std::vector<ViewToTeach>> gone =
      world.sessions.ViewsToTeach("r", "desk", track, 1);
  EXPECT_EQ(gone.status().code(), absl::StatusCode::kNotFound);
  EXPECT_NE(gone.status().message().find("session desk is not open"),
            std::string::npos)
      << gone.status();
  absl::StatusOr<v1::TrackFrameResponse> again = world.Track("r", "desk", 2);
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE(again->session_opened());
  EXPECT_EQ(again->frame(), 0u);
}

}  // namespace
}  // namespace objmem::server
