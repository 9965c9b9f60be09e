#ifndef OBJMEM_MEMORY_BALL_INDEX_H_
#define OBJMEM_MEMORY_BALL_INDEX_H_

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "memory/quantized_l1_index.h"
#include "memory/row_blocks.h"
#include "recognition/recognition_options.h"

namespace objmem {

// One row's descriptors, as the memory stores them.
struct RowValues {
  std::span<const float> shape;
  std::span<const float> color;
};

// The rows of a memory grouped into balls: each ball has a center (a copy
// of one row's descriptors, kept when that row goes) and keeps its members
// sorted by their weighted distance D to it. Where D is a metric, the
// triangle inequality bounds a member x's distance to a query q from below
// by |D(q, center) − D(center, x)|: a search that has k rows nearer than t
// reads only the members whose distance to the center is within t of the
// query's (one binary search), and skips a ball whose members are all
// outside that shell. Where the memory keeps byte indexes of its rows, the
// centers are kept in the same form (center_codes), so that a search can
// bound D(q, center) for every ball from a quarter of the bytes and measure
// it exactly only for the balls it reads.
//
// Upkeep is incremental and bounded by the ball's size, never the memory's:
// a new row joins the ball with the nearest center (one D per ball, then a
// sorted insert); a ball past MaxBallRows() splits in two around its two
// farthest-apart members, each to the nearer (2 D per member); a removed row
// leaves its ball (a search in its ball); an empty ball is dropped. Build
// groups many rows at once by recursive splits, O(n log n) D whatever the
// data (see BuildFrom), for a memory loaded in bulk.
//
// The row numbers are the memory's: a caller that moves a row (the memory
// moves its last row into a hole) says so with Renumber. Rows can be added
// in any order, so that a new index can be grown beside the one in use
// (PerceptualMemory's regrouping); Degraded says when that is worth it.
//
// Not thread-safe on its own: the owning memory's lock guards it.
class BallIndex {
 public:
  // A ball splits when it has more rows than the square root of the
  // index's (and at least kMinSplitRows): then a search reads about as
  // many centers as one ball has members, which balances the two costs.
  // (Balls of half that bound a third fewer members, but read twice the
  // centers' codes, for the same time: BENCHMARKS, issue 25.)
  static constexpr size_t kMinSplitRows = 32;
  size_t MaxBallRows() const;
  // Whether the balls are more than four times as many as the rows need
  // (⌈rows / MaxBallRows()⌉, plus a few): a grown index has one to two
  // times as many (a full ball splits in two), but balls are never merged,
  // so after most rows are deleted each of them holds a few, and a search
  // reads every center.
  bool Degraded() const;

  // Whether D is a metric, so the bounds hold: Manhattan, Euclidean or
  // Gower for the shape and for the colour (a histogram, or a mean colour
  // in RGB or YUV), or the paper's HSV equation for a mean HSV colour (a
  // metric over hues in [0°, 360°] — the memory checks each view's hue).
  static bool Applies(const RecognitionOptions& options);

  // `options` must be valid, and Applies(options). The centers' shapes
  // and colours are also kept as codes of the layout (dimension, step and
  // segments, without coarse codes) of `shape_index` and `color_index`
  // where these are given: the memory's own indexes.
  explicit BallIndex(const RecognitionOptions& options,
                     const QuantizedL1Index* shape_index = nullptr,
                     const QuantizedL1Index* color_index = nullptr);

  // A row's values: valid until the source's next call on the same thread
  // (the memory may rebuild them into a buffer of the thread's).
  using RowSource = std::function<RowValues(uint32_t row)>;

  // Row `row`, not in the index yet, with these values.
  void Add(uint32_t row, const RowSource& rows);
  // Drops row `row`.
  void Remove(uint32_t row);
  // Row `from` is now numbered `to` (a number not in the index).
  void Renumber(uint32_t from, uint32_t to);
  // Rows a and b, both in the index, trade numbers.
  void SwapRows(uint32_t a, uint32_t b);
  // Numbers the rows anew, ball by ball and each ball's members in their
  // order, so that the members a search reads together are neighbouring
  // rows (the memory then keeps them so: PerceptualMemory::EndBulkInsert).
  // The rows must be exactly [0, row_count()). Returns each new number's
  // old one.
  std::vector<uint32_t> NumberInBallOrder();
  // Estimates of D(pivot, rows[i]) into out[i], to group rows by: any
  // measure will do for correctness, since Build measures each row's D to
  // its ball's center exactly in the end; a cheap one (the byte codes'
  // sums) saves D, where reading a row exactly costs (it may be rebuilt).
  // Called on several threads at once.
  using Estimate = std::function<void(
      uint32_t pivot, std::span<const uint32_t> rows, float* out)>;
  // Replaces every ball by a grouping of rows [0, count), grouped by
  // `estimate` when given (D otherwise).
  void Build(size_t count, const RowSource& rows,
             const Estimate& estimate = nullptr);

