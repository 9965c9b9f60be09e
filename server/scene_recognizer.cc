#include "server/scene_recognizer.h"

#include <chrono>
#include <memory>
#include <utility>
#include <vector>

#include "scene/scene_detection.h"
#include "server/proto_conversion.h"

namespace objmem::server {

void SceneRecognizer::Recognize(const v1::RecognizeSceneRequest& request,
                                int top_k, v1::RecognizeSceneResponse& response,
                                Done done) {
  absl::StatusOr<SceneCloud> scene = SceneFromProto(request, max_scene_points_);
  if (!scene.ok()) {
    done(scene.status(), {});
    return;
  }
  absl::StatusOr<DetectedScene> detected = DetectSceneObjects(
      *scene, SceneOptionsFromProto(request.options(), defaults_),
      memory_.options(), [this](const DetectedObject& object) {
        return memory_.NearestDistance(object.view);
      });
  if (!detected.ok()) {
    done(detected.status(), {});
    return;
  }
  DetectedSceneToProto(*detected, request.include_points(), response);
  if (detected->objects.empty()) {
    done(absl::OkStatus(), {});
    return;
  }
  // Every object is queued at once, so that one batch spreads them over the
  // cores; the answers come on the batcher's thread, one after another.
  struct Search {
    DetectedScene scene;
    size_t left;
    absl::Status status;
    std::chrono::steady_clock::time_point start;
    Done done;
    std::vector<AnsweredObject> answered;
  };
  auto search =
      std::make_shared<Search>(Search{*std::move(detected),
                                      0,
                                      absl::OkStatus(),
                                      std::chrono::steady_clock::now(),
                                      std::move(done),
                                      {}});
  search->left = search->scene.objects.size();
  search->answered.resize(search->left);
  std::vector<const ObjectView*> views;
  for (const DetectedObject& object : search->scene.objects) {
    views.push_back(&object.view);
  }
  batcher_.RecognizeEach(
      views, top_k,
      [this, search, &response](size_t k,
                                absl::StatusOr<RecognitionResult> result) {
        DetectedObject& object = search->scene.objects[k];
        if (result.ok()) {
          v1::RecognizeResponse& recognition =
              *response.mutable_objects(static_cast<int>(k))
                   ->mutable_recognition();
          RecognitionToProto(*result, recognition);
          AnsweredObject& answer = search->answered[k];
          answer.geometry = object.geometry;
          answer.view = object.view;
          answer.recognition_id =
              cache_.Put(std::move(object.cloud), std::move(object.view));
          recognition.set_recognition_id(answer.recognition_id);
          answer.recognition = *std::move(result);
        } else if (search->status.ok()) {
          search->status = result.status();
        }
        if (--search->left > 0) return;
        response.mutable_times()->set_search(
            std::chrono::duration<double, std::milli>(
                std::chrono::steady_clock::now() - search->start)
                .count());
        if (!search->status.ok()) search->answered.clear();
        search->done(search->status, std::move(search->answered));
      });
}

}  // namespace objmem::server
