#ifndef OBJMEM_SERVER_WRITE_PIPELINE_H_
#define OBJMEM_SERVER_WRITE_PIPELINE_H_

#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <variant>

#include "absl/status/statusor.h"
#include "memory/perceptual_memory.h"
#include "server/server_metrics.h"
#include "storage/memory_store.h"

namespace objmem::server {

// Serializes every change to the memory through one writer thread that
// commits them to storage in groups (one fsync for all the teaches that
// arrived meanwhile), then applies them to the in-RAM memory, then answers.
// So an acknowledged change is durable, and every Recognize that starts after
// the acknowledgement sees it. Readers never wait on storage.
//
// Thread-safe. Callbacks run on the writer thread and must not block.
class WritePipeline {
 public:
  using InsertDone = std::function<void(absl::StatusOr<InstanceId>)>;
  using DeleteDone = std::function<void(absl::Status)>;
  using ForgetDone = std::function<void(absl::StatusOr<size_t>)>;

  // New instances get their ids from memory.AllocateId().
  WritePipeline(storage::MemoryStore& store, PerceptualMemory& memory,
                ServerMetrics& metrics);
  // Stops (see Stop).
  ~WritePipeline();
  WritePipeline(const WritePipeline&) = delete;
  WritePipeline& operator=(const WritePipeline&) = delete;

  // Stores a view as a new instance. InvalidArgument (before anything is
  // written) for a bad label or view; ResourceExhausted when the disk is
  // full; Unavailable after Stop.
  void Insert(std::string label, ObjectView view, PointCloud cloud,
              Provenance provenance, InsertDone done);
  // NotFound when there is no such instance.
  void Delete(InstanceId id, DeleteDone done);
  // NotFound when the category has no instance.
  void Forget(std::string label, ForgetDone done);

  // Finishes every queued change, then refuses new ones with Unavailable.
  void Stop();

 private:
  struct InsertOp {
    Instance instance;
    PointCloud cloud;
    InsertDone done;
  };
  struct DeleteOp {
    InstanceId id;
    DeleteDone done;
  };
  struct ForgetOp {
    std::string label;
    ForgetDone done;
  };
  using Op = std::variant<InsertOp, DeleteOp, ForgetOp>;

  void Enqueue(Op op);
  void Run();
  void CommitInserts(std::vector<InsertOp>& inserts);
  void ApplyDelete(DeleteOp& op);
  void ApplyForget(ForgetOp& op);
  // store_.Commit, timed into the metrics.
  absl::Status Commit(std::span<const storage::MemoryChange> changes);

  storage::MemoryStore& store_;
  PerceptualMemory& memory_;
  ServerMetrics& metrics_;

  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Op> queue_;
  bool stopping_ = false;
  std::thread writer_;
};

}  // namespace objmem::server

#endif  // OBJMEM_SERVER_WRITE_PIPELINE_H_
