#include "memory/row_blocks.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

namespace objmem {
namespace {

// Row r's values: r·width + i, so that every value says where it belongs.
std::vector<float> RowOf(size_t r, size_t width) {
  std::vector<float> values(width);
  for (size_t i = 0; i < width; ++i)
    values[i] = static_cast<float>(r * width + i);
  return values;
}

TEST(RowBlocksTest, RowsNeverMoveAsTheyGrowAcrossBlocks) {
  constexpr size_t kWidth = 5, kStride = 8;
  RowBlocks<float> rows(kWidth, kStride);
  // Past every growing block and three of the largest.
  const size_t n = RowBlocks<float>::kFirstBlockRows * 255 +
                   3 * RowBlocks<float>::kMaxBlockRows + 17;
  std::vector<const float*> where;
  for (size_t r = 0; r < n; ++r) {
    const float* row = rows.Append(RowOf(r, kWidth));
    where.push_back(row);
    EXPECT_EQ(reinterpret_cast<uintptr_t>(row) % alignof(float), 0u);
  }
  ASSERT_EQ(rows.size(), n);
  for (size_t r = 0; r < n; ++r) {
    ASSERT_EQ(rows.Row(r), where[r]) << "row " << r << " moved";
    ASSERT_EQ(rows.View(r).size(), kWidth);
    for (size_t i = 0; i < kWidth; ++i) {
      ASSERT_EQ(rows.View(r)[i], static_cast<float>(r * kWidth + i)) << r;
    }
    for (size_t i = kWidth; i < kStride; ++i) ASSERT_EQ(rows.Row(r)[i], 0) << r;
  }
  // Rows that follow each other inside a block are a stride apart.
  EXPECT_EQ(rows.Row(1) - rows.Row(0), static_cast<ptrdiff_t>(kStride));
  EXPECT_GE(rows.bytes(), n * kStride * sizeof(float));
  // At most one block of the largest size is not yet used.
  EXPECT_LE(rows.bytes(),
            (n + RowBlocks<float>::kMaxBlockRows) * kStride * sizeof(float));
}

TEST(RowBlocksTest, RemovingMovesTheLastRowAndFreesEmptiedBlocks) {
  constexpr size_t kWidth = 3;
  RowBlocks<uint8_t> rows(kWidth, 32);
  const size_t n = 20000;
  std::vector<size_t> origin;  // which appended row each row holds now
  for (size_t r = 0; r < n; ++r) {
    const uint8_t values[kWidth] = {static_cast<uint8_t>(r),
                                    static_cast<uint8_t>(r >> 8),
                                    static_cast<uint8_t>(r >> 16)};
    rows.Append(values);
    origin.push_back(r);
  }
  const size_t full = rows.bytes();
  // Remove from the front, the middle and the end, as a memory does.
  for (size_t k = 0; k < n - 10; ++k) {
    const size_t row = (k * 7919) % rows.size();
    rows.RemoveRow(row);
    origin[row] = origin.back();
    origin.pop_back();
  }
  ASSERT_EQ(rows.size(), 10u);
  for (size_t r = 0; r < rows.size(); ++r) {
    const size_t was = origin[r];
    EXPECT_EQ(rows.Row(r)[0], static_cast<uint8_t>(was));
    EXPECT_EQ(rows.Row(r)[1], static_cast<uint8_t>(was >> 8));
    EXPECT_EQ(rows.Row(r)[2], static_cast<uint8_t>(was >> 16));
  }
  // Ten rows keep their block and one spare, far less than 20,000 rows.
  EXPECT_LE(rows.bytes(), 3 * RowBlocks<uint8_t>::kFirstBlockRows * 32);
  EXPECT_LT(rows.bytes(), full / 50);
  // And grow again where they were.
  for (size_t r = 0; r < 1000; ++r) rows.Append({});
  EXPECT_EQ(rows.size(), 1010u);
  EXPECT_EQ(rows.Row(1009)[0], 0);
}

// A permutation with long cycles, two-row swaps and fixed points, over
// rows in several blocks: each row ends where the order puts it, padding
// included, and no row moves in memory.
TEST(RowBlocksTest, PermuteMovesEachRowWhereTheOrderSays) {
  constexpr size_t kWidth = 3, kStride = 4;
  RowBlocks<float> rows(kWidth, kStride);
  const size_t n = 3 * RowBlocks<float>::kMaxBlockRows + 5;
  for (size_t r = 0; r < n; ++r) rows.Append(RowOf(r, kWidth));
  const float* first = rows.Row(0);
  std::vector<uint32_t> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = static_cast<uint32_t>(i);
  std::mt19937 rng(3);
  std::shuffle(order.begin(), order.begin() + n / 2, rng);
  for (size_t i = n / 2; i + 1 < n - 100; i += 2) {
    std::swap(order[i], order[i + 1]);
  }
  rows.Permute(order);
  ASSERT_EQ(rows.size(), n);
  EXPECT_EQ(rows.Row(0), first);
  for (size_t i = 0; i < n; ++i) {
    for (size_t k = 0; k < kWidth; ++k) {
      ASSERT_EQ(rows.Row(i)[k], static_cast<float>(order[i] * kWidth + k))
          << "row " << i;
    }
    ASSERT_EQ(rows.Row(i)[kWidth], 0) << "row " << i;
  }
  ValueBlocks<uint32_t> values;
  for (uint32_t v = 0; v < n; ++v) values.push_back(v * 3);
  values.Permute(order);
  for (size_t i = 0; i < n; ++i) ASSERT_EQ(values[i], order[i] * 3) << i;
  RowBlocks<float> none(0);
  for (size_t r = 0; r < n; ++r) none.Append({});
  none.Permute(order);
  EXPECT_EQ(none.size(), n);
}

TEST(RowBlocksTest, ZeroWidthRowsAreCounted) {
  RowBlocks<float> rows(0);
  for (int r = 0; r < 100; ++r) rows.Append({});
  EXPECT_EQ(rows.size(), 100u);
  EXPECT_TRUE(rows.View(99).empty());
  rows.RemoveRow(3);
  EXPECT_EQ(rows.size(), 99u);
}

TEST(ValueBlocksTest, BehavesAsAnArrayThatMovesTheLastIntoAHole) {
  ValueBlocks<uint64_t> values;
  std::vector<uint64_t> expected;
  // Past the growing blocks, so that values live in full-size blocks too.
  const size_t n = 3 * RowBlocks<uint64_t>::kMaxBlockRows;
  const uint64_t* first = nullptr;
  const uint64_t* middle = nullptr;
  for (uint64_t v = 0; v < n; ++v) {
    values.push_back(v * 7 + 1);
    expected.push_back(v * 7 + 1);
    if (v == n / 2) {
      first = &values[0];
      middle = &values[n / 2];
    }
  }
  for (size_t i = 0; i < 1000; ++i) {
    const size_t row = (i * 7919) % expected.size();
    values.RemoveRow(row);
    expected[row] = expected.back();
    expected.pop_back();
  }
  values[5] = 42;
  expected[5] = 42;
  ASSERT_EQ(values.size(), expected.size());
  for (size_t r = 0; r < expected.size(); ++r) {
    ASSERT_EQ(values[r], expected[r]) << "row " << r;
  }
  // Values never moved while the array grew past them.
  EXPECT_EQ(&values[0], first);
  EXPECT_EQ(&values[n / 2], middle);
  values.clear();
  EXPECT_EQ(values.size(), 0u);
  EXPECT_EQ(values.bytes(), 0u);
  values.push_back(9);
  EXPECT_EQ(values[0], 9u);
}

}  // namespace
}  // namespace objmem
