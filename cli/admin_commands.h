#ifndef OBJMEM_CLI_ADMIN_COMMANDS_H_
#define OBJMEM_CLI_ADMIN_COMMANDS_H_

#include <CLI/CLI.hpp>
#include <functional>

namespace objmem::cli {

// The memory's bearer tokens, managed on a running server with an admin's
// --token (AddToken, RevokeToken, ListTokens): `objmem token add --robot R
// --role reader|teacher|admin [--expires-in-days D]` prints the new secret
// as its last line (it is shown this once); `objmem token revoke --robot R`
// revokes every token of the robot; `objmem token list [--json]` prints robot,
// role, created, last used, expiry and the SHA-256 prefix, never a secret.
// `objmem audit [--robot R] [--since T] [--before ID] [--limit N] [--json]`
// lists who changed the memory (ListAudit), newest first. Connection
// options and failures as the memory verbs'.
void AddAdminCommands(CLI::App& app, std::function<int()>& run);

}  // namespace objmem::cli

#endif  // OBJMEM_CLI_ADMIN_COMMANDS_H_
