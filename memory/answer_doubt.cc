#include "memory/answer_doubt.h"

#include <algorithm>

#include "absl/strings/str_cat.h"

namespace objmem {

std::optional<AnswerDoubt> DoubtOf(const RecognitionResult& result) {
  if (result.neighbours.empty()) return std::nullopt;
  const Neighbour& nearest = result.neighbours.front();
  if (!result.known) {
    return AnswerDoubt{AnswerDoubt::Reason::kUnknown, 1.0, "",
                       absl::StrCat("unknown:", nearest.id)};
  }
  const auto rival = std::find_if(
      result.neighbours.begin(), result.neighbours.end(),
      [&](const Neighbour& n) { return n.label != nearest.label; });
  if (rival == result.neighbours.end()) return std::nullopt;
  const double margin =
      rival->distance > 0
          ? (rival->distance - nearest.distance) / rival->distance
          : 0.0;
  return AnswerDoubt{AnswerDoubt::Reason::kSmallMargin,
                     std::clamp(1.0 - margin, 0.0, 1.0), rival->label,
                     absl::StrCat(nearest.label, ":", nearest.id, ":",
                                  rival->label, ":", rival->id)};
}

}  // namespace objmem
