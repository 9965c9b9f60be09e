#include "cli/credential_options.h"

#include <fstream>
#include <sstream>

namespace objmem::cli {

void AddCredentialOptions(CLI::App& command, std::string& token,
                          std::string& tls_ca_file) {
  command
      .add_option("--token", token,
                  "bearer token from `objmem-server token add`")
      ->envname("OBJMEM_TOKEN");
  command
      .add_option("--tls-ca", tls_ca_file,
                  "PEM CA that signed the server's certificate (TLS)")
      ->check(CLI::ExistingFile);
}

client::ClientCredentials ReadCredentials(const std::string& token,
                                          const std::string& tls_ca_file) {
  client::ClientCredentials credentials;
  credentials.token = token;
  if (!tls_ca_file.empty()) {
    std::ifstream in(tls_ca_file, std::ios::binary);
    std::stringstream pem;
    pem << in.rdbuf();
    credentials.tls_ca_pem = pem.str();
  }
  return credentials;
}

}  // namespace objmem::cli
