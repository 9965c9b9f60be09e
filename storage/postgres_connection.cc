#include "storage/postgres_connection.h"

#include <endian.h>
#include <libpq-fe.h>
#include <poll.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstring>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"

namespace objmem::storage {
namespace {

// COPY's binary signature, flags and header extension length.
constexpr std::string_view kCopySignature("PGCOPY\n\377\r\n\0", 11);
constexpr size_t kCopyHeaderBytes = 11 + 4 + 4;

uint16_t Load16(const char* p) {
  uint16_t v;
  std::memcpy(&v, p, 2);
  return be16toh(v);
}
uint32_t Load32(const char* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);
  return be32toh(v);
}
uint64_t Load64(const char* p) {
  uint64_t v;
  std::memcpy(&v, p, 8);
  return be64toh(v);
}
std::string Trimmed(const char* message) {
  std::string text = message == nullptr ? "" : message;
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) {
    text.pop_back();
  }
  return text;
}

}  // namespace

absl::StatusOr<PostgresAddress> ParsePostgresUri(const std::string& uri) {
  char* error = nullptr;
  PQconninfoOption* options = PQconninfoParse(uri.c_str(), &error);
  if (options == nullptr) {
    const std::string reason = Trimmed(error);
    PQfreemem(error);
    return absl::InvalidArgumentError(
        absl::StrCat("'", uri.substr(0, uri.find('@')),
                     "...' is not a PostgreSQL connection URI: ", reason));
  }
  std::string user, host, port, dbname;
  for (PQconninfoOption* option = options; option->keyword != nullptr;
       ++option) {
    if (option->val == nullptr) continue;
    const std::string_view keyword = option->keyword;
    if (keyword == "user") user = option->val;
    if (keyword == "host" || (keyword == "hostaddr" && host.empty())) {
      host = option->val;
    }
    if (keyword == "port") port = option->val;
    if (keyword == "dbname") dbname = option->val;
  }
  PQconninfoFree(options);
  const std::vector<std::string> parts = absl::StrSplit(port, ',');
  for (const std::string& part : parts) {
    int number = 0;
    if (!port.empty() &&
        (!absl::SimpleAtoi(part, &number) || number < 1 || number > 65535)) {
      return absl::InvalidArgumentError(absl::StrCat(
          "the URI names port '", port, "'; a port is 1 to 65535"));
    }
  }
  if (uri.rfind("postgresql://", 0) != 0 && uri.rfind("postgres://", 0) != 0) {
    return absl::InvalidArgumentError(
        "the URI must be a postgresql:// URI, such as "
        "postgresql://objmem@db.example:5432/objmem");
  }
  PostgresAddress address;
  address.uri = uri;
  address.display =
      absl::StrCat("postgresql://", user.empty() ? "" : user + "@",
                   host.empty() ? "localhost" : host, port.empty() ? "" : ":",
                   port, "/", dbname);
  return address;
}

absl::StatusOr<int64_t> DecodePostgresInt(std::string_view bytes) {
  switch (bytes.size()) {
    case 2:
      return static_cast<int16_t>(Load16(bytes.data()));
    case 4:
      return static_cast<int32_t>(Load32(bytes.data()));
    case 8:
      return static_cast<int64_t>(Load64(bytes.data()));
    default:
      return absl::FailedPreconditionError(
          absl::StrCat("an integer of ", bytes.size(),
                       " bytes; PostgreSQL's are 2, 4 or 8"));
  }
}

void PostgresResultFree::operator()(pg_result* result) const {
  PQclear(result);
}

int PostgresResult::rows() const { return PQntuples(result_.get()); }

int64_t PostgresResult::affected() const {
  const char* text = PQcmdTuples(result_.get());
  return text == nullptr || *text == '\0' ? 0 : std::strtoll(text, nullptr, 10);
}

bool PostgresResult::IsNull(int row, int column) const {
  return PQgetisnull(result_.get(), row, column) == 1;
}

absl::StatusOr<int64_t> PostgresResult::Int(int row, int column) const {
  if (IsNull(row, column)) {
    return absl::FailedPreconditionError(absl::StrCat(
        "column ", column, " of row ", row, " is NULL, not an integer"));
  }
  absl::StatusOr<int64_t> value = DecodePostgresInt(Bytes(row, column));
  if (!value.ok()) {
    return absl::FailedPreconditionError(absl::StrCat(
        "column ", column, " of row ", row, ": ", value.status().message()));
  }
  return value;
}

