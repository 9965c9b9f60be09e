#include "memory/memory_search.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "recognition/color_descriptor.h"
#include "recognition/weighted_distance.h"

namespace objmem {
namespace {

// Members bounded at a time: their sums stay in L1 while their bounds are
// taken.
constexpr size_t kBlockRows = 64;
// A threshold that rules out no row.
constexpr float kNoThreshold = std::numeric_limits<float>::infinity();

// The lower and upper bounds of D from one query to a block of rows.
class RowBounds {
 public:
  RowBounds(const SearchRows& memory, const RecognitionOptions& options)
      : memory_(memory), options_(options), w_(options.color_weight) {
    const bool gower = options.distance == DistanceFunction::kGower;
    if (const QuantizedL1Index* index = memory.shape_index) {
      scale_ = (1 - w_) *
               (gower ? 1.0f / static_cast<float>(index->dimension()) : 1.0f);
      // A float sum of n terms >= 0, in any order, is within n·2^-24 of
      // its exact value (relative); twice that for the exact distances
      // measured later, whichever order their loops add in.
      shape_rounding_ =
          static_cast<float>(index->dimension()) * std::ldexp(1.0f, -23);
    }
    if (const QuantizedL1Index* index = memory.color_index) {
      color_scale_ =
          w_ * (gower ? 1.0f / static_cast<float>(index->dimension()) : 1.0f);
      color_rounding_ =
          static_cast<float>(index->dimension()) * std::ldexp(1.0f, -23);
    }
  }

  // Bounds of rows[i] into lower[i], upper[i] for the n <= kBlockRows rows,
  // except those whose lower bound at some stage already exceeds
  // `threshold` (they cannot be among the nearest): these are dropped from
  // rows, which keeps its order. Returns how many rows are left.
  //
  // The stages, each reading a row's next codes only if the bound so far
  // keeps it: both terms' coarse codes; the shape's full codes, beside the
  // colour's coarse bound; the colour's full codes. The shape's come first
  // because its coarse bound is the looser: of the rows past the coarse
  // codes, its full codes rule out half or more, a colour histogram's a
  // sixth or less, whatever the colour's weight (docs/RESULTS.md).
  size_t Bound(const SearchQuery& query, uint32_t* rows, size_t n,
               float threshold, float* lower, float* upper) const {
    if (memory_.shape_index == nullptr) {
      for (size_t i = 0; i < n; ++i) {
        lower[i] = upper[i] = WeightedDistance(
            query.shape, query.color, Shape(rows[i]), Color(rows[i]), options_);
      }
      return n;
    }
    const QuantizedL1Index& index = *memory_.shape_index;
    const QuantizedL1Index* colors = w_ > 0 ? memory_.color_index : nullptr;
    // Each row's two terms as known so far. A mean colour's is exact; a
    // histogram's is 0 until its codes are read.
    Approximation shape[kBlockRows], color[kBlockRows];
    if (w_ > 0 && colors == nullptr) {
      for (size_t i = 0; i < n; ++i) {
        color[i] = {w_ * ColorDissimilarity(query.color, Color(rows[i]),
                                            options_.color, options_.distance),
                    0};
      }
    }
    // Each stage's lower end bounds D, and a later one need not be the
    // higher (a term's coarse bound can exceed its full one): a row keeps
    // the highest.
    float best_lower[kBlockRows];
    std::fill(best_lower, best_lower + n, -kNoThreshold);
    uint32_t sad[kBlockRows];
    const auto keep_within = [&]() {
      size_t kept = 0;
      for (size_t i = 0; i < n; ++i) {
        const float low = std::max(best_lower[i], Lower(shape[i], color[i]));
        if (low > threshold) continue;
        rows[kept] = rows[i];
        best_lower[kept] = low;
        shape[kept] = shape[i];
        color[kept] = color[i];
        ++kept;
      }
      n = kept;
    };
    // A term's estimates from its full codes, or from its coarse codes: a
    // coarse L1 is at most the values' L1, so that estimate's lower end
    // bounds the term from below (its upper end bounds nothing).
    const auto read_shape = [&](bool coarse) {
      const QuantizedL1Index::Query& codes = query.codes;
      if (coarse) {
        index.CoarseSumsOfAbsoluteDifferences(codes, {rows, n}, sad);
      } else {
        const QuantizedL1Index::Query* one = &codes;
        index.SumsOfAbsoluteDifferences({&one, 1}, {rows, n}, sad);
      }
      for (size_t i = 0; i < n; ++i) {
        shape[i] = ShapeAround(
            index, sad[i],
            coarse ? codes.coarse_error + index.coarse_error(rows[i])
                   : codes.error + index.error(rows[i]));
      }
    };
    const auto read_color = [&](bool coarse) {
      const QuantizedL1Index::Query& codes = query.color_codes;
      if (coarse) {
        colors->CoarseSumsOfAbsoluteDifferences(codes, {rows, n}, sad);
      } else {
        const QuantizedL1Index::Query* one = &codes;
        colors->SumsOfAbsoluteDifferences({&one, 1}, {rows, n}, sad);
      }
      for (size_t i = 0; i < n; ++i) {
        color[i] = ColorAround(
            *colors, sad[i],
            coarse ? codes.coarse_error + colors->coarse_error(rows[i])
                   : codes.error + colors->error(rows[i]));
      }
    };
    if (index.pooled()) {
      read_shape(/*coarse=*/true);
      if (colors != nullptr && colors->pooled()) read_color(/*coarse=*/true);
      keep_within();
    }
    read_shape(/*coarse=*/false);
    if (colors != nullptr) {
      if (index.pooled()) keep_within();  // the stages, with coarse codes
      read_color(/*coarse=*/false);
    }
    for (size_t i = 0; i < n; ++i) {
      const Approximation d = Sum(shape[i], color[i]);
      lower[i] = std::max(best_lower[i], d.center - d.margin);
      upper[i] = d.center + d.margin;
    }
    return n;
  }