  struct Member {
    float distance;  // D(center, row), as measured in float
    uint32_t row;
  };
  struct Bound {
    float lower;     // no member of the ball is nearer to the query
    float distance;  // D(query, center), or NaN where only bounds are known
    uint32_t ball;
  };
  // D(query, center of `ball`), measured as the memory measures D.
  float CenterDistance(const RowValues& query, uint32_t ball) const;
  // The bound of `ball` for a query whose D to its center (as measured in
  // float) lies in [low, high]; low == high is that D itself.
  Bound BoundOf(uint32_t ball, float low, float high) const;
  // The members of `bound.ball` that can be within `threshold` of the
  // query, by the triangle inequality (with float rounding's margin);
  // bound.distance must be known.
  std::span<const Member> Within(const Bound& bound, float threshold) const;

  size_t ball_count() const { return balls_.size(); }
  // The centers' values, one row per ball, and their codes where the
  // constructor was given the memory's indexes (null otherwise).
  const RowBlocks<float>& center_shapes() const { return center_shapes_; }
  const RowBlocks<float>& center_colors() const { return center_colors_; }
  const QuantizedL1Index* center_shape_codes() const {
    return center_shape_codes_.get();
  }
  const QuantizedL1Index* center_color_codes() const {
    return center_color_codes_.get();
  }
  // Rows in the index.
  size_t row_count() const { return rows_; }
  // Nearest to the center first.
  std::span<const Member> members(uint32_t ball) const {
    return balls_[ball].members;
  }
  // RAM held by the centers and the member lists.
  size_t bytes() const;

 private:
  struct Ball {
    std::vector<Member> members;
    // A ball whose members cannot be told apart (duplicates) is tried
    // again only at this size.
    size_t split_at = 0;
  };

  // A row's values, kept (a RowSource's last only until its next call).
  struct KeptRow {
    std::vector<float> shape, color;
    RowValues values() const { return {shape, color}; }
  };
  KeptRow Keep(const RowValues& row) const;
  RowValues Center(uint32_t ball) const {
    return {center_shapes_.View(ball), center_colors_.View(ball)};
  }
  float Distance(const RowValues& a, const RowValues& b) const;
  // out[i] = D(members[i].row, row pivot), or `estimate`'s of it when
  // given, over the WorkerPool's threads when there are many (a bulk
  // Build).
  void Measure(uint32_t pivot, std::span<const Member> members,
               const RowSource& rows, const Estimate& estimate,
               float* out) const;
  // Sorts `members` and makes them a ball around `center`.
  void AddBall(const KeptRow& center, std::vector<Member> members);
  // Records the ball's nearest and farthest member distances.
  void Reshell(uint32_t ball);
  void DropBall(uint32_t ball);
  void Split(uint32_t ball, const RowSource& rows);
  // How Halve shares the members between its two pivots.
  enum class SplitRule {
    kNearerPivot,  // each member with the nearer pivot
    kBalanced,     // the half nearer to a than to b with a, the rest with b
  };
  // Two groups around two far-apart members: a, the farthest from the
  // current center, and b, the farthest from a; each group with its
  // members' distances to its pivot.
  struct Halves {
    uint32_t a = 0, b = 0;
    std::vector<Member> near_a, near_b;
  };
  // `members` (with their distances to their current center) in two by
  // `rule`; nullopt when every member is at distance 0 from the center
  // (they cannot be told apart).
  std::optional<Halves> Halve(std::span<const Member> members, SplitRule rule,
                              const RowSource& rows,
                              const Estimate& estimate) const;
  // Rows to group: their distances are to row `center`; splits are
  // balanced once `depth` reaches 0.
  struct Subset {
    std::vector<Member> members;
    uint32_t center = 0;
    int depth = 0;
  };
  // Halves `subset` until each part has at most max_rows members (or
  // cannot be halved), or at most keep_below; appends the parts to `out`.
  void BuildFrom(Subset subset, size_t max_rows, size_t keep_below,
                 const RowSource& rows, const Estimate& estimate,
                 std::vector<Subset>& out) const;
  std::vector<Member>::iterator Find(Ball& ball, uint32_t row);

  const RecognitionOptions options_;
  const size_t shape_size_;
  const size_t color_size_;
  const float rounding_;  // relative error of one float D, generously
  std::vector<Ball> balls_;
  // Per ball, for a search's pass over them: its center's values (blocks
  // that never move, as the memory's rows) and their codes, and its nearest
  // and farthest member distances.
  RowBlocks<float> center_shapes_, center_colors_;
  std::unique_ptr<QuantizedL1Index> center_shape_codes_, center_color_codes_;
  std::vector<float> inner_, outer_;
  // Per row number up to the largest in the index, its ball or kAbsent; a
  // ValueBlocks, since it grows with every Add.
  static constexpr uint32_t kAbsent = UINT32_MAX;
  ValueBlocks<uint32_t> ball_of_row_;
  size_t rows_ = 0;
  // Extends ball_of_row_ with kAbsent to hold `row`; drops the kAbsent
  // entries at its end.
  void Reach(uint32_t row);
  void TrimAbsent();
};

}  // namespace objmem

#endif  // OBJMEM_MEMORY_BALL_INDEX_H_
