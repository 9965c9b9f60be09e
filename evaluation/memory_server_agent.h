#ifndef OBJMEM_EVALUATION_MEMORY_SERVER_AGENT_H_
#define OBJMEM_EVALUATION_MEMORY_SERVER_AGENT_H_

#include <string>
#include <vector>

#include "client/memory_client.h"
#include "cloud/point_cloud.h"
#include "evaluation/simulated_teacher.h"

namespace objmem {

// The simulated teacher's agent over gRPC: a running objmem-server, so the
// protocol exercises the real service. Reset() forgets every category the
// server knows: point it at a server dedicated to the evaluation.
class MemoryServerAgent final : public TeachingAgent {
 public:
  // `clouds` (the teacher's view i is clouds[i]) must outlive the agent.
  MemoryServerAgent(client::MemoryClient& client,
                    const std::vector<PointCloud>& clouds);

  absl::Status Reset() override;
  absl::Status Teach(const std::string& label, size_t view) override;
  absl::StatusOr<std::string> Ask(size_t view) override;
  // Corrects by the recognition_id of the last Ask of `view`, so the cloud
  // is not sent twice.
  absl::Status Correct(const std::string& label, size_t view) override;

 private:
  client::MemoryClient& client_;
  const std::vector<PointCloud>& clouds_;
  size_t last_view_ = 0;
  std::string last_recognition_id_;
};

}  // namespace objmem

#endif  // OBJMEM_EVALUATION_MEMORY_SERVER_AGENT_H_