 private:
  // A value known within its margin: it is within `margin` of `center`,
  // float rounding included.
  struct Approximation {
    float center = 0, margin = 0;
  };
  // The shape's term from its codes' SAD, within `errors` of its L1 (the
  // codes' errors).
  Approximation ShapeAround(const QuantizedL1Index& index, uint32_t sad,
                            float errors) const {
    const float approximate = index.step() * static_cast<float>(sad);
    return {scale_ * approximate,
            scale_ * (errors * 1.001f + approximate * shape_rounding_)};
  }
  // The colour histogram's term alike.
  Approximation ColorAround(const QuantizedL1Index& colors, uint32_t sad,
                            float errors) const {
    const float center = color_scale_ * colors.step() * static_cast<float>(sad);
    return {center, color_scale_ * errors * 1.001f + center * color_rounding_};
  }
  // D from its two terms' estimates, with the rounding of their sum.
  static Approximation Sum(Approximation shape, Approximation color) {
    const float center = shape.center + color.center;
    return {center, shape.margin + color.margin + 1e-5f * (1 + center)};
  }
  static float Lower(Approximation shape, Approximation color) {
    const Approximation d = Sum(shape, color);
    return d.center - d.margin;
  }

  std::span<const float> Shape(uint32_t row) const {
    return memory_.shapes->View(row);
  }
  std::span<const float> Color(uint32_t row) const {
    return memory_.colors->View(row);
  }

  const SearchRows& memory_;
  const RecognitionOptions& options_;
  const float w_;
  float scale_ = 0, shape_rounding_ = 0;
  float color_scale_ = 0, color_rounding_ = 0;
};

// Row `row`'s exact D from `query`, offered to `results`: the one exact
// measure of both searches.
void MeasureRow(const SearchRows& rows, const RecognitionOptions& options,
                const SearchQuery& query, uint32_t row, TopKResults& results) {
  const RowValues stored = rows.values(row);
  results.Offer(WeightedDistance(query.shape, query.color, stored.shape,
                                 stored.color, options),
                (*rows.ids)[row], row);
}

// A row bounded but not measured: a lower bound of its D.
struct Candidate {
  float lower;
  uint32_t row;
};

// One query's bounding pass over the balls: a row whose upper bound is below
// the threshold is measured and offered to the results at once; every other
// row whose lower bound is within the threshold when it is seen is kept, to
// be measured after the pass if the final threshold still admits it.
class Candidates {
 public:
  // `kept` is the caller's buffer (emptied here), so that a thread's
  // queries reuse one.
  Candidates(const SearchRows& memory, const RecognitionOptions& options,
             const SearchQuery& query, TopKResults& results,
             std::vector<Candidate>& kept)
      : memory_(memory),
        options_(options),
        query_(query),
        results_(results),
        kept_(kept) {
    kept_.clear();
  }

  float threshold() const { return results_.threshold(); }
  size_t measured() const { return measured_; }

  // At most kBlockRows rows.
  void Take(std::span<const uint32_t> rows, const float* lower,
            const float* upper) {
    // A row whose upper bound is below the threshold is nearer than the
    // k-th row measured: its D, measured, takes that row's place. These are
    // measured lowest upper bound first, so that each lowers the threshold
    // as far as it can before the next is looked at: the rest are then
    // often only kept, and most of those are never measured.
    uint8_t nearer[kBlockRows];
    size_t count = 0;
    for (size_t i = 0; i < rows.size(); ++i) {
      if (upper[i] < results_.threshold()) {
        nearer[count++] = static_cast<uint8_t>(i);
      } else if (lower[i] <= results_.threshold()) {
        kept_.push_back(Candidate{lower[i], rows[i]});
      }
    }
    std::sort(nearer, nearer + count, [upper](uint8_t x, uint8_t y) {
      return upper[x] < upper[y] || (upper[x] == upper[y] && x < y);
    });
    for (size_t j = 0; j < count; ++j) {
      const size_t i = nearer[j];
      if (upper[i] < results_.threshold()) {
        Measure(rows[i]);
      } else if (lower[i] <= results_.threshold()) {
        kept_.push_back(Candidate{lower[i], rows[i]});
      }
    }
  }

