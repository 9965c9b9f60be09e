#ifndef OBJMEM_STORAGE_POSTGRES_CONNECTION_H_
#define OBJMEM_STORAGE_POSTGRES_CONNECTION_H_

// A small RAII layer over libpq: one connection, its results, its
// notifications and the binary COPY format. libpq-fe.h stays in the .cc.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

struct pg_conn;
struct pg_result;

namespace objmem::storage {

// A PostgreSQL connection URI, checked and described without its password.
struct PostgresAddress {
  std::string uri;
  // "postgresql://USER@HOST:PORT/DBNAME", for messages and logs.
  std::string display;
};
// InvalidArgument naming the problem when libpq cannot parse `uri`.
absl::StatusOr<PostgresAddress> ParsePostgresUri(const std::string& uri);

// An integer in PostgreSQL's binary format (results and COPY alike): int2,
// int4 or int8, big-endian. FailedPrecondition for any other width.
absl::StatusOr<int64_t> DecodePostgresInt(std::string_view bytes);

// Frees a libpq result (PQclear).
struct PostgresResultFree {
  void operator()(pg_result* result) const;
};

// One query's result, always in binary format: integers are big-endian,
// text is its bytes, bytea is raw. Owns the libpq result (null: none).
class PostgresResult {
 public:
  explicit PostgresResult(pg_result* result) : result_(result) {}

  int rows() const;
  // Rows a DELETE, UPDATE or INSERT touched.
  int64_t affected() const;
  bool IsNull(int row, int column) const;
  // An int2, int4 or int8 column; FailedPrecondition naming the column when
  // the value is NULL or of another width (the query does not select what
  // its caller reads).
  absl::StatusOr<int64_t> Int(int row, int column) const;
  // A float8 column; FailedPrecondition as Int's.
  absl::StatusOr<double> Double(int row, int column) const;
  std::string_view Bytes(int row, int column) const;

 private:
  friend class PostgresConnection;
  std::unique_ptr<pg_result, PostgresResultFree> result_;
};

// Parameters of one query: integers and text as text, bytes as bytea.
class PostgresParams {
 public:
  PostgresParams& Int(int64_t value);
  // In full: the text of the nearest decimal that reads back as `value`.
  PostgresParams& Double(double value);
  PostgresParams& Text(std::string_view value);
  PostgresParams& Bytes(std::span<const uint8_t> value);

 private:
  friend class PostgresConnection;
  std::vector<std::string> values_;
  std::vector<int> formats_;  // 0 text, 1 binary
};

// Reads rows of COPY's binary format from the stream of chunks
// PQgetCopyData hands out (a row may span chunks; a chunk may hold many).
// Internal for a stream that is not COPY's binary format.
class PostgresCopyReader {
 public:
  // Fields of one row; views into the reader's buffer, valid during visit.
  using Row = std::vector<std::optional<std::string_view>>;
  // Feeds one chunk and visits every row it completes.
  absl::Status Feed(std::string_view chunk,
                    const std::function<absl::Status(const Row&)>& visit);
  // FailedPrecondition when the stream stopped inside a row.
  absl::Status Finish() const;

 private:
  std::string buffer_;
  size_t offset_ = 0;
  bool header_read_ = false;
};

// One statement and its parameters, for a pipelined transaction.
struct PostgresStatement {
  std::string sql;
  PostgresParams params;
};

// One libpq connection. Not thread-safe: one user at a time.
//
// Every wait on the database is bounded: the connection gives up when the
// database is silent for the timeout given to Connect, while connecting or
// while it owes an answer (a half-open connection, whose peer's kernel
// still acknowledges, is noticed then, and so is a dead peer by TCP
// keepalives set to the same bound). The connection is then abandoned and
// the next call connects afresh.
//
// Errors: a lost, refused or silent connection is Unavailable naming the
// database (the caller may retry: the next call reconnects); a refused
// statement is FailedPrecondition (a constraint) or Internal, naming what
// failed.
class PostgresConnection {
 public:
  // Unavailable naming the database when it does not answer within
  // `timeout` (rounded up to whole seconds, as libpq counts them).
  static absl::StatusOr<std::unique_ptr<PostgresConnection>> Connect(
      const PostgresAddress& address, std::chrono::milliseconds timeout);
  ~PostgresConnection();
  PostgresConnection(const PostgresConnection&) = delete;
  PostgresConnection& operator=(const PostgresConnection&) = delete;

