#ifndef OBJMEM_CLI_CREDENTIAL_OPTIONS_H_
#define OBJMEM_CLI_CREDENTIAL_OPTIONS_H_

#include <CLI/CLI.hpp>
#include <string>

#include "client/memory_client.h"
#include "objmem/loopback_address.h"

namespace objmem::cli {

// --token T (or $OBJMEM_TOKEN) and --tls-ca FILE, shared by every verb that
// talks to a server. The CA file is read as the options are parsed, its
// PEM text into `tls_ca_pem`; one that cannot be read, or is empty, is a
// usage error naming --tls-ca and the file, never a plaintext call.
void AddCredentialOptions(CLI::App& command, std::string& token,
                          std::string& tls_ca_pem);

// The credentials those options hold.
client::ClientCredentials Credentials(const std::string& token,
                                      const std::string& tls_ca_pem);

// How a memory verb reaches its server: --server, --robot, --timeout,
// --min-memory-version, --json and the credentials.
struct Connection {
  std::string server{kDefaultServerAddress};
  std::string robot = "objmem-cli";
  double timeout_seconds = 30;
  bool json = false;
  std::string token;
  std::string tls_ca_pem;
  int64_t min_memory_version = 0;
};
void AddConnectionOptions(CLI::App& command, Connection& c);
// A client of those options, its reads at least at --min-memory-version.
client::MemoryClient Connect(const Connection& c);

// "objmem VERB: WHAT: NOT_FOUND: instance 7 does not exist" on stderr;
// returns exit code 1.
int Fail(const std::string& verb, const absl::Status& status,
         const std::string& what = "");

}  // namespace objmem::cli

#endif  // OBJMEM_CLI_CREDENTIAL_OPTIONS_H_