  // Measures the rows kept whose bound the final threshold admits, lowest
  // bound first: past the k-th distance no row can enter (nor tie: a tie
  // would need a bound at most that distance).
  void Finish() {
    // Only those within the final threshold are sorted: most rows kept on
    // the way are beyond it by now.
    const float threshold = results_.threshold();
    std::erase_if(
        kept_, [threshold](const Candidate& c) { return c.lower > threshold; });
    std::sort(
        kept_.begin(), kept_.end(), [](const Candidate& x, const Candidate& y) {
          return x.lower < y.lower || (x.lower == y.lower && x.row < y.row);
        });
    for (const Candidate& c : kept_) {
      if (c.lower > results_.threshold()) break;
      Measure(c.row);
    }
  }

 private:
  void Measure(uint32_t row) {
    ++measured_;
    MeasureRow(memory_, options_, query_, row, results_);
  }

  const SearchRows& memory_;
  const RecognitionOptions& options_;
  const SearchQuery& query_;
  TopKResults& results_;
  std::vector<Candidate>& kept_;
  size_t measured_ = 0;
};

}  // namespace

void ScanSearch::Search(const SearchQuery& query, const RowFilter& admits,
                        TopKResults& results, SearchStats& stats) const {
  ++stats.queries;
  for (uint32_t row = 0; row < rows_.count; ++row) {
    if (admits && !admits(row)) continue;
    MeasureRow(rows_, options_, query, row, results);
    ++stats.rows_bounded;
    ++stats.rows_measured;
  }
}

void BallSearch::Search(const SearchQuery& query, const RowFilter& admits,
                        TopKResults& results, SearchStats& stats) const {
  const BallIndex& balls = *rows_.balls;
  const RowValues values{query.shape, query.color};
  // Every ball's bound, from its center's codes where there are some (the
  // bounds of D(query, center)) and from D exactly otherwise.
  const SearchRows centers{balls.ball_count(),
                           nullptr,
                           nullptr,
                           balls.center_shape_codes(),
                           balls.center_color_codes(),
                           &balls.center_shapes(),
                           &balls.center_colors(),
                           nullptr};
  const RowBounds center_bounds(centers, options_);
  thread_local std::vector<BallIndex::Bound> order;
  order.clear();
  float lower[kBlockRows], upper[kBlockRows];
  uint32_t block[kBlockRows];
  for (size_t first = 0; first < balls.ball_count(); first += kBlockRows) {
    const size_t n = std::min(kBlockRows, balls.ball_count() - first);
    for (size_t i = 0; i < n; ++i) block[i] = static_cast<uint32_t>(first + i);
    center_bounds.Bound(query, block, n, kNoThreshold, lower, upper);
    for (size_t i = 0; i < n; ++i) {
      order.push_back(balls.BoundOf(block[i], lower[i], upper[i]));
    }
  }
  std::sort(order.begin(), order.end(),
            [](const BallIndex::Bound& x, const BallIndex::Bound& y) {
              return x.lower < y.lower ||
                     (x.lower == y.lower && x.ball < y.ball);
            });

  const RowBounds bounds(rows_, options_);
  thread_local std::vector<Candidate> kept;
  Candidates found(rows_, options_, query, results, kept);
  size_t bounded = 0;
  for (BallIndex::Bound ball : order) {
    // Balls come lowest bound first: once one is beyond the threshold, so
    // are the rest.
    if (ball.lower > found.threshold()) break;
    if (std::isnan(ball.distance)) {
      // Only the ball's bound was known: now its center's D.
      const float d = balls.CenterDistance(values, ball.ball);
      ball = balls.BoundOf(ball.ball, d, d);
      if (ball.lower > found.threshold()) continue;
    }
    const std::span<const BallIndex::Member> members =
        balls.Within(ball, found.threshold());
    for (size_t first = 0; first < members.size(); first += kBlockRows) {
      const size_t end = std::min(members.size(), first + kBlockRows);
      size_t n = 0;
      for (size_t i = first; i < end; ++i) {
        const uint32_t row = members[i].row;
        if (!admits || admits(row)) block[n++] = row;
      }
      bounded += n;
      const size_t kept =
          bounds.Bound(query, block, n, found.threshold(), lower, upper);
      found.Take({block, kept}, lower, upper);
    }
  }
  found.Finish();
  ++stats.queries;
  stats.rows_bounded += bounded;
  stats.rows_measured += found.measured();
}

}  // namespace objmem