  const std::string& display() const { return address_.display; }

  // Runs one or more statements without parameters.
  absl::Status Execute(std::string_view sql);
  absl::StatusOr<PostgresResult> Query(std::string_view sql,
                                       PostgresParams params = {});
  // BEGIN, `statements`, COMMIT and then `after_commit` (each in a
  // transaction of its own) in one round trip (libpq's pipeline mode): the
  // results of `statements`, then those of `after_commit` up to its first
  // failure (which does not undo the commit); or the first error before the
  // commit (and nothing committed, unless the error is the connection's,
  // lost during COMMIT).
  absl::StatusOr<std::vector<PostgresResult>> Transaction(
      std::span<const PostgresStatement> statements,
      std::span<const PostgresStatement> after_commit = {});
  // COPY ... TO STDOUT (FORMAT binary), visiting every row.
  absl::Status CopyOut(
      std::string_view sql,
      const std::function<absl::Status(const PostgresCopyReader::Row&)>& visit);

  // Waits until a notification arrives on a channel this connection
  // LISTENs on, or `timeout` passes; true when one arrived whose payload is
  // not `ignore` (a sender's own notifications).
  absl::StatusOr<bool> WaitForNotification(std::chrono::milliseconds timeout,
                                           std::string_view ignore = "");

 private:
  PostgresConnection(PostgresAddress address, pg_conn* connection,
                     std::chrono::milliseconds timeout)
      : address_(std::move(address)),
        connection_(connection),
        timeout_(timeout) {}
  // Reconnects when the connection was lost or abandoned, or turns out
  // closed by the database (restarted) before anything is sent on it, and
  // ends the backend of a connection given up on; Unavailable while the
  // database does not answer.
  absl::Status EnsureConnected();
  // Queues one statement with its parameters (binary results); false when
  // libpq cannot.
  bool SendQuery(const std::string& sql, const PostgresParams& params);
  // Sends what libpq holds and, with `for_result`, waits until a result
  // can be read without blocking; Unavailable (the connection abandoned)
  // when the database is silent for timeout_ or the connection fails.
  absl::Status Await(bool for_result, std::string_view what);
  // Waits up to timeout_ for `events` on the socket and reads what came;
  // Unavailable (the connection abandoned) when nothing did.
  absl::Status Wait(short events, std::string_view what);
  // Every result of what was sent, in order, each checked: the first
  // error, or the results.
  absl::StatusOr<std::vector<PostgresResult>> Collect(std::string_view sql);
  absl::Status ResultError(pg_result* result, std::string_view sql);
  absl::Status ConnectionError(std::string_view what) const;

  const PostgresAddress address_;
  pg_conn* connection_;
  const std::chrono::milliseconds timeout_;
  // Gives the connection up: the next call reconnects.
  void Abandon();

  bool abandoned_ = false;
  int backend_ = 0;            // the server process of connection_
  std::vector<int> given_up_;  // those of connections given up on, until ended
};

// Runs `body` in one transaction on `connection`: COMMIT when it returns OK,
// ROLLBACK otherwise. The commit's error is the result's.
absl::Status InPostgresTransaction(PostgresConnection& connection,
                                   const std::function<absl::Status()>& body,
                                   std::string_view begin = "BEGIN");

}  // namespace objmem::storage

#endif  // OBJMEM_STORAGE_POSTGRES_CONNECTION_H_
