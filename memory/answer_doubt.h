#ifndef OBJMEM_MEMORY_ANSWER_DOUBT_H_
#define OBJMEM_MEMORY_ANSWER_DOUBT_H_

#include <optional>
#include <string>

#include "memory/perceptual_memory.h"

namespace objmem {

// How many neighbours a recognition needs for its doubt to be measured:
// the nearest instance of a second category is looked for among them. The
// server searches this many whatever the caller's top_k (and answers the
// caller's).
inline constexpr int kDoubtNeighbours = 5;

// How far an answer is from certain, and so how much a person's look at
// it would teach (the review queue's order).
struct AnswerDoubt {
  enum class Reason { kSmallMargin, kUnknown };
  Reason reason = Reason::kSmallMargin;
  // In [0, 1]: 1 for "unknown" (nothing near: whatever a person says is
  // new to the memory); else one less the relative margin, 1 - (d2 - d1) /
  // d2, between the nearest instance (d1) and the nearest of another
  // category (d2): 1 for a tie, 0 when the second category is infinitely
  // far. RESULTS.md ("The review queue") measures how often an answer is
  // wrong against it.
  double usefulness = 0;
  // The nearest neighbour of the second category (kSmallMargin only).
  size_t rival = 0;
};

// The doubt of `result` (searched with kDoubtNeighbours or more), or
// nullopt when it cannot be measured: an empty memory, or no second
// category among the neighbours (then the margin is at least the last
// neighbour's, and the answer is among the surest).
std::optional<AnswerDoubt> DoubtOf(const RecognitionResult& result);

// One question per key: the answer, and the nearest instance of each of the
// two categories (the same object seen again asks it again). Built only for
// an answer worth keeping (DoubtOf runs on every Recognize).
std::string DoubtKey(const RecognitionResult& result, const AnswerDoubt& doubt);

}  // namespace objmem

#endif  // OBJMEM_MEMORY_ANSWER_DOUBT_H_
