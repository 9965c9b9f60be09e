#ifndef OBJMEM_CLI_CREDENTIAL_OPTIONS_H_
#define OBJMEM_CLI_CREDENTIAL_OPTIONS_H_

#include <CLI/CLI.hpp>
#include <string>

#include "client/memory_client.h"

namespace objmem::cli {

// --token T (or $OBJMEM_TOKEN) and --tls-ca FILE, shared by every verb that
// talks to a server.
void AddCredentialOptions(CLI::App& command, std::string& token,
                          std::string& tls_ca_file);

// The credentials those options name (the CA file's PEM text).
client::ClientCredentials ReadCredentials(const std::string& token,
                                          const std::string& tls_ca_file);

}  // namespace objmem::cli

#endif  // OBJMEM_CLI_CREDENTIAL_OPTIONS_H_
