#ifndef OBJMEM_SERVER_AUTH_H_
#define OBJMEM_SERVER_AUTH_H_

#include <grpcpp/support/string_ref.h>

#include <map>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "server/server_metrics.h"
#include "storage/token_store.h"

namespace objmem::server {

// What a token lets its robot do; each role includes the ones before it.
//  reader:  Recognize, RecognizeStream, RecognizeScene, TrackFrame,
//           TrackScenes, ListCategories, ListInstances, GetInstance,
//           GetMemoryInfo
//  teacher: + Teach, Correct
//  admin:   + DeleteInstance, ForgetCategory, Backup, AddToken,
//           RevokeToken, ListTokens
enum class Role { kReader = 0, kTeacher = 1, kAdmin = 2 };
std::string_view RoleName(Role role);
// InvalidArgument naming the accepted roles.
absl::StatusOr<Role> ParseRole(std::string_view name);

// The role each RPC needs. Each RPC is listed by name, so that a new RPC
// does not build until its role is chosen; a value that is no RPC needs
// admin.
Role RequiredRole(ServerMetrics::Rpc rpc);

// When a call needs a token (objmem-server --auth).
enum class AuthMode {
  kOff,  // never (--auth off): tokens, if any, are not checked
  kOn,   // always
  // Once the memory has any token (--auth auto on a loopback address):
  // adding the first one closes the door to calls without one.
  kOnceAnyToken,
};

// What a server's door asks now, as GetMemoryInfo and the serving line say.
struct AuthState {
  AuthMode mode = AuthMode::kOff;
  size_t token_count = 0;
  // The one rule: always under kOn, once any token exists under
  // kOnceAnyToken, never under kOff.
  bool tokens_required() const {
    return mode == AuthMode::kOn ||
           (mode == AuthMode::kOnceAnyToken && token_count > 0);
  }
};
// "tokens required (3 tokens)", "open until a token is added",
// "off: 2 tokens not checked", ...
std::string DescribeAuthState(const AuthState& state);
// The GetMemoryInfo field: "on" (every call needs a token), "open" (no
// token exists yet, so calls name their robot) or "off".
std::string_view AuthStateName(const AuthState& state);

// Who a call speaks for, and the limits its token sets on its robot's share
// of the server (RobotAdmission; none without a token).
struct Caller {
  storage::Requester requester;
  storage::CallLimits limits;
};

// Who a call speaks for, and whether it may make it: the one place that
// reads a call's credentials. Thread-safe.
class Authenticator {
 public:
  using Metadata = std::multimap<grpc::string_ref, grpc::string_ref>;

  // `tokens` may be null only with AuthMode::kOff.
  Authenticator(storage::TokenStore* tokens, AuthMode mode)
      : tokens_(tokens), mode_(mode) {}

  // Who the caller is, once it may make `rpc`. Where a token is required
  // (AuthState::tokens_required): the robot, id and limits of its bearer
  // token (metadata authorization), else Unauthenticated; PermissionDenied when
  // the token's role is below RequiredRole(rpc). Elsewhere: the robot from
  // metadata x-robot-id, with no token id (InvalidArgument when it is
  // missing or malformed), and FailedPrecondition for the token RPCs, which
  // need an admin's token.
  absl::StatusOr<Caller> Authenticate(const Metadata& metadata,
                                      ServerMetrics::Rpc rpc) const;

  // Whether calls need a token now; Unavailable when the tokens cannot be
  // read.
  absl::StatusOr<AuthState> State() const;

 private:
  // State, its token count read only where the mode needs it (`always`
  // false: kOnceAnyToken), as every call's admission does.
  absl::StatusOr<AuthState> Read(bool always) const;

  storage::TokenStore* const tokens_;
  const AuthMode mode_;
};

}  // namespace objmem::server

#endif  // OBJMEM_SERVER_AUTH_H_