absl::StatusOr<double> PostgresResult::Double(int row, int column) const {
  const std::string_view bytes = Bytes(row, column);
  if (IsNull(row, column) || bytes.size() != sizeof(double)) {
    return absl::FailedPreconditionError(
        absl::StrCat("column ", column, " of row ", row,
                     " is not a float8 (NULL, or ", bytes.size(), " bytes)"));
  }
  return std::bit_cast<double>(Load64(bytes.data()));
}

std::string_view PostgresResult::Bytes(int row, int column) const {
  return {PQgetvalue(result_.get(), row, column),
          static_cast<size_t>(PQgetlength(result_.get(), row, column))};
}

PostgresParams& PostgresParams::Int(int64_t value) {
  values_.push_back(absl::StrCat(value));
  formats_.push_back(0);
  return *this;
}

PostgresParams& PostgresParams::Double(double value) {
  values_.push_back(absl::StrFormat("%.17g", value));
  formats_.push_back(0);
  return *this;
}

PostgresParams& PostgresParams::Text(std::string_view value) {
  values_.emplace_back(value);
  formats_.push_back(0);
  return *this;
}

PostgresParams& PostgresParams::Bytes(std::span<const uint8_t> value) {
  values_.emplace_back(reinterpret_cast<const char*>(value.data()),
                       value.size());
  formats_.push_back(1);
  return *this;
}

absl::Status PostgresCopyReader::Feed(
    std::string_view chunk,
    const std::function<absl::Status(const Row&)>& visit) {
  buffer_.erase(0, offset_);
  offset_ = 0;
  buffer_.append(chunk);
  const auto available = [&] { return buffer_.size() - offset_; };
  if (!header_read_) {
    if (available() < kCopyHeaderBytes) return absl::OkStatus();
    if (std::string_view(buffer_).substr(0, kCopySignature.size()) !=
        kCopySignature) {
      return absl::InternalError("COPY output lacks the binary signature");
    }
    const uint32_t extension =
        Load32(buffer_.data() + kCopySignature.size() + 4);
    if (available() < kCopyHeaderBytes + extension) return absl::OkStatus();
    offset_ = kCopyHeaderBytes + extension;
    header_read_ = true;
  }
  Row row;
  while (available() >= 2) {
    const char* start = buffer_.data() + offset_;
    const auto fields = static_cast<int16_t>(Load16(start));
    if (fields == -1) {
      offset_ = buffer_.size();
      return absl::OkStatus();
    }
    if (fields < 0) {
      return absl::InternalError(
          absl::StrCat("COPY output has a row of ", fields, " fields"));
    }
    // Find the row's end before visiting it.
    size_t cursor = offset_ + 2;
    row.clear();
    bool complete = true;
    for (int16_t f = 0; f < fields; ++f) {
      if (buffer_.size() - cursor < 4) {
        complete = false;
        break;
      }
      const auto length = static_cast<int32_t>(Load32(buffer_.data() + cursor));
      cursor += 4;
      if (length == -1) {
        row.emplace_back(std::nullopt);
        continue;
      }
      if (length < 0) {
        return absl::InternalError(
            absl::StrCat("COPY output has a field of length ", length));
      }
      if (buffer_.size() - cursor < static_cast<size_t>(length)) {
        complete = false;
        break;
      }
      row.emplace_back(std::string_view(buffer_.data() + cursor, length));
      cursor += length;
    }
    if (!complete) return absl::OkStatus();
    offset_ = cursor;
    if (absl::Status visited = visit(row); !visited.ok()) return visited;
  }
  return absl::OkStatus();
}

