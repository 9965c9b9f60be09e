#include "tests/postgres_server.h"

#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <random>

namespace objmem::testing {
namespace {

constexpr const char* kBin = "/usr/lib/postgresql/15/bin";

// A port free when asked. PostgreSQL cannot listen on port 0 and report
// the port it got (its socket file and postmaster.pid name the port), so
// Start retries with another when someone took this one meanwhile.
int FreePort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address));
  socklen_t length = sizeof(address);
  getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length);
  close(fd);
  return ntohs(address.sin_port);
}

std::string Quoted(const std::string& text) {
  std::string quoted = "'";
  for (char c : text)
    quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

// The test process's password file: a line per server started, and
// PGPASSFILE naming it, so that this process and every objmem-server it
// starts find the password (libpq reads the file) and no command line
// carries it. Owner-only, as libpq demands.
std::string PasswordFile() {
  static const std::string path = [] {
    const std::string file =
        (std::filesystem::temp_directory_path() /
         ("objmem_test_pgpass_" + std::to_string(getpid())))
            .string();
    std::ofstream(file, std::ios::trunc).flush();
    chmod(file.c_str(), 0600);
    setenv("PGPASSFILE", file.c_str(), 1);
    return file;
  }();
  return path;
}

std::string NewPassword() {
  std::random_device random;
  std::string password;
  for (int i = 0; i < 24; ++i) {
    password += "0123456789abcdef"[random() % 16];
  }
  return password;
}

}  // namespace

bool PostgresRequired() {
  const char* required = std::getenv("OBJMEM_REQUIRE_POSTGRES");
  return required != nullptr && std::string(required) == "1";
}

std::optional<std::string> PostgresServer::Missing() {
  for (const char* tool : {"initdb", "pg_ctl", "psql", "createdb"}) {
    if (!std::filesystem::exists(std::string(kBin) + "/" + tool)) {
      return std::string("PostgreSQL 15 is not installed (no ") + kBin + "/" +
             tool + "; apt-get install postgresql-15)";
    }
  }
  return std::nullopt;
}

int PostgresServer::Run(const std::string& command, std::string& output) const {
  // PostgreSQL refuses to run as root: become its own user then.
  const std::string as_user =
      geteuid() == 0 ? "runuser -u postgres -- " : std::string();
  return RunCommand(as_user + command + " 2>&1", output);
}

std::unique_ptr<PostgresServer> PostgresServer::Start(std::string& error) {
  std::unique_ptr<PostgresServer> server(new PostgresServer());
  server->data_ = server->dir_.path() + "/pgdata";
  if (geteuid() == 0) {
    std::string ignored;
    RunCommand("chown postgres " + Quoted(server->dir_.path()), ignored);
  }
  // The role's password: given to initdb in a file only its user reads,
  // removed once used; every connection then authenticates with SCRAM.
  server->password_ = NewPassword();
  const std::string pwfile = server->dir_.path() + "/pwfile";
  std::ofstream(pwfile) << server->password_ << "\n";
  chmod(pwfile.c_str(), 0600);
  std::string output;
  if (geteuid() == 0) RunCommand("chown postgres " + Quoted(pwfile), output);
  const int initdb = server->Run(
      std::string(kBin) +
          "/initdb --no-sync -A scram-sha-256 --pwfile=" + Quoted(pwfile) +
          " -U objmem -E UTF8 --locale=C.UTF-8 -D " + Quoted(server->data_),
      output);
  std::filesystem::remove(pwfile);
  if (initdb != 0) {
    error = "initdb failed: " + output;
    return nullptr;
  }
  for (int attempt = 0; attempt < 5; ++attempt) {
    server->port_ = FreePort();
    server->AddPasswordLine(server->port_);
    if (server->Restart()) return server;
    const std::string log = ReadTextFile(server->dir_.path() + "/pg.log");
    if (log.find("could not bind") == std::string::npos &&
        log.find("already in use") == std::string::npos) {
      error = "pg_ctl start failed: " + log;
      return nullptr;
    }
  }
  error = "pg_ctl start failed: every port tried was taken";
  return nullptr;
}

void PostgresServer::AddPasswordLine(int port) const {
  static std::mutex file_mutex;
  std::lock_guard<std::mutex> lock(file_mutex);
  std::ofstream(PasswordFile(), std::ios::app)
      << "127.0.0.1:" << port << ":*:objmem:" << password_ << "\n";
}

bool PostgresServer::Restart() {
  std::string output;
  const std::string options = "-p " + std::to_string(port_) + " -k " +
                              dir_.path() +
                              " -c listen_addresses=127.0.0.1"
                              " -c max_connections=200";
  running_ = Run(std::string(kBin) + "/pg_ctl -w -t 60 -D " + Quoted(data_) +
                     " -l " + Quoted(dir_.path() + "/pg.log") + " -o " +
                     Quoted(options) + " start",
                 output) == 0;
  return running_;
}

bool PostgresServer::Stop(const std::string& mode) {
  std::string output;
  const bool stopped = Run(std::string(kBin) + "/pg_ctl -w -D " +
                               Quoted(data_) + " -m " + mode + " stop",
                           output) == 0;
  if (stopped) running_ = false;
  return stopped;
}

PostgresServer::~PostgresServer() {
  if (running_) Stop("immediate");
}

// createdb and psql are clients: they run as the test's user, with the
// password from PGPASSFILE.
std::string PostgresServer::Uri(const std::string& database) {
  std::string output;
  RunCommand(std::string(kBin) + "/createdb -h 127.0.0.1 -p " +
                 std::to_string(port_) + " -U objmem " + Quoted(database) +
                 " 2>&1",
             output);  // fails harmlessly when it exists
  return "postgresql://objmem@127.0.0.1:" + std::to_string(port_) + "/" +
         database;
}

std::string PostgresServer::UriThrough(int port, const std::string& database) {
  Uri(database);
  if (proxied_.insert(port).second) AddPasswordLine(port);
  return "postgresql://objmem@127.0.0.1:" + std::to_string(port) + "/" +
         database;
}

std::string PostgresServer::Psql(const std::string& database,
                                 const std::string& sql) {
  std::string output;
  RunCommand(std::string(kBin) + "/psql -X -A -t -h 127.0.0.1 -p " +
                 std::to_string(port_) + " -U objmem -d " + Quoted(database) +
                 " -c " + Quoted(sql) + " 2>&1",
             output);
  return output;
}

}  // namespace objmem::testing
