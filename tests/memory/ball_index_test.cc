#include "memory/ball_index.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <random>
#include <set>

#include "recognition/weighted_distance.h"

namespace objmem {
namespace {

// GOOD with 2 bins (12 values) and a 3-value mean colour, Manhattan, w = 0.5:
// rows small enough to hold thousands.
RecognitionOptions Options() {
  RecognitionOptions options;
  options.shape.good.bins = 2;
  options.color.space = ColorSpace::kRgb;
  options.color.model = ColorModel::kPerPoint;
  options.color_weight = 0.5f;
  return options;
}

// The rows a BallIndex is told about, kept by the test as a memory keeps
// them: a hole is filled by the last row.
struct Rows {
  std::vector<std::vector<float>> shape, color;
  BallIndex::RowSource Source() const {
    return [this](uint32_t row) { return RowValues{shape[row], color[row]}; };
  }
};

// Clusters of rows around a few prototypes, and exact duplicates.
void AddRows(Rows& rows, BallIndex* index, size_t count, std::mt19937& rng) {
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::normal_distribution<float> noise(0.0f, 0.01f);
  std::vector<std::vector<float>> prototypes(8, std::vector<float>(15));
  std::mt19937 fixed(3);
  for (auto& p : prototypes) {
    for (float& v : p) v = unit(fixed);
  }
  for (size_t i = 0; i < count; ++i) {
    const size_t row = rows.shape.size();
    if (i % 50 == 49) {
      rows.shape.push_back(rows.shape[row / 2]);
      rows.color.push_back(rows.color[row / 2]);
    } else {
      std::vector<float> v = prototypes[rng() % prototypes.size()];
      for (float& x : v) x += noise(rng);
      rows.shape.emplace_back(v.begin(), v.begin() + 12);
      rows.color.emplace_back(v.begin() + 12, v.end());
    }
    if (index) index->Add(static_cast<uint32_t>(row), rows.Source());
  }
}

// The bound of `ball` for `query`, from its D to the center.
BallIndex::Bound ExactBound(const BallIndex& index, const RowValues& query,
                            uint32_t ball) {
  const float d = index.CenterDistance(query, ball);
  return index.BoundOf(ball, d, d);
}

void RemoveRow(Rows& rows, BallIndex& index, uint32_t row) {
  const uint32_t last = static_cast<uint32_t>(rows.shape.size() - 1);
  index.Remove(row);
  if (row != last) index.Renumber(last, row);
  rows.shape[row] = rows.shape[last];
  rows.color[row] = rows.color[last];
  rows.shape.pop_back();
  rows.color.pop_back();
}

// Every row is in exactly one ball, whose members are sorted by their
// distance to the center; asked from a member's own values (distance 0),
// its ball's bound is at most 0 and Within(bound, 0) holds the member.
void ExpectCovers(const BallIndex& index, const Rows& rows) {
  std::multiset<uint32_t> seen;
  for (uint32_t b = 0; b < index.ball_count(); ++b) {
    const auto members = index.members(b);
    ASSERT_FALSE(members.empty()) << "ball " << b;
    for (size_t i = 0; i < members.size(); ++i) {
      ASSERT_LT(members[i].row, rows.shape.size());
      if (i > 0) {
        ASSERT_LE(members[i - 1].distance, members[i].distance);
      }
      seen.insert(members[i].row);
    }
  }
  ASSERT_EQ(seen.size(), rows.shape.size());
  for (uint32_t row = 0; row < rows.shape.size(); ++row) {
    ASSERT_EQ(seen.count(row), 1u) << "row " << row;
  }
  for (uint32_t b = 0; b < index.ball_count(); ++b) {
    for (const BallIndex::Member& m : index.members(b)) {
      const BallIndex::Bound own =
          ExactBound(index, RowValues{rows.shape[m.row], rows.color[m.row]}, b);
      EXPECT_LE(own.lower, 0.0f) << "row " << m.row << " ball " << b;
      const auto within = index.Within(own, 0.0f);
      EXPECT_TRUE(std::any_of(
          within.begin(), within.end(),
          [&](const BallIndex::Member& x) { return x.row == m.row; }))
          << "row " << m.row << " ball " << b;
    }
  }
}

TEST(BallIndexTest, AppliesToTheMetricDistancesOnly) {
  RecognitionOptions options;
  for (DistanceFunction d : kAllDistanceFunctions) {
    options.distance = d;
    const bool metric = d == DistanceFunction::kManhattan ||
                        d == DistanceFunction::kEuclidean ||
                        d == DistanceFunction::kGower;
    EXPECT_EQ(BallIndex::Applies(options), metric) << DistanceFunctionName(d);
  }
}

// Rows added one at a time split balls past MaxBallRows (√rows); every row
// stays covered through removals (including whole balls emptied) and
// renumbering.
TEST(BallIndexTest, AddSplitRemoveKeepEveryRowCovered) {
  const RecognitionOptions options = Options();
  BallIndex index(options);
  Rows rows;
  std::mt19937 rng(11);
  AddRows(rows, &index, 5000, rng);
  EXPECT_EQ(index.MaxBallRows(), 71u);  // ⌈√5000⌉
  EXPECT_GE(index.ball_count(), 5000 / 71);
  for (uint32_t b = 0; b < index.ball_count(); ++b) {
    // Duplicates (every 50th row copies another) may share a ball past it.
    EXPECT_LE(index.members(b).size(), 2 * index.MaxBallRows()) << b;
  }
  ExpectCovers(index, rows);
  // Remove 70 % of the rows, at random places.
  for (int i = 0; i < 3500; ++i) {
    RemoveRow(rows, index, static_cast<uint32_t>(rng() % rows.shape.size()));
  }
  ExpectCovers(index, rows);
  AddRows(rows, &index, 2000, rng);
  ExpectCovers(index, rows);
  while (!rows.shape.empty()) RemoveRow(rows, index, 0);
  EXPECT_EQ(index.ball_count(), 0u);
}

// A grouping grown beside another takes rows in any order (the memory's
// regrouping adds again a row that a deletion moved below its progress),
// and its degradation is the balls' count against the rows'.
TEST(BallIndexTest, RowsCanBeAddedInAnyOrder) {
  const RecognitionOptions options = Options();
  Rows rows;
  std::mt19937 rng(5);
  AddRows(rows, nullptr, 3000, rng);
  std::vector<uint32_t> order(rows.shape.size());
  for (uint32_t r = 0; r < order.size(); ++r) order[r] = r;
  std::shuffle(order.begin(), order.end(), rng);
  BallIndex index(options);
  for (uint32_t row : order) index.Add(row, rows.Source());
  EXPECT_EQ(index.row_count(), 3000u);
  EXPECT_EQ(index.MaxBallRows(), 55u);  // ⌈√3000⌉
  EXPECT_FALSE(index.Degraded());
  ExpectCovers(index, rows);
  // Remove the last row, then add it again under a lower, free number.
  index.Remove(10);
  index.Renumber(2999, 10);
  rows.shape[10] = rows.shape[2999];
  rows.color[10] = rows.color[2999];
  rows.shape.pop_back();
  rows.color.pop_back();
  ExpectCovers(index, rows);
  // Most rows gone at random: the balls stay, a few rows each.
  while (rows.shape.size() > 150) {
    RemoveRow(rows, index, static_cast<uint32_t>(rng() % rows.shape.size()));
  }
  ExpectCovers(index, rows);
  EXPECT_EQ(index.row_count(), 150u);
  EXPECT_GT(index.ball_count(), 4 * (150 / 32 + 1) + 8);
  EXPECT_TRUE(index.Degraded());
}

// A ball's bound follows its members: once its far members have gone, a
// query near where they were is ruled out by the ball's new outer radius.
TEST(BallIndexTest, TheBoundFollowsTheMembers) {
  const RecognitionOptions options = Options();
  BallIndex index(options);
  Rows rows;
  for (int i = 0; i < 10; ++i) {
    std::vector<float> shape(12, 0.0f);
    shape[0] = i < 5 ? 0.001f * static_cast<float>(i) : 10.0f;
    rows.shape.push_back(shape);
    rows.color.push_back({0, 0, 0});
    index.Add(static_cast<uint32_t>(i), rows.Source());
  }
  ASSERT_EQ(index.ball_count(), 1u);
  std::vector<float> far(12, 0.0f);
  far[0] = 10.0f;
  const std::vector<float> black = {0, 0, 0};
  BallIndex::Bound bound = ExactBound(index, RowValues{far, black}, 0);
  EXPECT_LE(bound.lower, 0.0f);           // its own copies are in the ball
  EXPECT_FLOAT_EQ(bound.distance, 5.0f);  // (1 − w)·10 from row 0
  // Bounds of that D give a bound no higher, and no distance.
  const BallIndex::Bound loose = index.BoundOf(0, 4.0f, 6.0f);
  EXPECT_LE(loose.lower, bound.lower);
  EXPECT_TRUE(std::isnan(loose.distance));
  for (int i = 0; i < 5; ++i) RemoveRow(rows, index, 9 - i);
  bound = ExactBound(index, RowValues{far, black}, 0);
  EXPECT_NEAR(bound.lower, 5.0f - 0.002f, 1e-3f);
  EXPECT_LE(index.BoundOf(0, 4.5f, 5.5f).lower, 4.5f - 0.002f);
  EXPECT_GT(index.BoundOf(0, 4.5f, 5.5f).lower, 4.5f - 0.004f);
  // Within a threshold of 1 of the query, no member is left.
  EXPECT_TRUE(index.Within(bound, 1.0f).empty());
  ExpectCovers(index, rows);
}

// Build groups rows in bulk into balls no larger than MaxBallRows, but
// for duplicates that cannot be told apart, which share balls.
TEST(BallIndexTest, BuildGroupsInBulk) {
  const RecognitionOptions options = Options();
  Rows rows;
  std::mt19937 rng(4);
  AddRows(rows, nullptr, 6000, rng);
  for (int i = 0; i < 3000; ++i) {  // 3,000 copies of one row
    rows.shape.push_back(rows.shape[7]);
    rows.color.push_back(rows.color[7]);
  }
  BallIndex index(options);
  index.Build(rows.shape.size(), rows.Source());
  ExpectCovers(index, rows);
  // A ball past MaxBallRows holds copies only: every member at distance 0
  // from its center.
  size_t copies = 0;
  for (uint32_t b = 0; b < index.ball_count(); ++b) {
    const auto members = index.members(b);
    if (members.size() <= index.MaxBallRows()) continue;
    EXPECT_EQ(members.back().distance, 0.0f) << "ball " << b;
    copies += members.size();
  }
  EXPECT_GT(copies, index.MaxBallRows());  // 3,001 copies cannot all be split
  // It keeps working incrementally afterwards.
  AddRows(rows, &index, 500, rng);
  for (int i = 0; i < 500; ++i)
    RemoveRow(rows, index, static_cast<uint32_t>(i));
  ExpectCovers(index, rows);
}

// Numbered in ball order, each ball's members are consecutive rows, in
// the members' order, and the order returned says where each came from:
// the rows, moved so, are still covered, and the index keeps working.
TEST(BallIndexTest, NumberInBallOrderMakesEachBallConsecutiveRows) {
  const RecognitionOptions options = Options();
  Rows rows;
  std::mt19937 rng(8);
  AddRows(rows, nullptr, 5000, rng);
  BallIndex index(options);
  index.Build(rows.shape.size(), rows.Source());
  std::vector<std::vector<float>> distances;
  for (uint32_t b = 0; b < index.ball_count(); ++b) {
    distances.emplace_back();
    for (const auto& m : index.members(b)) distances[b].push_back(m.distance);
  }
  const std::vector<uint32_t> order = index.NumberInBallOrder();
  ASSERT_EQ(order.size(), rows.shape.size());
  ASSERT_EQ(std::set<uint32_t>(order.begin(), order.end()).size(),
            order.size());
  uint32_t next = 0;
  for (uint32_t b = 0; b < index.ball_count(); ++b) {
    const auto members = index.members(b);
    ASSERT_EQ(members.size(), distances[b].size());
    for (size_t i = 0; i < members.size(); ++i) {
      EXPECT_EQ(members[i].row, next++) << "ball " << b;
      EXPECT_EQ(members[i].distance, distances[b][i]) << "ball " << b;
    }
  }
  Rows moved;
  for (const uint32_t from : order) {
    moved.shape.push_back(rows.shape[from]);
    moved.color.push_back(rows.color[from]);
  }
  ExpectCovers(index, moved);
  AddRows(moved, &index, 300, rng);
  for (uint32_t row = 0; row < 300; ++row) RemoveRow(moved, index, row * 7);
  ExpectCovers(index, moved);
}

// A Build grouped by estimates (here a poor one: how far apart the rows'
// numbers are, with a lot of ties) still makes balls whose every member
// is at its exact distance from the center, in order, each row once: the
// estimates only choose the groups. Past 16,384 rows, as a bulk load's.
TEST(BallIndexTest, ABuildByEstimatesMeasuresEachMemberExactly) {
  const RecognitionOptions options = Options();
  Rows rows;
  std::mt19937 rng(6);
  AddRows(rows, nullptr, 20000, rng);
  BallIndex index(options);
  std::atomic<size_t> estimated{0};
  index.Build(rows.shape.size(), rows.Source(),
              [&](uint32_t pivot, std::span<const uint32_t> of, float* out) {
                for (size_t i = 0; i < of.size(); ++i) {
                  out[i] = static_cast<float>(
                      (std::max(pivot, of[i]) - std::min(pivot, of[i])) / 64);
                }
                estimated += of.size();
              });
  EXPECT_GE(estimated.load(), 2 * rows.shape.size());
  ExpectCovers(index, rows);
  for (uint32_t b = 0; b < index.ball_count(); ++b) {
    EXPECT_LE(index.members(b).size(), index.MaxBallRows()) << "ball " << b;
  }
}

// Past 16,384 rows the pieces of a Build are grouped on every core at once;
// the balls are the same, in the same order, every time.
TEST(BallIndexTest, ABuildOfManyPiecesIsWholeAndTheSameEachTime) {
  const RecognitionOptions options = Options();
  Rows rows;
  std::mt19937 rng(5);
  AddRows(rows, nullptr, 40000, rng);
  BallIndex index(options), again(options);
  index.Build(rows.shape.size(), rows.Source());
  again.Build(rows.shape.size(), rows.Source());
  ExpectCovers(index, rows);
  ASSERT_EQ(index.ball_count(), again.ball_count());
  for (uint32_t b = 0; b < index.ball_count(); ++b) {
    const auto x = index.members(b), y = again.members(b);
    ASSERT_EQ(x.size(), y.size()) << "ball " << b;
    for (size_t i = 0; i < x.size(); ++i) {
      ASSERT_EQ(x[i].row, y[i].row) << "ball " << b;
      ASSERT_EQ(x[i].distance, y[i].distance) << "ball " << b;
    }
  }
}

}  // namespace
}  // namespace objmem
