#ifndef OBJMEM_TESTS_POSTGRES_SERVER_H_
#define OBJMEM_TESTS_POSTGRES_SERVER_H_

#include <memory>
#include <optional>
#include <set>
#include <string>

#include "tests/test_data.h"

namespace objmem::testing {

// A real PostgreSQL 15 for one test: initdb into a temporary folder and
// pg_ctl on a free loopback port, as the `postgres` user when the test runs
// as root (PostgreSQL refuses root). The role "objmem" has a random
// password and every connection authenticates with scram-sha-256; the
// password is in the process's PGPASSFILE (owner-only, a line per server),
// which objmem-servers started by the test inherit: no URI or command line
// carries it. Loopback only. Stopped and removed at destruction.
class PostgresServer {
 public:
  // Why PostgreSQL cannot run here (the binaries are absent), or nullopt.
  static std::optional<std::string> Missing();
  // nullptr (with the reason in `error`) when it does not start.
  static std::unique_ptr<PostgresServer> Start(std::string& error);
  ~PostgresServer();
  PostgresServer(const PostgresServer&) = delete;
  PostgresServer& operator=(const PostgresServer&) = delete;

  int port() const { return port_; }
  // postgresql://objmem@127.0.0.1:PORT/DATABASE (no password: libpq
  // finds it in PGPASSFILE); `database` is created first when absent.
  std::string Uri(const std::string& database = "objmem");
  // Uri(database), but through a proxy listening on 127.0.0.1:`port`
  // (whose line in PGPASSFILE is added once).
  std::string UriThrough(int port, const std::string& database = "objmem");
  // The role's password (for a test that connects without PGPASSFILE).
  const std::string& password() const { return password_; }
  // pg_ctl stop with `mode` (fast or immediate), and start again.
  bool Stop(const std::string& mode = "fast");
  bool Restart();
  // Runs SQL with psql on `database`; returns psql's output (unaligned,
  // tuples only).
  std::string Psql(const std::string& database, const std::string& sql);

 private:
  PostgresServer() = default;
  int Run(const std::string& command, std::string& output) const;
  // The password for 127.0.0.1:`port`, in PGPASSFILE.
  void AddPasswordLine(int port) const;

  TempDir dir_;
  std::string data_;
  std::string password_;
  int port_ = 0;
  bool running_ = false;
  std::set<int> proxied_;  // ports UriThrough has seen
};

}  // namespace objmem::testing

// Skips the test when PostgreSQL's binaries are absent, unless
// OBJMEM_REQUIRE_POSTGRES=1 (CI sets it), in which case it fails; fails when
// PostgreSQL does not start. Declares `name`, a std::unique_ptr<
// PostgresServer>.
#define OBJMEM_START_POSTGRES(name)                                   \
  std::unique_ptr<::objmem::testing::PostgresServer> name;            \
  {                                                                   \
    if (std::optional<std::string> missing =                          \
            ::objmem::testing::PostgresServer::Missing()) {           \
      if (::objmem::testing::PostgresRequired()) {                    \
        FAIL() << "PostgreSQL required (OBJMEM_REQUIRE_POSTGRES=1): " \
               << *missing;                                           \
      }                                                               \
      GTEST_SKIP() << *missing;                                       \
    }                                                                 \
    std::string why;                                                  \
    name = ::objmem::testing::PostgresServer::Start(why);             \
    ASSERT_NE(name, nullptr) << "PostgreSQL did not start: " << why;  \
  }

namespace objmem::testing {
bool PostgresRequired();
}

#endif  // OBJMEM_TESTS_POSTGRES_SERVER_H_
