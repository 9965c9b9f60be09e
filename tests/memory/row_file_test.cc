#include "memory/row_file.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <limits>
#include <vector>

#include "tests/test_data.h"

namespace objmem {
namespace {

using testing::FileSizeLimit;
using testing::TempDir;

constexpr size_t kWidth = 37;

// Row r's values: distinct per row and column, with the floats a copy
// could alter (-0, a subnormal, NaN's payload) among them.
std::vector<float> RowOf(size_t row) {
  std::vector<float> values(kWidth);
  for (size_t i = 0; i < kWidth; ++i) {
    values[i] = static_cast<float>(row * kWidth + i) + 0.25f;
  }
  values[row % kWidth] = -0.0f;
  values[(row + 1) % kWidth] = std::numeric_limits<float>::denorm_min();
  values[(row + 2) % kWidth] = std::numeric_limits<float>::quiet_NaN();
  return values;
}

bool SameBits(const float* a, const std::vector<float>& b) {
  return std::memcmp(a, b.data(), b.size() * sizeof(float)) == 0;
}

// Rows written in any order read back bit for bit through the mapping,
// also after rows are overwritten from other rows (as a deletion moves the
// last row); the file has no name in its folder; it gives blocks back and
// grows again, with the kept rows intact and the new ones zero.
TEST(RowFileTest, RowsReadBackAsWrittenAndTheFileHasNoName) {
  const TempDir folder;
  absl::StatusOr<std::unique_ptr<RowFile>> made =
      RowFile::Create(folder.path(), kWidth);
  ASSERT_TRUE(made.ok()) << made.status();
  RowFile& file = **made;
  EXPECT_TRUE(std::filesystem::is_empty(folder.path()));
  EXPECT_EQ(file.reserved(), 0u);
  constexpr size_t kRows = 3000;
  ASSERT_TRUE(file.Reserve(kRows).ok());
  EXPECT_EQ(file.reserved(), kRows);
  EXPECT_EQ(file.bytes(), kRows * kWidth * sizeof(float));
  for (size_t row = kRows; row-- > 0;) file.Write(row, RowOf(row));
  for (size_t row = 0; row < kRows; ++row) {
    ASSERT_TRUE(SameBits(file.Row(row), RowOf(row))) << row;
  }
  file.Write(5, {file.Row(kRows - 1), kWidth});
  EXPECT_TRUE(SameBits(file.Row(5), RowOf(kRows - 1)));
  file.Shrink(10);
  EXPECT_EQ(file.reserved(), 10u);
  ASSERT_TRUE(file.Reserve(20).ok());
  EXPECT_TRUE(SameBits(file.Row(9), RowOf(9)));
  EXPECT_TRUE(SameBits(file.Row(15), std::vector<float>(kWidth, 0.0f)));
  EXPECT_TRUE(std::filesystem::is_empty(folder.path()));
}

TEST(RowFileTest, AFolderThatCannotHoldItIsAClearError) {
  const TempDir folder;
  const std::string missing = folder.path() + "/missing";
  absl::StatusOr<std::unique_ptr<RowFile>> made =
      RowFile::Create(missing, kWidth);
  ASSERT_EQ(made.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(made.status().message().find(missing), std::string::npos)
      << made.status();
}

// A disk without room (here a file size limit, which the kernel enforces
// as it does a full disk) refuses the reservation, naming the folder and
// the size; the rows reserved before stay readable and writable, and the
// reservation succeeds once there is room.
TEST(RowFileTest, ADiskWithoutRoomRefusesTheReservation) {
  const TempDir folder;
  std::unique_ptr<RowFile> file = *RowFile::Create(folder.path(), kWidth);
  ASSERT_TRUE(file->Reserve(100).ok());
  for (size_t row = 0; row < 100; ++row) file->Write(row, RowOf(row));
  {
    const FileSizeLimit limit(file->bytes() + 4096);
    const absl::Status refused = file->Reserve(1000);
    ASSERT_EQ(refused.code(), absl::StatusCode::kResourceExhausted) << refused;
    EXPECT_NE(refused.message().find(folder.path()), std::string::npos)
        << refused;
    EXPECT_NE(refused.message().find("1000 rows"), std::string::npos)
        << refused;
    EXPECT_EQ(file->reserved(), 100u);
    EXPECT_EQ(file->bytes(), 100 * kWidth * sizeof(float));
    file->Write(99, RowOf(7));
  }
  EXPECT_TRUE(SameBits(file->Row(99), RowOf(7)));
  EXPECT_TRUE(SameBits(file->Row(98), RowOf(98)));
  EXPECT_TRUE(file->Reserve(1000).ok());
  EXPECT_EQ(file->reserved(), 1000u);
  file->Write(999, RowOf(999));
  EXPECT_TRUE(SameBits(file->Row(999), RowOf(999)));
}

}  // namespace
}  // namespace objmem
