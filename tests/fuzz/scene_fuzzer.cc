// libFuzzer target for the scene path: small organized frames with NaN
// holes and hostile options, cut and described as RecognizeScene does
// (DetectSceneObjects). Any status is fine; a crash, hang, leak or
// sanitizer report is not.
//
// The first byte's low bit picks the input's form, and its next bit turns
// split_touching on (form 0; form 1's options say it themselves): every
// call is judged by a memory that knows small pieces best, so that cuts
// stand and their path runs.
//  0: compact geometry. Width (1 byte), height (1 byte), an options byte,
//     then per pixel three little-endian int16 millimetre coordinates
//     (-32768 is NaN) and three colour bytes, as many pixels as there are
//     bytes for; the frame is organized only when they fill width × height.
//  1: a RecognizeSceneRequest message, through the server's wire checks
//     (SceneFromProto) and its options over the defaults
//     (SceneOptionsFromProto).
#include <google/protobuf/stubs/logging.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>

#include "objmem/v1/perceptual_memory.pb.h"
#include "recognition/recognition_options.h"
#include "scene/scene_detection.h"
#include "server/proto_conversion.h"

namespace {

// The judge: a piece's distance is its points, so that every cut LCCP
// proposes lowers the cost and stands.
absl::StatusOr<std::optional<float>> KnowsSmallPiecesBest(
    const objmem::DetectedObject& object) {
  return static_cast<float>(object.indices.size());
}

int FromRequest(const uint8_t* data, size_t size) {
  objmem::v1::RecognizeSceneRequest request;
  if (!request.ParseFromArray(data, static_cast<int>(size))) return 0;
  absl::StatusOr<objmem::SceneCloud> scene =
      objmem::server::SceneFromProto(request, 4096);
  if (!scene.ok()) return 0;
  (void)objmem::DetectSceneObjects(
      *scene,
      objmem::SceneOptionsFromProto(request.options(), objmem::SceneOptions{}),
      objmem::ServiceDefaultRecognitionOptions(), KnowsSmallPiecesBest);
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
  if (data[0] & 1) return FromRequest(data + 1, size - 1);
  const bool split_touching = (data[0] & 2) != 0;
  ++data;
  --size;
  if (size < 3) return 0;
  objmem::SceneCloud scene;
  const uint32_t width = 1 + data[0] % 64, height = 1 + data[1] % 64;
  const uint8_t flags = data[2];
  data += 3;
  size -= 3;
  const size_t pixels = std::min<size_t>(size / 9, width * height);
  for (size_t p = 0; p < pixels; ++p) {
    for (int c = 0; c < 3; ++c) {
      int16_t millimetres;
      std::memcpy(&millimetres, data + 9 * p + 2 * c, 2);
      scene.points.xyz.push_back(
          millimetres == std::numeric_limits<int16_t>::min()
              ? std::numeric_limits<float>::quiet_NaN()
              : static_cast<float>(millimetres) / 1000.0f);
    }
    for (int c = 0; c < 3; ++c) scene.points.rgb.push_back(data[9 * p + 6 + c]);
  }
  if (pixels == size_t{width} * height) {
    scene.width = width;
    scene.height = height;
  } else {
    scene.width = static_cast<uint32_t>(pixels);
    scene.height = 1;
  }
  objmem::SceneOptions options;
  // Small frames: limits a few pixels can meet.
  options.min_plane_points = 3 + flags % 40;
  options.min_object_voxels = 1 + (flags >> 3) % 4;
  if (flags & 0x20) options.up = std::array<float, 3>{0, -1, 0};
  if (flags & 0x40) options.table_aligned_frame = true;
  if (flags & 0x80) options.max_objects = 1;
  options.split_touching = split_touching;
  // The band's floor: from none (0 sigmas and 0 m, every point above the
  // plane) to six of the table's spreads.
  options.min_height_sigmas = static_cast<double>(flags % 7);
  if (flags & 0x10) options.min_height = 0;
  const objmem::RecognitionOptions recognition =
      objmem::ServiceDefaultRecognitionOptions();
  (void)objmem::DetectSceneObjects(scene, options, recognition,
                                   KnowsSmallPiecesBest);
  return 0;
}
