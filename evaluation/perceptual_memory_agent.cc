#include "evaluation/perceptual_memory_agent.h"

namespace objmem {

PerceptualMemoryAgent::PerceptualMemoryAgent(
    const RecognitionOptions& options, const std::vector<ObjectView>& views)
    : options_(options), views_(views) {}

absl::Status PerceptualMemoryAgent::Reset() {
  absl::StatusOr<std::unique_ptr<PerceptualMemory>> memory =
      PerceptualMemory::Create(options_);
  if (!memory.ok()) return memory.status();
  memory_ = *std::move(memory);
  return absl::OkStatus();
}

absl::Status PerceptualMemoryAgent::Teach(const std::string& label,
                                          size_t view) {
  return memory_->Teach(label, views_.at(view), Provenance{"teacher", 0, {}})
      .status();
}

absl::StatusOr<std::string> PerceptualMemoryAgent::Ask(size_t view) {
  absl::StatusOr<RecognitionResult> result =
      memory_->Recognize(views_.at(view), 1);
  if (!result.ok()) return result.status();
  return result->label;
}

absl::Status PerceptualMemoryAgent::Correct(const std::string& label,
                                            size_t view) {
  return memory_->Correct(label, views_.at(view), Provenance{"teacher", 0, {}})
      .status();
}

}  // namespace objmem