absl::Status PostgresCopyReader::Finish() const {
  if (buffer_.size() != offset_) {
    return absl::FailedPreconditionError("COPY output ended inside a row");
  }
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<PostgresConnection>> PostgresConnection::Connect(
    const PostgresAddress& address, std::chrono::milliseconds timeout) {
  const int64_t whole = std::max<int64_t>(1, (timeout.count() + 999) / 1000);
  const std::string seconds = absl::StrCat(whole);
  // A peer that vanished (its host down, the link cut) is noticed by TCP
  // within the same bound: probes after half of it quiet, each a quarter
  // apart, two unanswered; and sent data unacknowledged for all of it.
  const std::string idle = absl::StrCat(std::max<int64_t>(1, whole / 2));
  const std::string interval = absl::StrCat(std::max<int64_t>(1, whole / 4));
  const std::string user_timeout = absl::StrCat(whole * 1000);
  const char* keywords[] = {"dbname",
                            "connect_timeout",
                            "keepalives",
                            "keepalives_idle",
                            "keepalives_interval",
                            "keepalives_count",
                            "tcp_user_timeout",
                            nullptr};
  const char* values[] = {address.uri.c_str(),  seconds.c_str(),  "1",
                          idle.c_str(),         interval.c_str(), "2",
                          user_timeout.c_str(), nullptr};
  pg_conn* connection = PQconnectdbParams(keywords, values, /*expand=*/1);
  if (connection == nullptr) {
    return absl::ResourceExhaustedError("libpq cannot allocate a connection");
  }
  if (PQstatus(connection) != CONNECTION_OK) {
    absl::Status error = absl::UnavailableError(absl::StrCat(
        "PostgreSQL at ", address.display,
        " does not answer: ", Trimmed(PQerrorMessage(connection))));
    PQfinish(connection);
    return error;
  }
  // Notices (such as "relation already exists, skipping") are not errors.
  PQsetNoticeProcessor(
      connection, [](void*, const char*) {}, nullptr);
  PQsetnonblocking(connection, 1);
  std::unique_ptr<PostgresConnection> opened(
      new PostgresConnection(address, connection, timeout));
  opened->backend_ = PQbackendPID(connection);
  return opened;
}

PostgresConnection::~PostgresConnection() { PQfinish(connection_); }

absl::Status PostgresConnection::EnsureConnected() {
  if (PQstatus(connection_) == CONNECTION_OK && !abandoned_) {
    // A database that restarted closed its end of an idle connection,
    // often after a last message: reading that end up to its close now
    // reconnects before a statement is sent on it.
    pollfd socket{PQsocket(connection_), POLLIN, 0};
    for (int reads = 0; reads < 8 && poll(&socket, 1, 0) > 0 &&
                        PQconsumeInput(connection_) == 1;
         ++reads) {
    }
    if (PQstatus(connection_) == CONNECTION_OK) return absl::OkStatus();
  }
  PQreset(connection_);  // bounded by connect_timeout
  if (PQstatus(connection_) != CONNECTION_OK) {
    return ConnectionError("reconnecting");
  }
  PQsetnonblocking(connection_, 1);
  abandoned_ = false;
  backend_ = PQbackendPID(connection_);
  if (given_up_.empty()) return absl::OkStatus();
  // What was sent on a connection given up on may still reach its backend
  // (a stalled link that recovers) and commit after its caller heard
  // Unavailable and moved on. Ended, it cannot: whatever it did is done
  // before anything is sent on the new connection.
  absl::StatusOr<PostgresResult> ended = Query(
      "SELECT bool_and(NOT EXISTS (SELECT FROM pg_stat_activity "
      "WHERE pid = p) OR pg_terminate_backend(p, $2)) "
      "FROM unnest($1::integer[]) AS p",
      PostgresParams()
          .Text(absl::StrCat("{", absl::StrJoin(given_up_, ","), "}"))
          .Int(timeout_.count()));
  if (!ended.ok()) return ended.status();
  if (ended->Bytes(0, 0) != std::string_view("\1", 1)) {
    return absl::UnavailableError(absl::StrCat(
        "PostgreSQL at ", address_.display, " still runs backend ",
        absl::StrJoin(given_up_, ", "), " of a connection given up on"));
  }
  given_up_.clear();
  return absl::OkStatus();
}

void PostgresConnection::Abandon() {
  abandoned_ = true;
  if (backend_ != 0 && std::find(given_up_.begin(), given_up_.end(),
                                 backend_) == given_up_.end()) {
    given_up_.push_back(backend_);
  }
}

absl::Status PostgresConnection::ConnectionError(std::string_view what) const {
  return absl::UnavailableError(absl::StrCat(
      "PostgreSQL at ", address_.display, " is unreachable (",
      std::string(what), "): ", Trimmed(PQerrorMessage(connection_))));
}

absl::Status PostgresConnection::Wait(short events, std::string_view what) {
  while (true) {
    pollfd socket{PQsocket(connection_), events, 0};
    const int ready = poll(&socket, 1, static_cast<int>(timeout_.count()));
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) {
      Abandon();
      return absl::UnavailableError(absl::StrCat(
          "PostgreSQL at ", address_.display, " is unreachable (",
          std::string(what), "): no answer in ", timeout_.count(), " ms"));
    }
    if ((socket.revents & (POLLIN | POLLHUP | POLLERR)) != 0 &&
        PQconsumeInput(connection_) != 1) {
      Abandon();
      return ConnectionError(what);
    }
    return absl::OkStatus();
  }
}

