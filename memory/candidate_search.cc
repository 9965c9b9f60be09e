#include "memory/candidate_search.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "memory/worker_pool.h"

namespace objmem {
namespace {

// Rows per unit of parallel work (2.8 MB of GOOD-15 codes), and per block
// whose sums stay in L1 while their bounds are taken.
constexpr size_t kChunkRows = 4096;
constexpr size_t kBlockRows = 64;

// One query's bounds over one chunk.
struct ChunkBounds {
  std::vector<float> upper_best;  // the top_k smallest upper bounds, sorted
  std::vector<uint32_t> candidates;
  std::vector<float> lower;  // of each candidate
};

}  // namespace

void FindCandidates(const CandidateRows& memory,
                    const RecognitionOptions& options,
                    std::span<const CandidateQuery> queries,
                    std::vector<std::vector<uint32_t>>& rows) {
  const QuantizedL1Index& index = *memory.shape;
  const QuantizedL1Index* color_index = memory.color_index;
  const size_t count = index.size();
  const size_t query_count = queries.size();
  const size_t chunks = (count + kChunkRows - 1) / kChunkRows;
  const float w = options.color_weight;
  const bool gower = options.distance == DistanceFunction::kGower;
  const float scale =
      (1 - w) * (gower ? 1.0f / static_cast<float>(index.dimension()) : 1.0f);
  const float color_scale =
      color_index == nullptr
          ? 0.0f
          : w * (gower ? 1.0f / static_cast<float>(color_index->dimension())
                       : 1.0f);
  // A float sum of n terms >= 0, in any order, is within n·2^-24 of its
  // exact value (relative); twice that for the exact distances measured
  // later, whichever order their loops add in.
  const float shape_rounding =
      static_cast<float>(index.dimension()) * std::ldexp(1.0f, -23);
  const float color_rounding =
      color_index == nullptr ? 0.0f
                             : static_cast<float>(color_index->dimension()) *
                                   std::ldexp(1.0f, -23);
  std::vector<const QuantizedL1Index::Query*> codes, color_codes;
  for (const CandidateQuery& query : queries) {
    codes.push_back(&query.codes);
    color_codes.push_back(&query.color_codes);
  }
  std::vector<ChunkBounds> bounds(chunks * query_count);

  const std::span<const float> errors = index.errors();
  const float* color_errors =
      color_index == nullptr ? nullptr : color_index->errors().data();
  WorkerPool::Shared().ParallelFor(chunks, [&](size_t chunk) {
    std::vector<uint32_t> sad(query_count * kBlockRows);
    std::vector<uint32_t> color_sad(color_index ? query_count * kBlockRows : 0);
    std::vector<float> threshold(query_count,
                                 std::numeric_limits<float>::infinity());
    float color[kBlockRows] = {}, color_margin[kBlockRows] = {},
          lower[kBlockRows], upper[kBlockRows];
    const size_t end = std::min(count, (chunk + 1) * kChunkRows);
    for (size_t begin = chunk * kChunkRows; begin < end; begin += kBlockRows) {
      const size_t block = std::min(kBlockRows, end - begin);
      index.SumsOfAbsoluteDifferences(codes, begin, begin + block, sad.data());
      if (color_index && w > 0) {
        color_index->SumsOfAbsoluteDifferences(color_codes, begin,
                                               begin + block, color_sad.data());
      }
      for (size_t q = 0; q < query_count; ++q) {
        const CandidateQuery& query = queries[q];
        if (w > 0 && color_index) {
          // The colour histogram's term, bounded like the shape's.
          const uint32_t* block_sad = color_sad.data() + q * block;
          const float step = color_index->step();
          for (size_t i = 0; i < block; ++i) {
            color[i] = color_scale * step * static_cast<float>(block_sad[i]);
            color_margin[i] =
                color_scale *
                    (query.color_codes.error + color_errors[begin + i]) *
                    1.001f +
                color[i] * color_rounding;
          }
        } else if (w > 0) {
          ColorDissimilarities(query.color,
                               memory.colors.data() + begin * memory.color_size,
                               block, options.color, options.distance, color);
          for (size_t i = 0; i < block; ++i) color[i] *= w;
        }
        // The bounds of the whole block first (a loop that vectorizes),
        // then the rare rows that tighten the threshold or may win.
        const uint32_t* block_sad = sad.data() + q * block;
        const float* block_errors = errors.data() + begin;
        for (size_t i = 0; i < block; ++i) {
          const float approximate =
              index.step() * static_cast<float>(block_sad[i]);
          const float center = scale * approximate + color[i];
          const float margin =
              scale * ((query.codes.error + block_errors[i]) * 1.001f +
                       approximate * shape_rounding) +
              color_margin[i] + 1e-5f * (1 + center);
          lower[i] = center - margin;
          upper[i] = center + margin;
        }
        const size_t top_k = static_cast<size_t>(query.top_k);
        ChunkBounds& out = bounds[chunk * query_count + q];
        float& limit = threshold[q];
        for (size_t i = 0; i < block; ++i) {
          if (upper[i] < limit) {
            out.upper_best.insert(
                std::upper_bound(out.upper_best.begin(), out.upper_best.end(),
                                 upper[i]),
                upper[i]);
            if (out.upper_best.size() > top_k) out.upper_best.pop_back();
            if (out.upper_best.size() == top_k) limit = out.upper_best.back();
          }
        }
        for (size_t i = 0; i < block; ++i) {
          if (lower[i] <= limit) {
            out.candidates.push_back(static_cast<uint32_t>(begin + i));
            out.lower.push_back(lower[i]);
          }
        }
      }
    }
  });

  rows.resize(query_count);
  std::vector<float> uppers;
  for (size_t q = 0; q < query_count; ++q) {
    const size_t top_k = static_cast<size_t>(queries[q].top_k);
    uppers.clear();
    for (size_t chunk = 0; chunk < chunks; ++chunk) {
      const ChunkBounds& b = bounds[chunk * query_count + q];
      uppers.insert(uppers.end(), b.upper_best.begin(), b.upper_best.end());
    }
    float threshold = std::numeric_limits<float>::infinity();
    if (uppers.size() >= top_k) {
      std::nth_element(uppers.begin(), uppers.begin() + (top_k - 1),
                       uppers.end());
      threshold = uppers[top_k - 1];
    }
    rows[q].clear();
    for (size_t chunk = 0; chunk < chunks; ++chunk) {
      const ChunkBounds& b = bounds[chunk * query_count + q];
      for (size_t i = 0; i < b.candidates.size(); ++i) {
        if (b.lower[i] <= threshold) rows[q].push_back(b.candidates[i]);
      }
    }
  }
}

}  // namespace objmem
