#ifndef OBJMEM_SERVER_SCENE_RECOGNIZER_H_
#define OBJMEM_SERVER_SCENE_RECOGNIZER_H_

#include <functional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "memory/perceptual_memory.h"
#include "objmem/v1/perceptual_memory.pb.h"
#include "scene/scene_object.h"
#include "scene/scene_options.h"
#include "server/recognition_batcher.h"
#include "server/recognition_cache.h"

namespace objmem::server {

// A frame's object as the memory answered it, in the response's order:
// what a caller keeps beyond the response (the tracking sessions).
struct AnsweredObject {
  SceneObjectGeometry geometry;  // in the camera frame
  ObjectView view;
  RecognitionResult recognition;
  std::string recognition_id;
};

// A whole frame recognized: the wire's frame checked and decoded
// (SceneFromProto), its table and objects found and described by the scene
// room (DetectSceneObjects, under the request's options laid over the
// server's), every object searched (RecognitionBatcher::RecognizeEach) and
// cached under a fresh recognition_id, all written into the response. The
// orchestration RecognizeScene runs once admitted, and the one place a
// frame's objects meet the memory (the tracking sessions' frames come
// through here too).
//
// Thread contract: Recognize runs the frame's cutting and descriptions on
// the calling thread (milliseconds: the service calls it on its describing
// executor), then returns; `done` runs once every object is answered, on
// the batcher's thread, or on the calling thread when the frame fails or
// has no object. Thread-safe: any number of frames at once.
class SceneRecognizer {
 public:
  // Every reference must outlive the recognizer.
  SceneRecognizer(const PerceptualMemory& memory, RecognitionBatcher& batcher,
                  RecognitionCache& cache, int max_scene_points,
                  const SceneOptions& defaults)
      : memory_(memory),
        batcher_(batcher),
        cache_(cache),
        max_scene_points_(max_scene_points),
        defaults_(defaults) {}

  using Done = std::function<void(const absl::Status&,
                                  std::vector<AnsweredObject> answered)>;

  // Recognizes `request`'s frame into `response`, each object's top_k
  // nearest (top_k checked by the caller); `request` and `response` must
  // stay valid until `done`, which also gets every object's answer (none
  // unless the status is OK). The status: InvalidArgument or
  // ResourceExhausted naming the field for a malformed frame or option
  // (from the step that found it); no plane, or no object on it, is OK
  // with the response's reason; a failed search is its status.
  void Recognize(const v1::RecognizeSceneRequest& request, int top_k,
                 v1::RecognizeSceneResponse& response, Done done);

 private:
  const PerceptualMemory& memory_;
  RecognitionBatcher& batcher_;
  RecognitionCache& cache_;
  const int max_scene_points_;
  const SceneOptions defaults_;
};

}  // namespace objmem::server

#endif  // OBJMEM_SERVER_SCENE_RECOGNIZER_H_
