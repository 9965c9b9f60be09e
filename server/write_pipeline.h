#ifndef OBJMEM_SERVER_WRITE_PIPELINE_H_
#define OBJMEM_SERVER_WRITE_PIPELINE_H_

#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <variant>

#include "absl/status/statusor.h"
#include "memory/perceptual_memory.h"
#include "server/applied_version.h"
#include "server/server_metrics.h"
#include "storage/memory_store.h"

namespace objmem::server {

// The one thread that changes this replica's in-RAM memory. It commits the
// replica's own changes to storage in groups (one flush for all the teaches
// that arrived meanwhile) and applies them at once, and applies the changes
// other replicas committed from the store's change log, in log order. (Its
// own may overtake others' that are not applied yet: every change names the
// instances it adds or removes, so they commute.) A change is answered only
// once it is durable and applied here, so every Recognize that starts after
// the acknowledgement sees it. Readers never wait on storage.
//
// Thread-safe. Callbacks run on the writer thread and must not block.
class WritePipeline {
 public:
  struct Written {
    InstanceId id = 0;
    storage::MemoryVersion version = 0;
  };
  struct Removed {
    size_t count = 0;
    storage::MemoryVersion version = 0;
  };
  using InsertDone = std::function<void(absl::StatusOr<Written>)>;
  using RemoveDone = std::function<void(absl::StatusOr<Removed>)>;

  // `memory` holds what the store held at version().applied(), which the
  // owner advances to the version it loaded before any write or catch-up.
  WritePipeline(storage::MemoryStore& store, PerceptualMemory& memory,
                ServerMetrics& metrics);
  // Stops (see Stop).
  ~WritePipeline();
  WritePipeline(const WritePipeline&) = delete;
  WritePipeline& operator=(const WritePipeline&) = delete;

  AppliedVersion& version() { return version_; }

  // Stores a view as a new instance, with an id the store gives, and its
  // audit record for `requester` (every change below commits one).
  // InvalidArgument (before anything is written) for a bad label or view;
  // ResourceExhausted when the disk is full; Unavailable when the database
  // cannot be reached, or after Stop.
  // With `answers`, the view is a reviewer's Confirm or Correct of a
  // review entry (storage::Insertion::answers), committed alone:
  // FailedPrecondition, storing nothing, when the entry is no longer
  // pending.
  void Insert(std::string label, ObjectView view, PointCloud cloud,
              Provenance provenance, storage::Requester requester,
              InsertDone done,
              std::optional<storage::ReviewAnswer> answers = std::nullopt);
  // Stores several views under one label in one transaction: all are
  // stored or none (a track's views, taught at once). `done` gets their
  // ids in order and the version of the last. Errors as Insert's; at most
  // kMaxInsertGroup views (InvalidArgument beyond).
  struct NewView {
    ObjectView view;
    PointCloud cloud;
    std::optional<TrackOrigin> track = std::nullopt;  // its provenance's
  };
  using InsertAllDone =
      std::function<void(absl::StatusOr<std::vector<Written>>)>;
  static constexpr size_t kMaxInsertGroup = 512;
  void InsertAll(std::string label, std::vector<NewView> views,
                 Provenance provenance, storage::Requester requester,
                 InsertAllDone done);
  // NotFound when there is no such instance.
  void Delete(InstanceId id, storage::Requester requester, RemoveDone done);
  // NotFound when the category has no instance.
  void Forget(std::string label, storage::Requester requester, RemoveDone done);

  // Applies what the log holds beyond the applied version (soon; several
  // calls before it runs are one).
  void CatchUp();
  // CatchUp, waiting for it: OK once everything the log held is applied.
  absl::Status CatchUpAndWait();

  // Finishes every queued change, then refuses new ones with Unavailable.
  void Stop();

 private:
  struct InsertOp {
    Instance instance;
    PointCloud cloud;
    storage::Requester requester;
    InsertDone done;
    // The ops of one InsertAll, counted on its first: never split between
    // transactions.
    size_t group = 1;
    std::optional<storage::ReviewAnswer> answers;  // see Insert
  };
  struct DeleteOp {
    InstanceId id;
    storage::Requester requester;
    RemoveDone done;
  };
  struct ForgetOp {
    std::string label;
    storage::Requester requester;
    RemoveDone done;
  };
  struct CatchUpOp {
    std::function<void(absl::Status)> done;  // may be empty
  };
  using Op = std::variant<InsertOp, DeleteOp, ForgetOp, CatchUpOp>;

  void Enqueue(Op op);
  // Enqueues the ops together (nothing between them).
  void EnqueueAll(std::vector<InsertOp> ops);
  void Run();
  void CommitInserts(std::vector<InsertOp>& inserts);
  void CommitRemoval(absl::StatusOr<storage::Removal> removal,
                     const RemoveDone& done);
  // Moves the applied version past this replica's own changes at
  // [first, last], applied already.
  void AdvancePast(storage::MemoryVersion first, storage::MemoryVersion last);
  // Reads and applies the log up to its end.
  absl::Status ApplyLog();
  void Apply(const storage::LoggedChange& change);
  void RemoveFromMemory(const std::vector<InstanceId>& ids);
  // Times a store commit into the metrics.
  template <typename F>
  auto Timed(F commit);

  storage::MemoryStore& store_;
  PerceptualMemory& memory_;
  ServerMetrics& metrics_;
  AppliedVersion version_;

  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Op> queue_;
  bool catch_up_queued_ = false;
  // Writer thread only: a commit of ours failed, maybe after committing, so
  // the log must bring our own instances too until a later commit of ours
  // is applied with everything before it.
  bool uncertain_ = false;
  // Writer thread only, for the batch at hand: a commit read the log to its
  // end; a commit found the database unreachable (Unavailable), or OK.
  bool log_read_to_end_ = false;
  absl::Status unreachable_;
  bool stopping_ = false;
  std::thread writer_;
};

}  // namespace objmem::server

#endif  // OBJMEM_SERVER_WRITE_PIPELINE_H_
