#ifndef OBJMEM_EVALUATION_PERCEPTUAL_MEMORY_AGENT_H_
#define OBJMEM_EVALUATION_PERCEPTUAL_MEMORY_AGENT_H_

#include <memory>
#include <vector>

#include "evaluation/simulated_teacher.h"
#include "memory/perceptual_memory.h"
#include "recognition/object_view.h"

namespace objmem {

// The simulated teacher's agent in-process: a PerceptualMemory over views
// described once beforehand (the teacher's view i is views[i]).
class PerceptualMemoryAgent final : public TeachingAgent {
 public:
  // `views` must outlive the agent; `options` must be valid.
  PerceptualMemoryAgent(const RecognitionOptions& options,
                        const std::vector<ObjectView>& views);

  absl::Status Reset() override;
  absl::Status Teach(const std::string& label, size_t view) override;
  absl::StatusOr<std::string> Ask(size_t view) override;
  absl::Status Correct(const std::string& label, size_t view) override;

 private:
  const RecognitionOptions options_;
  const std::vector<ObjectView>& views_;
  std::unique_ptr<PerceptualMemory> memory_;
};

}  // namespace objmem

#endif  // OBJMEM_EVALUATION_PERCEPTUAL_MEMORY_AGENT_H_