absl::Status PostgresConnection::Await(bool for_result, std::string_view what) {
  while (true) {
    const int flushed = PQflush(connection_);  // 0 sent, 1 more to send
    if (flushed < 0) {
      Abandon();
      return ConnectionError(what);
    }
    if (flushed == 0 && (!for_result || PQisBusy(connection_) == 0)) {
      return absl::OkStatus();
    }
    if (absl::Status waited = Wait(
            static_cast<short>(POLLIN | (flushed == 1 ? POLLOUT : 0)), what);
        !waited.ok()) {
      return waited;
    }
  }
}

absl::Status PostgresConnection::ResultError(pg_result* result,
                                             std::string_view sql) {
  const ExecStatusType status = PQresultStatus(result);
  if (status == PGRES_COMMAND_OK || status == PGRES_TUPLES_OK ||
      status == PGRES_COPY_OUT) {
    return absl::OkStatus();
  }
  const char* state_field = PQresultErrorField(result, PG_DIAG_SQLSTATE);
  const std::string state = state_field == nullptr ? "" : state_field;
  const std::string message = Trimmed(PQresultErrorMessage(result));
  const std::string statement(sql.substr(0, 60));
  if (PQstatus(connection_) != CONNECTION_OK || state.rfind("08", 0) == 0 ||
      state.rfind("57P", 0) == 0) {
    return ConnectionError(statement);
  }
  const std::string text =
      absl::StrCat("PostgreSQL at ", address_.display, " refused '", statement,
                   "': ", message, " (SQLSTATE ", state, ")");
  if (state == "53100") return absl::ResourceExhaustedError(text);
  if (state.rfind("23", 0) == 0) return absl::FailedPreconditionError(text);
  return absl::InternalError(text);
}

absl::StatusOr<std::vector<PostgresResult>> PostgresConnection::Collect(
    std::string_view sql) {
  const std::string what(sql.substr(0, 60));
  std::vector<PostgresResult> results;
  absl::Status status;
  while (true) {
    if (absl::Status ready = Await(/*for_result=*/true, what); !ready.ok()) {
      return ready;
    }
    pg_result* raw = PQgetResult(connection_);
    if (raw == nullptr) break;
    results.emplace_back(raw);
    if (status.ok()) status = ResultError(raw, sql);
    // The rows follow through PQgetCopyData, then the command's result.
    if (PQresultStatus(raw) == PGRES_COPY_OUT) break;
  }
  if (!status.ok()) return status;
  return results;
}

absl::Status PostgresConnection::Execute(std::string_view sql) {
  if (absl::Status connected = EnsureConnected(); !connected.ok()) {
    return connected;
  }
  const std::string statement(sql);
  if (PQsendQuery(connection_, statement.c_str()) != 1) {
    Abandon();
    return ConnectionError(statement.substr(0, 60));
  }
  return Collect(sql).status();
}

bool PostgresConnection::SendQuery(const std::string& sql,
                                   const PostgresParams& params) {
  std::vector<const char*> values;
  std::vector<int> lengths;
  for (const std::string& value : params.values_) {
    values.push_back(value.data());
    lengths.push_back(static_cast<int>(value.size()));
  }
  return PQsendQueryParams(connection_, sql.c_str(),
                           static_cast<int>(values.size()), nullptr,
                           values.data(), lengths.data(),
                           params.formats_.data(), /*resultFormat=*/1) == 1;
}

absl::StatusOr<PostgresResult> PostgresConnection::Query(
    std::string_view sql, PostgresParams params) {
  if (absl::Status connected = EnsureConnected(); !connected.ok()) {
    return connected;
  }
  const std::string statement(sql);
  if (!SendQuery(statement, params)) {
    Abandon();
    return ConnectionError(statement.substr(0, 60));
  }
  absl::StatusOr<std::vector<PostgresResult>> results = Collect(sql);
  if (!results.ok()) return results.status();
  if (results->size() != 1) {
    return absl::InternalError(absl::StrCat("'", statement.substr(0, 60),
                                            "' gave ", results->size(),
                                            " results, not one"));
  }
  return std::move(results->front());
}

