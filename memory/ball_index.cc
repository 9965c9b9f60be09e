#include "memory/ball_index.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "memory/worker_pool.h"
#include "recognition/weighted_distance.h"

namespace objmem {
namespace {

// Above this many rows the distances of one pass are spread over the
// WorkerPool (a bulk Build); a ball's upkeep stays on the writer's thread.
constexpr size_t kParallelRows = 16384;
constexpr size_t kChunk = 4096;

bool IsMetricDistance(DistanceFunction function) {
  return function == DistanceFunction::kManhattan ||
         function == DistanceFunction::kEuclidean ||
         function == DistanceFunction::kGower;
}

// An index of `index`'s layout for the centers, or null.
std::unique_ptr<QuantizedL1Index> CodesLike(const QuantizedL1Index* index) {
  if (index == nullptr) return nullptr;
  return std::make_unique<QuantizedL1Index>(index->dimension(), index->step(),
                                            index->segments());
}

}  // namespace

bool BallIndex::Applies(const RecognitionOptions& options) {
  // The HSV equation is its own metric; every other colour term uses the
  // distance function, as the shape does.
  return IsMetricDistance(options.distance);
}

BallIndex::BallIndex(const RecognitionOptions& options,
                     const QuantizedL1Index* shape_index,
                     const QuantizedL1Index* color_index)
    : options_(options),
      shape_size_(static_cast<size_t>(ShapeDescriptorSize(options.shape))),
      color_size_(static_cast<size_t>(ColorDescriptorSize(options.color))),
      // A float sum of n terms >= 0 is within n·2^-24 of its exact value
      // (relative); four such errors meet in one bound (the query's D to
      // the center, the radius, the member's D measured later, and the
      // weighting), with room to spare.
      rounding_(8 * static_cast<float>(shape_size_ + color_size_ + 4) *
                    std::ldexp(1.0f, -24) +
                1e-6f),
      center_shapes_(shape_size_),
      center_colors_(color_size_),
      center_shape_codes_(CodesLike(shape_index)),
      center_color_codes_(CodesLike(color_index)) {}

BallIndex::KeptRow BallIndex::Keep(const RowValues& row) const {
  const std::span<const float> color =
      row.color.first(std::min(color_size_, row.color.size()));
  return KeptRow{std::vector<float>(row.shape.begin(), row.shape.end()),
                 std::vector<float>(color.begin(), color.end())};
}

float BallIndex::Distance(const RowValues& a, const RowValues& b) const {
  return WeightedDistance(a.shape, a.color.first(color_size_), b.shape,
                          b.color.first(color_size_), options_);
}

size_t BallIndex::MaxBallRows() const {
  const auto root =
      static_cast<size_t>(std::ceil(std::sqrt(static_cast<double>(rows_))));
  return std::max(kMinSplitRows, root);
}

bool BallIndex::Degraded() const {
  const size_t max_rows = MaxBallRows();
  const size_t needed = (rows_ + max_rows - 1) / max_rows;
  return balls_.size() > 4 * needed + 8;
}

void BallIndex::Reach(uint32_t row) {
  while (ball_of_row_.size() <= row) ball_of_row_.push_back(kAbsent);
}

void BallIndex::TrimAbsent() {
  while (ball_of_row_.size() > 0 &&
         ball_of_row_[ball_of_row_.size() - 1] == kAbsent) {
    ball_of_row_.RemoveRow(ball_of_row_.size() - 1);
  }
}

void BallIndex::AddBall(const KeptRow& center, std::vector<Member> members) {
  std::sort(members.begin(), members.end(),
            [](const Member& x, const Member& y) {
              return x.distance < y.distance ||
                     (x.distance == y.distance && x.row < y.row);
            });
  const uint32_t ball = static_cast<uint32_t>(balls_.size());
  for (const Member& m : members) ball_of_row_[m.row] = ball;
  balls_.push_back(Ball{std::move(members)});
  center_shapes_.Append(center.shape);
  center_colors_.Append(center.color);
  if (center_shape_codes_) {
    center_shape_codes_->Grow(1);
    center_shape_codes_->Set(ball, center.shape);
  }
  if (center_color_codes_) {
    center_color_codes_->Grow(1);
    center_color_codes_->Set(ball, center.color);
  }
  inner_.push_back(0);
  outer_.push_back(0);
  Reshell(ball);
}

void BallIndex::Reshell(uint32_t ball) {
  inner_[ball] = balls_[ball].members.front().distance;
  outer_[ball] = balls_[ball].members.back().distance;
}

void BallIndex::DropBall(uint32_t ball) {
  const uint32_t last = static_cast<uint32_t>(balls_.size() - 1);
  if (ball != last) {
    balls_[ball] = std::move(balls_[last]);
    for (const Member& m : balls_[ball].members) ball_of_row_[m.row] = ball;
    inner_[ball] = inner_[last];
    outer_[ball] = outer_[last];
  }
  balls_.pop_back();
  center_shapes_.RemoveRow(ball);
  center_colors_.RemoveRow(ball);
  if (center_shape_codes_) center_shape_codes_->RemoveRow(ball);
  if (center_color_codes_) center_color_codes_->RemoveRow(ball);
  inner_.pop_back();
  outer_.pop_back();
}

std::vector<BallIndex::Member>::iterator BallIndex::Find(Ball& ball,
                                                         uint32_t row) {
  return std::find_if(ball.members.begin(), ball.members.end(),
                      [row](const Member& m) { return m.row == row; });
}

void BallIndex::Add(uint32_t row, const RowSource& rows) {
  const RowValues values = rows(row);
  Reach(row);
  ++rows_;
  if (balls_.empty()) {
    AddBall(Keep(values), {Member{0, row}});
    return;
  }
  uint32_t nearest = 0;
  float distance = Distance(values, Center(0));
  for (uint32_t b = 1; b < balls_.size(); ++b) {
    const float d = Distance(values, Center(b));
    if (d < distance) {
      distance = d;
      nearest = b;
    }
  }
  Ball& ball = balls_[nearest];
  ball_of_row_[row] = nearest;
  // Among members at the same distance, by row, as AddBall sorts them.
  const Member member{distance, row};
  ball.members.insert(
      std::upper_bound(ball.members.begin(), ball.members.end(), member,
                       [](const Member& x, const Member& y) {
                         return x.distance < y.distance ||
                                (x.distance == y.distance && x.row < y.row);
                       }),
      member);
  Reshell(nearest);
  if (ball.members.size() > MaxBallRows() &&
      ball.members.size() >= ball.split_at) {
    Split(nearest, rows);
  }
}

void BallIndex::Remove(uint32_t row) {
  const uint32_t ball_number = ball_of_row_[row];
  Ball& ball = balls_[ball_number];
  ball.members.erase(Find(ball, row));
  ball_of_row_[row] = kAbsent;
  --rows_;
  TrimAbsent();
  if (ball.members.empty()) {
    DropBall(ball_number);
  } else {
    Reshell(ball_number);
  }
}

void BallIndex::Renumber(uint32_t from, uint32_t to) {
  Reach(to);
  ball_of_row_[to] = ball_of_row_[from];
  ball_of_row_[from] = kAbsent;
  Ball& ball = balls_[ball_of_row_[to]];
  Find(ball, from)->row = to;
  TrimAbsent();
}

void BallIndex::SwapRows(uint32_t a, uint32_t b) {
  if (a == b) return;
  const uint32_t ball_a = ball_of_row_[a];
  const uint32_t ball_b = ball_of_row_[b];
  Member& member_a = *Find(balls_[ball_a], a);
  Member& member_b = *Find(balls_[ball_b], b);
  member_a.row = b;
  member_b.row = a;
  ball_of_row_[a] = ball_b;
  ball_of_row_[b] = ball_a;
}

std::vector<uint32_t> BallIndex::NumberInBallOrder() {
  std::vector<uint32_t> order;
  order.reserve(rows_);
  for (uint32_t b = 0; b < balls_.size(); ++b) {
    for (Member& m : balls_[b].members) {
      order.push_back(m.row);
      m.row = static_cast<uint32_t>(order.size() - 1);
      ball_of_row_[m.row] = b;
    }
  }
  return order;
}

void BallIndex::Measure(uint32_t pivot, std::span<const Member> members,
                        const RowSource& rows, const Estimate& estimate,
                        float* out) const {
  const size_t n = members.size();
  const KeptRow center = estimate ? KeptRow() : Keep(rows(pivot));
  const auto chunk = [&](size_t c) {
    const size_t first = c * kChunk, end = std::min(n, first + kChunk);
    if (estimate) {
      std::vector<uint32_t> of(end - first);
      for (size_t i = first; i < end; ++i) of[i - first] = members[i].row;
      estimate(pivot, of, out + first);
      return;
    }
    for (size_t i = first; i < end; ++i) {
      out[i] = Distance(rows(members[i].row), center.values());
    }
  };
  if (n > kParallelRows) {
    WorkerPool::Shared().ParallelFor((n + kChunk - 1) / kChunk, chunk);
  } else {
    for (size_t c = 0; c * kChunk < n; ++c) chunk(c);
  }
}

std::optional<BallIndex::Halves> BallIndex::Halve(
    std::span<const Member> members, SplitRule rule, const RowSource& rows,
    const Estimate& estimate) const {
  const size_t n = members.size();
  std::vector<float> from_a(n), from_b(n);
  const auto measure = [&](uint32_t pivot, std::vector<float>& out) {
    Measure(pivot, members, rows, estimate, out.data());
  };
  // a: the member farthest from the current center (their distances are
  // known); b: the farthest from a.
  const auto farthest = std::max_element(
      members.begin(), members.end(),
      [](const Member& x, const Member& y) { return x.distance < y.distance; });
  if (!(farthest->distance > 0)) return std::nullopt;
  Halves halves;
  halves.a = farthest->row;
  measure(halves.a, from_a);
  halves.b = members[static_cast<size_t>(
                         std::max_element(from_a.begin(), from_a.end()) -
                         from_a.begin())]
                 .row;
  measure(halves.b, from_b);
  // Each member goes with the nearer pivot; or, balanced, the half nearer
  // to a than to b (by from_a − from_b) goes with a.
  std::vector<bool> with_a(n);
  if (rule == SplitRule::kNearerPivot) {
    for (size_t k = 0; k < n; ++k) with_a[k] = from_a[k] <= from_b[k];
  } else {
    std::vector<size_t> order(n);
    for (size_t k = 0; k < n; ++k) order[k] = k;
    const auto middle = order.begin() + static_cast<std::ptrdiff_t>(n / 2);
    std::nth_element(
        order.begin(), middle, order.end(), [&](size_t x, size_t y) {
          const float dx = from_a[x] - from_b[x], dy = from_a[y] - from_b[y];
          return dx < dy || (dx == dy && x < y);
        });
    for (auto k = order.begin(); k != middle; ++k) with_a[*k] = true;
  }
  for (size_t k = 0; k < n; ++k) {
    if (with_a[k]) {
      halves.near_a.push_back(Member{from_a[k], members[k].row});
    } else {
      halves.near_b.push_back(Member{from_b[k], members[k].row});
    }
  }
  return halves;
}

void BallIndex::Split(uint32_t ball_number, const RowSource& rows) {
  Ball& ball = balls_[ball_number];
  std::optional<Halves> halves =
      Halve(ball.members, SplitRule::kNearerPivot, rows, nullptr);
  if (!halves) {
    ball.split_at = 2 * ball.members.size();
    return;
  }
  DropBall(ball_number);
  AddBall(Keep(rows(halves->a)), std::move(halves->near_a));
  AddBall(Keep(rows(halves->b)), std::move(halves->near_b));
}

void BallIndex::BuildFrom(Subset subset, size_t max_rows, size_t keep_below,
                          const RowSource& rows, const Estimate& estimate,
                          std::vector<Subset>& out) const {
  if (subset.members.size() > max_rows && subset.members.size() > keep_below) {
    // Splits to the nearer pivot isolate outliers in small balls, which
    // prunes well; past a depth that balanced splits would not need (many
    // equidistant rows, peeled off a few at a time), the splits are
    // balanced, so that Build stays O(n log n).
    std::optional<Halves> halves = Halve(
        subset.members,
        subset.depth <= 0 ? SplitRule::kBalanced : SplitRule::kNearerPivot,
        rows, estimate);
    if (halves) {
      subset.members = {};
      BuildFrom({std::move(halves->near_a), halves->a, subset.depth - 1},
                max_rows, keep_below, rows, estimate, out);
      BuildFrom({std::move(halves->near_b), halves->b, subset.depth - 1},
                max_rows, keep_below, rows, estimate, out);
      return;
    }
  }
  out.push_back(std::move(subset));
}

void BallIndex::Build(size_t count, const RowSource& rows,
                      const Estimate& estimate) {
  balls_.clear();
  center_shapes_ = RowBlocks<float>(shape_size_);
  center_colors_ = RowBlocks<float>(color_size_);
  center_shape_codes_ = CodesLike(center_shape_codes_.get());
  center_color_codes_ = CodesLike(center_color_codes_.get());
  inner_.clear();
  outer_.clear();
  ball_of_row_.clear();
  for (size_t row = 0; row < count; ++row) ball_of_row_.push_back(0);
  rows_ = count;
  if (count == 0) return;
  // The first row is the first center; its members' distances to it.
  std::vector<Member> all(count);
  for (size_t row = 0; row < count; ++row) {
    all[row] = Member{0, static_cast<uint32_t>(row)};
  }
  std::vector<float> distances(count);
  Measure(0, all, rows, estimate, distances.data());
  for (size_t row = 0; row < count; ++row) all[row].distance = distances[row];
  const size_t max_rows = MaxBallRows();
  const int depth = 8 + 2 * static_cast<int>(std::ceil(std::log2(
                                1.0 + static_cast<double>(count) /
                                          static_cast<double>(max_rows))));
  // The large subsets are halved one at a time, each halving's distances
  // (or estimates) over the WorkerPool; then the pieces are grouped each on
  // one thread, all at once, and each group's members measured exactly to
  // its center where estimates grouped them. The balls come in the order
  // one thread would make them.
  std::vector<Subset> pieces;
  BuildFrom({std::move(all), 0, depth}, max_rows, kParallelRows, rows, estimate,
            pieces);
  std::vector<std::vector<Subset>> groups(pieces.size());
  WorkerPool::Shared().ParallelFor(pieces.size(), [&](size_t i) {
    BuildFrom(std::move(pieces[i]), max_rows, 0, rows, estimate, groups[i]);
    if (!estimate) return;
    for (Subset& group : groups[i]) {
      // A piece is below kParallelRows: Measure stays on this thread.
      std::vector<float> exact(group.members.size());
      Measure(group.center, group.members, rows, nullptr, exact.data());
      for (size_t m = 0; m < exact.size(); ++m) {
        group.members[m].distance = exact[m];
      }
    }
  });
  for (std::vector<Subset>& piece : groups) {
    for (Subset& group : piece) {
      AddBall(Keep(rows(group.center)), std::move(group.members));
    }
  }
}

float BallIndex::CenterDistance(const RowValues& query, uint32_t ball) const {
  return Distance(query, Center(ball));
}

BallIndex::Bound BallIndex::BoundOf(uint32_t ball, float low,
                                    float high) const {
  const float inner = inner_[ball], outer = outer_[ball];
  // The shell between the nearest and the farthest member: a member x has
  // D(q, x) >= D(q, c) − outer >= low − outer, and D(q, x) >= inner −
  // D(q, c) >= inner − high.
  const float lower = std::max(low - outer - (low + outer) * rounding_,
                               inner - high - (high + inner) * rounding_);
  return Bound{
      lower, low == high ? low : std::numeric_limits<float>::quiet_NaN(), ball};
}

std::span<const BallIndex::Member> BallIndex::Within(const Bound& bound,
                                                     float threshold) const {
  // |d − x| − (d + x)·ρ <= t, for d = D(query, center), x = D(center,
  // member), t the threshold: x in [(d(1 − ρ) − t) / (1 + ρ),
  // (t + d(1 + ρ)) / (1 − ρ)].
  const std::vector<Member>& members = balls_[bound.ball].members;
  const float d = bound.distance, rho = rounding_;
  const float low = (d * (1 - rho) - threshold) / (1 + rho);
  const float high = (threshold + d * (1 + rho)) / (1 - rho);
  const auto less = [](const Member& m, float x) { return m.distance < x; };
  const auto first =
      std::lower_bound(members.begin(), members.end(), low, less);
  const auto last =
      std::upper_bound(first, members.end(), high,
                       [](float x, const Member& m) { return x < m.distance; });
  return {first, last};
}

size_t BallIndex::bytes() const {
  size_t bytes = ball_of_row_.bytes() + center_shapes_.bytes() +
                 center_colors_.bytes() +
                 (center_shape_codes_ ? center_shape_codes_->bytes() : 0) +
                 (center_color_codes_ ? center_color_codes_->bytes() : 0) +
                 (inner_.size() + outer_.size()) * sizeof(float);
  for (const Ball& ball : balls_) {
    bytes += ball.members.size() * sizeof(Member) + sizeof(Ball);
  }
  return bytes;
}

}  // namespace objmem
