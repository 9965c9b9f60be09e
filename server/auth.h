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
//  admin:   + DeleteInstance, ForgetCategory, Backup
enum class Role { kReader = 0, kTeacher = 1, kAdmin = 2 };
std::string_view RoleName(Role role);
// InvalidArgument naming the accepted roles.
absl::StatusOr<Role> ParseRole(std::string_view name);

// The role each RPC needs. Each RPC is listed by name, so that a new RPC
// does not build until its role is chosen; a value that is no RPC needs
// admin.
Role RequiredRole(ServerMetrics::Rpc rpc);

// Who a call speaks for, and whether it may make it: the one place that
// reads a call's credentials. Thread-safe.
class Authenticator {
 public:
  using Metadata = std::multimap<grpc::string_ref, grpc::string_ref>;

  // `tokens` null: no tokens; the robot id is metadata x-robot-id.
  explicit Authenticator(storage::TokenStore* tokens) : tokens_(tokens) {}

  // The caller's robot id, once it may make `rpc`. With tokens: from its
  // bearer token (metadata authorization), else Unauthenticated;
  // PermissionDenied when the token's role is below RequiredRole(rpc).
  // Without: from metadata x-robot-id, InvalidArgument when it is missing
  // or malformed.
  absl::StatusOr<std::string> Authenticate(const Metadata& metadata,
                                           ServerMetrics::Rpc rpc) const;

 private:
  storage::TokenStore* const tokens_;
};

}  // namespace objmem::server

#endif  // OBJMEM_SERVER_AUTH_H_
