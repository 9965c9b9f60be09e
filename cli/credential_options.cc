#include "cli/credential_options.h"

#include <iostream>

namespace objmem::cli {

void AddCredentialOptions(CLI::App& command, std::string& token,
                          std::string& tls_ca_pem) {
  command
      .add_option("--token", token,
                  "bearer token from `objmem-server token add`")
      ->envname("OBJMEM_TOKEN");
  command
      .add_option("--tls-ca", tls_ca_pem,
                  "PEM CA that signed the server's certificate (TLS)")
      ->transform(CLI::Validator(
          [](std::string& path) {
            absl::StatusOr<std::string> pem = client::ReadTlsCa(path);
            if (!pem.ok()) return std::string(pem.status().message());
            path = *std::move(pem);
            return std::string();
          },
          "FILE"));
}

client::ClientCredentials Credentials(const std::string& token,
                                      const std::string& tls_ca_pem) {
  client::ClientCredentials credentials;
  credentials.token = token;
  credentials.tls_ca_pem = tls_ca_pem;
  return credentials;
}

void AddConnectionOptions(CLI::App& command, Connection& c) {
  command
      .add_option("--server", c.server,
                  "objmem-server address; several replicas as "
                  "ipv4:HOST:PORT,HOST:PORT or a DNS name (round robin)")
      ->capture_default_str();
  command.add_option("--min-memory-version", c.min_memory_version,
                     "reads wait until the replica has applied this version "
                     "(a write's memory_version from --json)");
  command.add_option("--robot", c.robot, "robot id sent as x-robot-id")
      ->capture_default_str();
  command.add_option("--timeout", c.timeout_seconds, "deadline per call (s)")
      ->capture_default_str();
  command.add_flag("--json", c.json, "machine-readable output");
  AddCredentialOptions(command, c.token, c.tls_ca_pem);
}

client::MemoryClient Connect(const Connection& c) {
  client::MemoryClient client(
      c.server, c.robot,
      std::chrono::milliseconds(static_cast<int64_t>(c.timeout_seconds * 1000)),
      Credentials(c.token, c.tls_ca_pem));
  client.SawMemoryVersion(c.min_memory_version);
  return client;
}

int Fail(const std::string& verb, const absl::Status& status,
         const std::string& what) {
  std::cerr << "objmem " << verb << ": " << (what.empty() ? "" : what + ": ")
            << absl::StatusCodeToString(status.code()) << ": "
            << status.message() << "\n";
  return 1;
}

}  // namespace objmem::cli
