// PostgresConnection's encodings without a server: COPY's binary format
// (as PostgreSQL writes it) read back whole, in chunks of every size and
// damaged, and
// results decoded from libpq results built in memory (PQmakeEmptyPGresult),
// integers of every width and the widths that are errors.
#include "storage/postgres_connection.h"

#include <gtest/gtest.h>
#include <libpq-fe.h>

#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace objmem::storage {
namespace {

using Row = PostgresCopyReader::Row;

// Rows as owned strings ("<null>" for NULL), for comparisons.
std::vector<std::vector<std::string>> ReadAll(const std::string& data,
                                              size_t chunk,
                                              absl::Status* status) {
  std::vector<std::vector<std::string>> rows;
  PostgresCopyReader reader;
  *status = absl::OkStatus();
  for (size_t i = 0; i < data.size() && status->ok(); i += chunk) {
    *status = reader.Feed(
        std::string_view(data).substr(i, chunk), [&](const Row& row) {
          std::vector<std::string> fields;
          for (const auto& field : row) {
            fields.push_back(field ? std::string(*field) : "<null>");
          }
          rows.push_back(std::move(fields));
          return absl::OkStatus();
        });
  }
  if (status->ok()) *status = reader.Finish();
  return rows;
}

std::string BigEndian(uint64_t value, int bytes) {
  std::string out;
  for (int i = bytes - 1; i >= 0; --i) {
    out.push_back(static_cast<char>((value >> (8 * i)) & 0xff));
  }
  return out;
}

// Two rows of four fields (int8, int4, int2, bytea) in COPY's binary format:
// signature, flags and header extension length, then per row its field
// count and each field's length and big-endian value, then the trailer.
std::string TwoRows() {
  const auto field = [](uint64_t value, int bytes) {
    return BigEndian(bytes, 4) + BigEndian(value, bytes);
  };
  std::string data("PGCOPY\n\377\r\n\0", 11);
  data += std::string(8, '\0');
  data += BigEndian(4, 2) + field(static_cast<uint64_t>(-2), 8) +
          field(70000, 4) + field(static_cast<uint16_t>(-3), 2) +
          BigEndian(3, 4) + std::string("\0\1\377", 3);
  data += BigEndian(4, 2) + field(std::numeric_limits<int64_t>::max(), 8) +
          field(static_cast<uint32_t>(std::numeric_limits<int32_t>::min()), 4) +
          field(7, 2) + BigEndian(0, 4);
  return data + BigEndian(0xffff, 2);
}

TEST(PostgresCopyTest, RowsReadBackInChunksOfEverySize) {
  const std::string data = TwoRows();
  for (size_t chunk = 1; chunk <= data.size(); ++chunk) {
    absl::Status status;
    const auto rows = ReadAll(data, chunk, &status);
    ASSERT_TRUE(status.ok()) << chunk << ": " << status;
    ASSERT_EQ(rows.size(), 2u) << chunk;
    EXPECT_EQ(*DecodePostgresInt(rows[0][0]), -2);
    EXPECT_EQ(*DecodePostgresInt(rows[0][1]), 70000);
    EXPECT_EQ(*DecodePostgresInt(rows[0][2]), -3);
    EXPECT_EQ(rows[0][3], std::string("\0\1\377", 3));
    EXPECT_EQ(*DecodePostgresInt(rows[1][0]),
              std::numeric_limits<int64_t>::max());
    EXPECT_EQ(*DecodePostgresInt(rows[1][1]),
              std::numeric_limits<int32_t>::min());
    EXPECT_EQ(rows[1][3], "");
  }
}

TEST(PostgresCopyTest, NullFieldsAndHeaderExtensionsAreRead) {
  std::string data("PGCOPY\n\377\r\n\0", 11);
  data += BigEndian(0, 4) + BigEndian(3, 4) + "ext";  // a 3-byte extension
  data += BigEndian(2, 2) + BigEndian(0xffffffff, 4) + BigEndian(1, 4) + "x";
  data += BigEndian(0xffff, 2);
  absl::Status status;
  const auto rows = ReadAll(data, 5, &status);
  ASSERT_TRUE(status.ok()) << status;
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"<null>", "x"}));
}

TEST(PostgresCopyTest, DamagedStreamsAreErrors) {
  const std::string good = TwoRows();
  absl::Status status;
  // Not COPY's signature.
  ReadAll("NOTCOPY" + good.substr(7), good.size(), &status);
  EXPECT_EQ(status.code(), absl::StatusCode::kInternal) << status;
  // Cut inside a row.
  ReadAll(good.substr(0, 30), 7, &status);
  EXPECT_EQ(status.code(), absl::StatusCode::kFailedPrecondition) << status;
  // A negative field count other than the trailer's -1.
  std::string fields = good.substr(0, 19) + BigEndian(0xfffe, 2);
  ReadAll(fields, fields.size(), &status);
  EXPECT_EQ(status.code(), absl::StatusCode::kInternal) << status;
  // A field length below -1.
  std::string length =
      good.substr(0, 19) + BigEndian(1, 2) + BigEndian(0xfffffffe, 4);
  ReadAll(length, length.size(), &status);
  EXPECT_EQ(status.code(), absl::StatusCode::kInternal) << status;
}

