#include "memory/candidate_search.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "recognition/color_descriptor.h"
#include "recognition/weighted_distance.h"

namespace objmem {
namespace {

// Members bounded at a time: their sums stay in L1 while their bounds are
// taken.
constexpr size_t kBlockRows = 64;

// The lower and upper bounds of D from one query to a block of rows.
class RowBounds {
 public:
  RowBounds(const CandidateRows& memory, const RecognitionOptions& options)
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

  // Bounds of rows[i] into lower[i], upper[i]; rows.size() <= kBlockRows.
  void Bound(const CandidateQuery& query, std::span<const uint32_t> rows,
             float* lower, float* upper) const {
    const size_t n = rows.size();
    if (memory_.shape_index == nullptr) {
      for (size_t i = 0; i < n; ++i) {
        lower[i] = upper[i] = WeightedDistance(
            query.shape, query.color, Shape(rows[i]), Color(rows[i]), options_);
      }
      return;
    }
    const QuantizedL1Index& index = *memory_.shape_index;
    const QuantizedL1Index::Query* codes = &query.codes;
    uint32_t sad[kBlockRows];
    index.SumsOfAbsoluteDifferences({&codes, 1}, rows, sad);
    float color[kBlockRows] = {}, color_margin[kBlockRows] = {};
    if (w_ > 0 && memory_.color_index != nullptr) {
      // The colour histogram's term, bounded like the shape's.
      const QuantizedL1Index& colors = *memory_.color_index;
      const QuantizedL1Index::Query* color_codes = &query.color_codes;
      uint32_t color_sad[kBlockRows];
      colors.SumsOfAbsoluteDifferences({&color_codes, 1}, rows, color_sad);
      for (size_t i = 0; i < n; ++i) {
        color[i] =
            color_scale_ * colors.step() * static_cast<float>(color_sad[i]);
        color_margin[i] =
            color_scale_ * (query.color_codes.error + colors.error(rows[i])) *
                1.001f +
            color[i] * color_rounding_;
      }
    } else if (w_ > 0) {
      for (size_t i = 0; i < n; ++i) {
        color[i] = w_ * ColorDissimilarity(query.color, Color(rows[i]),
                                           options_.color, options_.distance);
      }
    }
    for (size_t i = 0; i < n; ++i) {
      const float approximate = index.step() * static_cast<float>(sad[i]);
      const float center = scale_ * approximate + color[i];
      const float margin =
          scale_ * ((query.codes.error + index.error(rows[i])) * 1.001f +
                    approximate * shape_rounding_) +
          color_margin[i] + 1e-5f * (1 + center);
      lower[i] = center - margin;
      upper[i] = center + margin;
    }
  }

 private:
  std::span<const float> Shape(uint32_t row) const {
    return memory_.shapes->View(row);
  }
  std::span<const float> Color(uint32_t row) const {
    return memory_.colors->View(row);
  }

  const CandidateRows& memory_;
  const RecognitionOptions& options_;
  const float w_;
  float scale_ = 0, shape_rounding_ = 0;
  float color_scale_ = 0, color_rounding_ = 0;
};

// One query's search: the top_k smallest upper bounds seen, and every row
// whose lower bound was within the threshold they set when it was seen.
class Candidates {
 public:
  explicit Candidates(int top_k) : top_k_(static_cast<size_t>(top_k)) {}

  float threshold() const { return threshold_; }

  void Take(std::span<const uint32_t> rows, const float* lower,
            const float* upper) {
    for (size_t i = 0; i < rows.size(); ++i) {
      if (upper[i] < threshold_) {
        upper_best_.insert(
            std::upper_bound(upper_best_.begin(), upper_best_.end(), upper[i]),
            upper[i]);
        if (upper_best_.size() > top_k_) upper_best_.pop_back();
        if (upper_best_.size() == top_k_) threshold_ = upper_best_.back();
      }
    }
    for (size_t i = 0; i < rows.size(); ++i) {
      if (lower[i] <= threshold_) {
        rows_.push_back(rows[i]);
        lower_.push_back(lower[i]);
      }
    }
  }

  // The rows within the final threshold, lowest bound first.
  void Finish(std::vector<Candidate>& out) const {
    out.clear();
    for (size_t i = 0; i < rows_.size(); ++i) {
      if (lower_[i] <= threshold_)
        out.push_back(Candidate{lower_[i], rows_[i]});
    }
    std::sort(
        out.begin(), out.end(), [](const Candidate& x, const Candidate& y) {
          return x.lower < y.lower || (x.lower == y.lower && x.row < y.row);
        });
  }

 private:
  const size_t top_k_;
  float threshold_ = std::numeric_limits<float>::infinity();
  std::vector<float> upper_best_;  // sorted
  std::vector<uint32_t> rows_;
  std::vector<float> lower_;
};

}  // namespace

size_t FindCandidates(const CandidateRows& memory,
                      const RecognitionOptions& options,
                      const CandidateQuery& query,
                      std::vector<Candidate>& candidates) {
  const RowBounds bounds(memory, options);
  thread_local std::vector<BallIndex::Bound> order;
  memory.balls->Bounds(RowValues{query.shape, query.color}, order);
  Candidates found(query.top_k);
  float lower[kBlockRows], upper[kBlockRows];
  uint32_t block[kBlockRows];
  size_t bounded = 0;
  for (const BallIndex::Bound& ball : order) {
    // Balls come lowest bound first: once one is beyond the threshold, so
    // are the rest.
    if (ball.lower > found.threshold()) break;
    const std::span<const BallIndex::Member> members =
        memory.balls->Within(ball, found.threshold());
    for (size_t first = 0; first < members.size(); first += kBlockRows) {
      const size_t n = std::min(kBlockRows, members.size() - first);
      for (size_t i = 0; i < n; ++i) block[i] = members[first + i].row;
      bounds.Bound(query, {block, n}, lower, upper);
      found.Take({block, n}, lower, upper);
    }
    bounded += members.size();
  }
  found.Finish(candidates);
  return bounded;
}

}  // namespace objmem
