#ifndef OBJMEM_HTTP_JSON_MAPPING_H_
#define OBJMEM_HTTP_JSON_MAPPING_H_

#include <nlohmann/json.hpp>
#include <string_view>

#include "absl/status/statusor.h"
#include "objmem/v1/perceptual_memory.pb.h"

namespace objmem::http {

// The JSON API's bodies ↔ objmem.v1 messages. Numbers stay numbers (int64
// ids and versions fit a double's 53 bits for any memory objmem can hold);
// labels and names are UTF-8 strings; an instance's learning event is
// "teach" or "correct".

// A request's cloud: a .pcd or .ply file (PLY when it starts with the line
// "ply"), or JSON {"xyz": [x, y, z, ...], "rgb": [r, g, b, ...],
// "frame_id": "..."} (rgb and frame_id optional) when `content_type` is
// application/json or the body starts with "{". InvalidArgument naming the
// field and its limit, or the file's problem. The service checks the rest
// (counts, max_points, finite points) as it does for gRPC.
absl::StatusOr<v1::PointCloud> CloudFromBody(std::string_view body,
                                             std::string_view content_type);

// A RecognizeScene request's frame and options: a .pcd or .ply file as
// it is (an organized one keeps its width and height), or JSON {"xyz":
// [...] (null for a pixel with no point), "rgb": [...], "width": W,
// "height": H, "options": {SceneOptions fields}}. InvalidArgument naming
// the field.
absl::StatusOr<v1::RecognizeSceneRequest> SceneFromBody(
    std::string_view body, std::string_view content_type);
// SceneOptions from a JSON object of its fields ("up": {"x":..}, ...).
absl::StatusOr<v1::SceneOptions> SceneOptionsFromJson(
    const nlohmann::json& options);
// The plane, per object its recognition (as RecognitionToJson), pose and
// boxes, the counts, the reason and the times.
nlohmann::json SceneToJson(const v1::RecognizeSceneResponse& scene);
// A tracked frame: the scene's fields, the session's, and per object its
// track (track_id, track_state, fused_label, confidence, votes, geometry in
// the fixed frame) beside the frame's own answer (label, distance, ...,
// and its camera-frame geometry under "camera"); `ended` lists track ids.
nlohmann::json TrackFrameToJson(const v1::TrackFrameResponse& frame);
// {"sightings": [...]}, each with label, confidence, frame, position,
// box, min, max, robot, session, track_id, first_seen and last_seen (unix
// seconds, the server's clock), first_stamp and last_stamp (the robot's).
nlohmann::json SightingsToJson(const v1::FindObjectsResponse& found);
// {"sessions": [...], "replica_id"}: each open session's robot_id, session,
// opened_unix_micros, frames, last_stamp, last_frame_unix_micros, frame_id,
// tracks, confirmed and streamed.
nlohmann::json SessionsToJson(const v1::ListSessionsResponse& sessions);
// {"session": (as above), "latest": TrackFrameToJson's, or null when no
// frame newer than the one asked after}.
nlohmann::json SessionToJson(const v1::GetSessionResponse& session);

nlohmann::json CloudToJson(const v1::PointCloud& cloud);

// A frame's points and an answer in one binary body, for a page that draws
// them (typed arrays over the bytes, no JSON numbers): the console asks
// for it with `Accept: application/x-objmem-frame`. Little-endian:
//   "OMF1", uint32 point count N, width, height (0 0 unorganized), rgb
//   bytes (0 or 3N), answer bytes J; float32 xyz[3N]; uint8 rgb; the
//   answer as UTF-8 JSON (J bytes).
inline constexpr std::string_view kFrameContentType =
    "application/x-objmem-frame";
std::string FrameBody(const v1::PointCloud& cloud, uint32_t width,
                      uint32_t height, const nlohmann::json& answer);
nlohmann::json InfoToJson(const v1::GetMemoryInfoResponse& info);
// A token's row (never its secret), and a listing {"tokens": [...]}.
nlohmann::json TokenToJson(const v1::TokenInfo& token);
nlohmann::json TokensToJson(const v1::ListTokensResponse& tokens);
// The audit trail's entries, {"entries": [...]}, newest first.
nlohmann::json AuditToJson(const v1::ListAuditResponse& audit);
// A review entry (with its cloud when it has one), and a listing of them.
nlohmann::json ReviewEntryToJson(const v1::ReviewEntry& entry);
nlohmann::json ReviewToJson(const v1::ListReviewResponse& review);

// A moment given as a UTC time (RFC 3339: 2026-12-24T10:00:00Z, or with an
// offset) or as an age before `now_unix_micros` (a number and s, m, h or
// d: 90m, 24h, 7d), in unix microseconds; InvalidArgument naming `field`
// for anything else, or a time before 1970.
absl::StatusOr<int64_t> ParseTimeOrAge(std::string_view field,
                                       std::string_view text,
                                       int64_t now_unix_micros);
nlohmann::json CategoriesToJson(const v1::ListCategoriesResponse& categories);
// "tentative", "confirmed" or "lost": the name the JSON API, the CLI and the
// ROS bridge give a track's state.
std::string_view TrackStateName(v1::TrackState state);
// "teach" or "correct": the name the JSON API and the CLI give an event.
std::string_view LearningEventName(v1::LearningEvent event);
nlohmann::json InstanceToJson(const v1::Instance& instance);
nlohmann::json InstancesToJson(const v1::ListInstancesResponse& instances);
nlohmann::json RecognitionToJson(const v1::RecognizeResponse& recognition);

}  // namespace objmem::http

#endif  // OBJMEM_HTTP_JSON_MAPPING_H_