TEST(PostgresCopyTest, AVisitorsErrorStopsTheRead) {
  PostgresCopyReader reader;
  int visited = 0;
  const absl::Status status = reader.Feed(TwoRows(), [&](const Row&) {
    ++visited;
    return absl::CancelledError("enough");
  });
  EXPECT_EQ(status.code(), absl::StatusCode::kCancelled);
  EXPECT_EQ(visited, 1);
}

TEST(PostgresIntTest, EveryWidthAndSign) {
  EXPECT_EQ(*DecodePostgresInt(BigEndian(0xfffe, 2)), -2);
  EXPECT_EQ(*DecodePostgresInt(BigEndian(0x7fff, 2)), 32767);
  EXPECT_EQ(*DecodePostgresInt(BigEndian(0x80000000, 4)),
            std::numeric_limits<int32_t>::min());
  EXPECT_EQ(*DecodePostgresInt(BigEndian(0x0102030405060708, 8)),
            0x0102030405060708);
  for (size_t width : {0, 1, 3, 5, 16}) {
    absl::StatusOr<int64_t> odd = DecodePostgresInt(std::string(width, '\1'));
    EXPECT_EQ(odd.status().code(), absl::StatusCode::kFailedPrecondition)
        << width;
  }
}

// A binary-format result with one row of the given values (nullptr: NULL).
PostgresResult ResultOf(const std::vector<const std::string*>& values) {
  pg_result* result = PQmakeEmptyPGresult(nullptr, PGRES_TUPLES_OK);
  static char kNames[][3] = {"c0", "c1", "c2", "c3", "c4", "c5", "c6", "c7"};
  std::vector<PGresAttDesc> columns(values.size());
  for (size_t c = 0; c < values.size(); ++c) {
    columns[c] = PGresAttDesc{};
    columns[c].name = kNames[c];
    columns[c].format = 1;
  }
  PQsetResultAttrs(result, static_cast<int>(columns.size()), columns.data());
  for (size_t c = 0; c < values.size(); ++c) {
    const std::string* v = values[c];
    PQsetvalue(result, 0, static_cast<int>(c),
               v == nullptr ? nullptr : const_cast<char*>(v->data()),
               v == nullptr ? -1 : static_cast<int>(v->size()));
  }
  return PostgresResult(result);
}

TEST(PostgresResultTest, IntegersBytesAndNulls) {
  const std::string int8 = BigEndian(static_cast<uint64_t>(-5), 8);
  const std::string int2 = BigEndian(12, 2);
  const std::string text = "mug";
  const std::string odd = "abc";
  PostgresResult result = ResultOf({&int8, &int2, &text, nullptr, &odd});
  EXPECT_EQ(result.rows(), 1);
  EXPECT_EQ(*result.Int(0, 0), -5);
  EXPECT_EQ(*result.Int(0, 1), 12);
  EXPECT_EQ(result.Bytes(0, 2), "mug");
  EXPECT_FALSE(result.IsNull(0, 2));
  EXPECT_TRUE(result.IsNull(0, 3));
  // A NULL or a 3-byte value is no integer: an error naming the column,
  // never a silent 0.
  absl::StatusOr<int64_t> null = result.Int(0, 3);
  EXPECT_EQ(null.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(null.status().message().find("column 3"), std::string::npos);
  absl::StatusOr<int64_t> three = result.Int(0, 4);
  EXPECT_EQ(three.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(three.status().message().find("column 4"), std::string::npos);
  // Moving hands the result over once (freed by its last owner: LeakSanitizer
  // checks).
  PostgresResult moved = std::move(result);
  EXPECT_EQ(*moved.Int(0, 1), 12);
}

TEST(PostgresUriTest, BadUrisAreNamed) {
  EXPECT_TRUE(ParsePostgresUri("postgresql://objmem@127.0.0.1:5432/m").ok());
  absl::StatusOr<PostgresAddress> address =
      ParsePostgresUri("postgresql://objmem:secret@db:5432/m");
  ASSERT_TRUE(address.ok()) << address.status();
  EXPECT_EQ(address->display, "postgresql://objmem@db:5432/m");
  EXPECT_EQ(ParsePostgresUri("postgresql://h:99999/m").status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ParsePostgresUri("host=db dbname=m").status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace objmem::storage