absl::StatusOr<std::vector<PostgresResult>> PostgresConnection::Transaction(
    std::span<const PostgresStatement> statements,
    std::span<const PostgresStatement> after_commit) {
  if (absl::Status connected = EnsureConnected(); !connected.ok()) {
    return connected;
  }
  const std::string what =
      statements.empty() ? "COMMIT" : statements.front().sql.substr(0, 60);
  bool sent = PQenterPipelineMode(connection_) == 1 && SendQuery("BEGIN", {});
  for (const PostgresStatement& statement : statements) {
    sent = sent && SendQuery(statement.sql, statement.params);
  }
  sent = sent && SendQuery("COMMIT", {});
  for (const PostgresStatement& statement : after_commit) {
    sent = sent && SendQuery(statement.sql, statement.params);
  }
  sent = sent && PQpipelineSync(connection_) == 1;
  if (!sent) {
    Abandon();
    return ConnectionError(what);
  }
  // Each query's results end with a null; the pipeline ends with its sync.
  // After an error the server skips the rest (PIPELINE_ABORTED), COMMIT too.
  std::vector<PostgresResult> results;
  absl::Status status;
  bool after_failed = false;
  const size_t commit = statements.size() + 1;
  size_t query = 0;  // 0: BEGIN, the statements, COMMIT, after_commit
  while (true) {
    if (absl::Status ready = Await(/*for_result=*/true, what); !ready.ok()) {
      return ready;
    }
    pg_result* raw = PQgetResult(connection_);
    if (raw == nullptr) {
      ++query;
      continue;
    }
    PostgresResult result(raw);
    const ExecStatusType kind = PQresultStatus(raw);
    if (kind == PGRES_PIPELINE_SYNC) break;
    if (kind == PGRES_PIPELINE_ABORTED) continue;
    if (query > commit) {
      after_failed =
          after_failed || !status.ok() ||
          !ResultError(raw, after_commit[query - commit - 1].sql).ok();
      if (!after_failed) results.push_back(std::move(result));
      continue;
    }
    const std::string_view sql =
        query == 0        ? std::string_view("BEGIN")
        : query == commit ? std::string_view("COMMIT")
                          : std::string_view(statements[query - 1].sql);
    if (status.ok()) status = ResultError(raw, sql);
    if (query != 0 && query != commit) results.push_back(std::move(result));
  }
  PQexitPipelineMode(connection_);
  if (!status.ok()) {
    // A statement failed: the transaction is still open, aborted.
    if (PQtransactionStatus(connection_) != PQTRANS_IDLE) {
      Execute("ROLLBACK").IgnoreError();
    }
    return status;
  }
  return results;
}

absl::Status PostgresConnection::CopyOut(
    std::string_view sql,
    const std::function<absl::Status(const PostgresCopyReader::Row&)>& visit) {
  if (absl::Status started = Execute(sql); !started.ok()) return started;
  const std::string what(sql.substr(0, 60));
  PostgresCopyReader reader;
  absl::Status status;
  while (true) {
    char* chunk = nullptr;
    const int length = PQgetCopyData(connection_, &chunk, /*async=*/1);
    if (length == 0) {  // nothing yet: wait for more rows, bounded
      if (absl::Status waited = Wait(POLLIN, what); !waited.ok()) {
        return waited;
      }
      continue;
    }
    if (length < 0) break;  // -1: done, -2: failed (reported below)
    if (status.ok()) {
      status = reader.Feed(std::string_view(chunk, length), visit);
    }
    PQfreemem(chunk);
  }
  absl::StatusOr<std::vector<PostgresResult>> done = Collect(sql);
  if (status.ok() && !done.ok()) status = done.status();
  if (status.ok() && PQstatus(connection_) != CONNECTION_OK) {
    status = ConnectionError("COPY");
  }
  return status.ok() ? reader.Finish() : status;
}

absl::StatusOr<bool> PostgresConnection::WaitForNotification(
    std::chrono::milliseconds timeout, std::string_view ignore) {
  if (absl::Status connected = EnsureConnected(); !connected.ok()) {
    return connected;
  }
  const auto drain = [&] {
    bool any = false;
    while (PGnotify* notify = PQnotifies(connection_)) {
      any = any || ignore.empty() || notify->extra != ignore;
      PQfreemem(notify);
    }
    return any;
  };
  if (drain()) return true;
  pollfd socket{PQsocket(connection_), POLLIN, 0};
  const int ready = poll(&socket, 1, static_cast<int>(timeout.count()));
  if (ready <= 0) return false;
  if (PQconsumeInput(connection_) != 1) return ConnectionError("LISTEN");
  return drain();
}

absl::Status InPostgresTransaction(PostgresConnection& connection,
                                   const std::function<absl::Status()>& body,
                                   std::string_view begin) {
  if (absl::Status begun = connection.Execute(begin); !begun.ok()) {
    return begun;
  }
  absl::Status status = body();
  if (!status.ok()) {
    // A lost connection has no transaction left to roll back.
    connection.Execute("ROLLBACK").IgnoreError();
    return status;
  }
  return connection.Execute("COMMIT");
}

}  // namespace objmem::storage
