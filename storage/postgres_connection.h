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
  std::string_view Bytes(int row, int column) const;

 private:
  friend class PostgresConnection;
  std::unique_ptr<pg_result, PostgresResultFree> result_;
};

// Parameters of one query: integers and text as text, bytes as bytea.
class PostgresParams {
 public:
  PostgresParams& Int(int64_t value);
  PostgresParams& Text(std::string_view value);
  PostgresParams& Bytes(std::span<const uint8_t> value);

 private:
  friend class PostgresConnection;
  std::vector<std::string> values_;
  std::vector<int> formats_;  // 0 text, 1 binary
};

// Builds rows in COPY's binary format.
class PostgresCopyWriter {
 public:
  PostgresCopyWriter();
  void BeginRow(int16_t fields);
  void Int64(int64_t value);
  void Int32(int32_t value);
  void Int16(int16_t value);
  void Bytes(std::span<const uint8_t> value);
  // The whole buffer, with its trailer.
  std::string Finish();

 private:
  void Raw16(int16_t value);
  void Length(int32_t value);
  std::string buffer_;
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

// One libpq connection. Not thread-safe: one user at a time.
//
// Errors: a lost or refused connection is Unavailable naming the database
// (the caller may retry: the next call reconnects); a refused statement is
// FailedPrecondition (a constraint) or Internal, naming what failed.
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
  // COPY ... FROM STDIN (FORMAT binary) with `data`.
  absl::Status CopyIn(std::string_view sql, std::string_view data);
  // COPY ... TO STDOUT (FORMAT binary), visiting every row.
  absl::Status CopyOut(
      std::string_view sql,
      const std::function<absl::Status(const PostgresCopyReader::Row&)>& visit);

  // Waits until a notification arrives on a channel this connection
  // LISTENs on, or `timeout` passes; true when one arrived whose payload is
  // not `ignore` (a sender's own notifications).
  absl::StatusOr<bool> WaitForNotification(std::chrono::milliseconds timeout,
                                           std::string_view ignore = "");

  // Reconnects when the connection was lost; Unavailable while the database
  // does not answer.
  absl::Status EnsureConnected();

 private:
  PostgresConnection(PostgresAddress address, pg_conn* connection)
      : address_(std::move(address)), connection_(connection) {}
  // Runs `send`, once more on a fresh connection when the connection was
  // idle and turned out dead; nullptr when it cannot reconnect.
  pg_result* Send(const std::function<pg_result*()>& send);
  absl::Status ResultError(pg_result* result, std::string_view sql);
  absl::Status ConnectionError(std::string_view what) const;

  const PostgresAddress address_;
  pg_conn* connection_;
};

// Runs `body` in one transaction on `connection`: COMMIT when it returns OK,
// ROLLBACK otherwise. The commit's error is the result's.
absl::Status InPostgresTransaction(PostgresConnection& connection,
                                   const std::function<absl::Status()>& body,
                                   std::string_view begin = "BEGIN");

}  // namespace objmem::storage

#endif  // OBJMEM_STORAGE_POSTGRES_CONNECTION_H_
