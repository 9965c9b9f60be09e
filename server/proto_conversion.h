#ifndef OBJMEM_SERVER_PROTO_CONVERSION_H_
#define OBJMEM_SERVER_PROTO_CONVERSION_H_

#include "absl/status/statusor.h"
#include "cloud/point_cloud.h"
#include "cloud/scene_cloud.h"
#include "memory/perceptual_memory.h"
#include "objmem/scene_options_proto.h"
#include "objmem/v1/perceptual_memory.pb.h"
#include "recognition/recognition_options.h"
#include "scene/scene_detection.h"
#include "scene/scene_options.h"
#include "storage/audit_trail.h"
#include "storage/memory_store.h"
#include "storage/review_queue.h"
#include "storage/sighting_store.h"
#include "storage/token_store.h"
#include "tracking/camera_pose.h"
#include "tracking/tracker.h"

namespace objmem::server {

inline constexpr size_t kMaxFrameIdBytes = 256;

// The cloud of a request, checked against the wire limits: ResourceExhausted
// when it has more than max_points points; InvalidArgument when xyz is not a
// multiple of 3, rgb is not empty or 3 per point, frame_id is too long, or
// the ROS layout is bad (DecodePointCloud2) or comes beside xyz/rgb.
// (Non-finite points and the minimum count are the core's PrepareCloud.)
absl::StatusOr<PointCloud> CloudFromProto(const v1::PointCloud& proto,
                                          int max_points);

// The frame of a RecognizeScene request: ResourceExhausted naming
// --max-scene-points beyond `max_scene_points`; InvalidArgument as
// CloudFromProto, and when width × height is not the points of cloud.xyz
// or is given beside cloud.ros. Organized frames stay organized.
absl::StatusOr<SceneCloud> SceneFromProto(
    const v1::RecognizeSceneRequest& request, int max_scene_points);

// The plane, counts, reason, times and each object's geometry (and, with
// include_points, its indices); the objects' recognitions are the
// caller's.
void DetectedSceneToProto(const DetectedScene& scene, bool include_points,
                          v1::RecognizeSceneResponse& response);

// Unchecked (ValidateCameraPose is the caller's).
CameraPose CameraPoseFromProto(const v1::Pose& proto);
// Every field of the track (its frame's own object is the caller's).
void TrackToProto(const TrackSummary& track, v1::TrackedObject& out);

// The most sightings FindObjects answers, and how many when not asked.
inline constexpr int kMaxSightingsAnswered = 1000;
inline constexpr int kDefaultSightingsAnswered = 20;
// FindObjects' request as the store's query; InvalidArgument naming the
// field for a since or until that is not a finite number of seconds ≥ 0,
// an until not after since, or a limit outside [0, kMaxSightingsAnswered].
absl::StatusOr<storage::SightingQuery> SightingQueryFromProto(
    const v1::FindObjectsRequest& request);
void SightingToProto(const storage::Sighting& sighting, v1::Sighting& out);
void TokenToProto(const storage::TokenRecord& token, v1::TokenInfo& out);

// A ListAuditRequest as the trail's query (its limit 0 is the default 100;
// the trail checks the ranges).
storage::AuditQuery AuditQueryFromProto(const v1::ListAuditRequest& request);
void AuditToProto(const storage::AuditRecord& record, v1::AuditEntry& out);
// A review answer's action; InvalidArgument for an unset or unknown one.
absl::StatusOr<storage::ReviewAction> ReviewActionFromProto(
    v1::ReviewAction action);
// A ListReview's query; the limit's range is checked by ReviewQueue::List.
storage::ReviewQuery ReviewQueryFromProto(const v1::ListReviewRequest& request);
// An entry, with its view when it has one (GetReviewEntry's).
void ReviewToProto(const storage::ReviewEntry& entry, v1::ReviewEntry& out);

v1::MemoryConfig ConfigToProto(const RecognitionOptions& options);
v1::LearningEvent EventToProto(LearningEvent event);
void CategoriesToProto(const std::vector<CategorySummary>& categories,
                       v1::ListCategoriesResponse& response);
// A listed instance: provenance and point count, no description.
void InstanceRecordToProto(const storage::InstanceRecord& record,
                           v1::Instance& instance);
// An instance with its description (no colour in a memory without one);
// the point count is the store's, set by the caller.
void InstanceToProto(const Instance& instance, v1::Instance& proto);
void RecognitionToProto(const RecognitionResult& result,
                        v1::RecognizeResponse& response);

}  // namespace objmem::server

#endif  // OBJMEM_SERVER_PROTO_CONVERSION_H_
