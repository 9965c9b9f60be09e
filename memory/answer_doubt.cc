#include "memory/answer_doubt.h"

#include <algorithm>

#include "absl/strings/str_cat.h"

namespace objmem {

std::optional<AnswerDoubt> DoubtOf(const RecognitionResult& result) {
  if (result.neighbours.empty()) return std::nullopt;
  const Neighbour& nearest = result.neighbours.front();
  if (!result.known) return AnswerDoubt{AnswerDoubt::Reason::kUnknown, 1.0, 0};
  for (size_t i = 1; i < result.neighbours.size(); ++i) {
    const Neighbour& rival = result.neighbours[i];
    if (rival.label == nearest.label) continue;
    const double margin =
        rival.distance > 0
            ? (rival.distance - nearest.distance) / rival.distance
            : 0.0;
    return AnswerDoubt{AnswerDoubt::Reason::kSmallMargin,
                       std::clamp(1.0 - margin, 0.0, 1.0), i};
  }
  return std::nullopt;
}

std::string DoubtKey(const RecognitionResult& result,
                     const AnswerDoubt& doubt) {
  const Neighbour& nearest = result.neighbours.front();
  if (doubt.reason == AnswerDoubt::Reason::kUnknown) {
    return absl::StrCat("unknown:", nearest.id);
  }
  const Neighbour& rival = result.neighbours[doubt.rival];
  return absl::StrCat(nearest.label, ":", nearest.id, ":", rival.label, ":",
                      rival.id);
}

}  // namespace objmem
