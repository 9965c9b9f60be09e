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
    case ServerMetrics::kListSessions:
    case ServerMetrics::kGetSession:
    case ServerMetrics::kListCategories:
    case ServerMetrics::kListInstances:
    case ServerMetrics::kGetInstance:
    case ServerMetrics::kGetMemoryInfo:
    case ServerMetrics::kListReview:
    case ServerMetrics::kGetReviewEntry:
      return Role::kReader;
    case ServerMetrics::kTeach:
    case ServerMetrics::kCorrect:
    case ServerMetrics::kAnswerReview:
      return Role::kTeacher;
    case ServerMetrics::kDeleteInstance:
    case ServerMetrics::kForgetCategory:
    case ServerMetrics::kBackup:
    case ServerMetrics::kAddToken:
    case ServerMetrics::kRevokeToken:
    case ServerMetrics::kListTokens:
    case ServerMetrics::kListAudit:
      return Role::kAdmin;
    case ServerMetrics::kRpcCount:
      break;
  }
  // Not an RPC: only the strictest role would pass.
  return Role::kAdmin;
}

std::string DescribeAuthState(const AuthState& state) {
  const std::string count = absl::StrCat(
      state.token_count, state.token_count == 1 ? " token" : " tokens");
  switch (state.mode) {
    case AuthMode::kOff:
      return state.token_count == 0
                 ? "off"
                 : absl::StrCat("off: ", count, " not checked");
    case AuthMode::kOn:
      return absl::StrCat("tokens required (", count, ")");
    case AuthMode::kOnceAnyToken:
      return state.tokens_required()
                 ? absl::StrCat("tokens required (", count, ")")
                 : "open until a token is added (loopback, --auth auto)";
  }
  return "?";
}

std::string_view AuthStateName(const AuthState& state) {
  if (state.mode == AuthMode::kOff) return "off";
  return state.tokens_required() ? "on" : "open";
}

absl::StatusOr<AuthState> Authenticator::Read(bool always) const {
  AuthState state;
  state.mode = mode_;
  if (tokens_ != nullptr && (always || mode_ == AuthMode::kOnceAnyToken)) {
    absl::StatusOr<size_t> count = tokens_->Count();
    if (!count.ok()) return count.status();
    state.token_count = *count;
  }
  return state;
}

absl::StatusOr<AuthState> Authenticator::State() const { return Read(true); }

absl::StatusOr<Caller> Authenticator::Authenticate(
    const Metadata& metadata, ServerMetrics::Rpc rpc) const {
  absl::StatusOr<AuthState> state = Read(false);
  if (!state.ok()) return state.status();
  if (state->tokens_required()) {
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
    return Caller{{credential->robot_id, credential->token_id},
                  credential->limits};
  }
  if (rpc == ServerMetrics::kAddToken || rpc == ServerMetrics::kRevokeToken ||
      rpc == ServerMetrics::kListTokens) {
    return absl::FailedPreconditionError(absl::StrCat(
        std::string(ServerMetrics::RpcName(rpc)),
        mode_ == AuthMode::kOff
            ? " needs an admin's token, and this server checks none "
              "(--auth off)"
            : " needs an admin's token, and this memory has none yet: make "
              "the first with `objmem-server token add --robot NAME --role "
              "admin` (or start with --admin-token-file)"));
  }
  auto it = metadata.find("x-robot-id");
  if (it == metadata.end()) {
    return absl::InvalidArgumentError(
        "metadata x-robot-id is missing; every call names its robot");
  }
  const std::string robot(it->second.data(), it->second.size());
  if (absl::Status valid = ValidateRobotId("metadata x-robot-id", robot);
      !valid.ok()) {
    return valid;
  }
  return Caller{{robot, ""}, {}};
}

}  // namespace objmem::server
