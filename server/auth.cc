#include "server/auth.h"

#include "absl/strings/str_cat.h"
#include "memory/instance.h"

namespace objmem::server {

std::string_view RoleName(Role role) {
  switch (role) {
    case Role::kReader:
      return "reader";
    case Role::kTeacher:
      return "teacher";
    case Role::kAdmin:
      return "admin";
  }
  return "?";
}

absl::StatusOr<Role> ParseRole(std::string_view name) {
  for (Role role : {Role::kReader, Role::kTeacher, Role::kAdmin}) {
    if (RoleName(role) == name) return role;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("role '", std::string(name),
                   "' is unknown; expected reader, teacher or admin"));
}

Role RequiredRole(ServerMetrics::Rpc rpc) {
  // Every RPC is named, with no default: a new one is a build error
  // (-Wswitch, and warnings are errors) until its role is chosen here.
  switch (rpc) {
    case ServerMetrics::kRecognize:
    case ServerMetrics::kRecognizeStream:
    case ServerMetrics::kRecognizeScene:
    case ServerMetrics::kTrackFrame:
    case ServerMetrics::kTrackScenes:
    case ServerMetrics::kFindObjects:
    case ServerMetrics::kListCategories:
    case ServerMetrics::kListInstances:
    case ServerMetrics::kGetInstance:
    case ServerMetrics::kGetMemoryInfo:
      return Role::kReader;
    case ServerMetrics::kTeach:
    case ServerMetrics::kCorrect:
      return Role::kTeacher;
    case ServerMetrics::kDeleteInstance:
    case ServerMetrics::kForgetCategory:
    case ServerMetrics::kBackup:
      return Role::kAdmin;
    case ServerMetrics::kRpcCount:
      break;
  }
  // Not an RPC: only the strictest role would pass.
  return Role::kAdmin;
}

absl::StatusOr<std::string> Authenticator::Authenticate(
    const Metadata& metadata, ServerMetrics::Rpc rpc) const {
  if (tokens_ != nullptr) {
    auto it = metadata.find("authorization");
    constexpr std::string_view kBearer = "Bearer ";
    const std::string_view value =
        it == metadata.end()
            ? std::string_view()
            : std::string_view(it->second.data(), it->second.size());
    if (value.substr(0, kBearer.size()) != kBearer) {
      return absl::UnauthenticatedError(
          "metadata authorization is missing; send \"Bearer TOKEN\" with a "
          "token of this memory");
    }
    absl::StatusOr<storage::Credential> credential =
        tokens_->Authenticate(value.substr(kBearer.size()));
    if (!credential.ok()) return credential.status();
    absl::StatusOr<Role> granted = ParseRole(credential->role);
    if (!granted.ok()) {
      return absl::PermissionDeniedError(absl::StrCat(
          "the token of robot ", credential->robot_id,
          " has a role objmem does not know: ", granted.status().message()));
    }
    const Role needed = RequiredRole(rpc);
    if (*granted < needed) {
      return absl::PermissionDeniedError(absl::StrCat(
          "robot ", credential->robot_id, " has role ", credential->role, "; ",
          std::string(ServerMetrics::RpcName(rpc)), " needs ",
          std::string(RoleName(needed))));
    }
    return credential->robot_id;
  }
  auto it = metadata.find("x-robot-id");
  if (it == metadata.end()) {
    return absl::InvalidArgumentError(
        "metadata x-robot-id is missing; every call names its robot");
  }
  const std::string robot(it->second.data(), it->second.size());
  if (!IsValidRobotId(robot)) {
    return absl::InvalidArgumentError(
        absl::StrCat("metadata x-robot-id must be 1 to ", kMaxRobotIdBytes,
                     " characters of [A-Za-z0-9._:-]"));
  }
  return robot;
}

}  // namespace objmem::server
