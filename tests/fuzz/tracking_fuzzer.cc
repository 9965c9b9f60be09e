// libFuzzer target for the tracking path. Any status is fine; a crash,
// hang, leak or sanitizer report is not.
//
// The first byte's low bit picks the input's form:
//  0: a TrackFrameRequest message, through the checks a session's frame
//     passes before it is recognized: its options over the defaults
//     (TrackerOptionsFromProto, ValidateTrackerOptions) and its camera pose
//     (CameraPoseFromProto, ValidateCameraPose, then ToFixedFrame); and
//     the same bytes as a FindObjectsRequest (SightingQueryFromProto).
//  1: a sequence of frames straight into a Tracker: an options byte, then
//     per frame a stamp byte, a pose flag and pose bytes, an object count
//     and per object its centroid, box, a small description and up to
//     three neighbours (hostile values included: NaN, negative distances,
//     stamps that go back, poses that are not rotations); every few frames
//     a teach of some track.
#include <google/protobuf/stubs/logging.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "objmem/tracking_options_proto.h"
#include "objmem/v1/perceptual_memory.pb.h"
#include "server/proto_conversion.h"
#include "tracking/camera_pose.h"
#include "tracking/tracker.h"

namespace {

int FromRequest(const uint8_t* data, size_t size) {
  objmem::v1::TrackFrameRequest request;
  if (!request.ParseFromArray(data, static_cast<int>(size))) return 0;
  const objmem::TrackerOptions options =
      objmem::TrackerOptionsFromProto(request.options(), {});
  (void)objmem::ValidateTrackerOptions(options);
  if (request.has_camera_pose()) {
    const objmem::CameraPose pose =
        objmem::server::CameraPoseFromProto(request.camera_pose());
    if (objmem::ValidateCameraPose(pose, "camera_pose").ok()) {
      (void)objmem::ToFixedFrame(pose, std::array<float, 3>{1, 2, 3});
    }
  }
  objmem::v1::FindObjectsRequest find;
  if (find.ParseFromArray(data, static_cast<int>(size))) {
    (void)objmem::server::SightingQueryFromProto(find);
  }
  return 0;
}

// Reads the next byte (0 once the input is used up).
struct Bytes {
  const uint8_t* data;
  size_t size;
  uint8_t Next() {
    if (size == 0) return 0;
    --size;
    return *data++;
  }
  // A float from a byte: mostly small values, sometimes hostile ones.
  float Value(float scale) {
    const uint8_t b = Next();
    if (b == 255) return std::numeric_limits<float>::quiet_NaN();
    if (b == 254) return std::numeric_limits<float>::infinity();
    return (static_cast<float>(b) - 128) * scale;
  }
};

int FromFrames(const uint8_t* data, size_t size) {
  Bytes in{data, size};
  objmem::TrackerOptions options;
  const uint8_t flags = in.Next();
  options.confirm_frames = 1 + flags % 4;
  options.views_per_track = 1 + (flags >> 2) % 4;
  options.fusion_window = 1 + (flags >> 4) % 8;
  options.max_lost_frames = 1 + in.Next() % 8;
  if (!objmem::ValidateTrackerOptions(options).ok()) return 0;
  objmem::RecognitionOptions recognition;
  recognition.shape.good.bins = 2;  // a small description
  objmem::Tracker tracker(options, recognition);
  const char* labels[] = {"cup", "mug", "bowl", ""};
  for (int frame = 0; frame < 32 && in.size > 0; ++frame) {
    const double stamp = in.Value(0.1f);
    std::optional<objmem::CameraPose> pose;
    if (in.Next() & 1) {
      objmem::CameraPose given;
      for (double& p : given.position) p = in.Value(0.01f);
      for (double& q : given.orientation) q = in.Value(1.0f / 128);
      pose = given;
    }
    const int objects = in.Next() % 6;
    std::vector<objmem::TrackedView> views;
    for (int k = 0; k < objects; ++k) {
      objmem::TrackedView view;
      for (int a = 0; a < 3; ++a) {
        view.geometry.centroid[a] = in.Value(0.005f);
        const float half = std::abs(in.Value(0.001f));
        view.geometry.min[a] = view.geometry.centroid[a] - half;
        view.geometry.max[a] = view.geometry.centroid[a] + half;
      }
      view.geometry.box_orientation = {0, 0, 0, 1};
      view.view.shape.assign(12, 0);
      for (float& value : view.view.shape) value = in.Value(0.01f);
      const int neighbours = in.Next() % 4;
      view.recognition.known = neighbours > 0;
      for (int n = 0; n < neighbours; ++n) {
        view.recognition.neighbours.push_back(
            {n + 1, labels[in.Next() % 4], in.Value(0.01f)});
      }
      if (view.recognition.known) {
        view.recognition.label = view.recognition.neighbours[0].label;
        view.recognition.distance = view.recognition.neighbours[0].distance;
      }
      view.view_ref = std::to_string(frame * 8 + k);
      views.push_back(std::move(view));
    }
    (void)tracker.Update(stamp, pose, std::move(views));
    if (frame % 4 == 3) {
      const objmem::TrackId track = 1 + in.Next() % 16;
      (void)tracker.ViewsToTeach(track, in.Next() % 5);
      (void)tracker.Taught(track, "mug");
    }
  }
  return 0;
}

}  // namespace

// Protobuf logs every string field with invalid UTF-8 it refuses to parse.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  google::protobuf::SetLogHandler(nullptr);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  if (data[0] & 1) return FromFrames(data + 1, size - 1);
  return FromRequest(data + 1, size - 1);
}
