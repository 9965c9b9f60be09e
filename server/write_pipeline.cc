#include "server/write_pipeline.h"

#include <chrono>

#include "absl/strings/str_cat.h"

namespace objmem::server {
namespace {

// The most inserts one transaction carries; bounds the latency of the first.
constexpr size_t kMaxGroup = 512;

template <class... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};
// Aggregate deduction for this is C++20, but clang 14 lacks it.
template <class... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;

}  // namespace

WritePipeline::WritePipeline(storage::MemoryStore& store,
                             PerceptualMemory& memory, ServerMetrics& metrics)
    : store_(store),
      memory_(memory),
      metrics_(metrics),
      writer_([this] { Run(); }) {}

WritePipeline::~WritePipeline() { Stop(); }

void WritePipeline::Insert(std::string label, ObjectView view, PointCloud cloud,
                           Provenance provenance, InsertDone done) {
  if (absl::Status valid = memory_.Validate(label, view); !valid.ok()) {
    done(valid);
    return;
  }
  Instance instance{0, std::move(label), std::move(view),
                    std::move(provenance)};
  Enqueue(InsertOp{std::move(instance), std::move(cloud), std::move(done)});
}

void WritePipeline::Delete(InstanceId id, DeleteDone done) {
  Enqueue(DeleteOp{id, std::move(done)});
}

void WritePipeline::Forget(std::string label, ForgetDone done) {
  Enqueue(ForgetOp{std::move(label), std::move(done)});
}

void WritePipeline::Enqueue(Op op) {
  {
    std::lock_guard lock(mutex_);
    if (!stopping_) {
      queue_.push_back(std::move(op));
      wake_.notify_one();
      return;
    }
  }
  const absl::Status stopped =
      absl::UnavailableError("the server is shutting down; retry elsewhere");
  std::visit(Overloaded{[&](InsertOp& o) { o.done(stopped); },
                        [&](DeleteOp& o) { o.done(stopped); },
                        [&](ForgetOp& o) { o.done(stopped); }},
             op);
}

void WritePipeline::Stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    wake_.notify_one();
  }
  if (writer_.joinable()) writer_.join();
}

void WritePipeline::Run() {
  while (true) {
    std::deque<Op> batch;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping and drained
      batch.swap(queue_);
    }
    // Consecutive inserts share one transaction; a delete or forget depends
    // on what is stored, so the inserts before it are committed first.
    std::vector<InsertOp> inserts;
    for (Op& op : batch) {
      if (auto* insert = std::get_if<InsertOp>(&op)) {
        inserts.push_back(std::move(*insert));
        if (inserts.size() == kMaxGroup) CommitInserts(inserts);
        continue;
      }
      CommitInserts(inserts);
      if (auto* remove = std::get_if<DeleteOp>(&op)) ApplyDelete(*remove);
      if (auto* forget = std::get_if<ForgetOp>(&op)) ApplyForget(*forget);
    }
    CommitInserts(inserts);
  }
}

absl::Status WritePipeline::Commit(
    std::span<const storage::MemoryChange> changes) {
  const auto start = std::chrono::steady_clock::now();
  absl::Status committed = store_.Commit(changes);
  metrics_.RecordCommit(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count());
  return committed;
}

void WritePipeline::CommitInserts(std::vector<InsertOp>& inserts) {
  if (inserts.empty()) return;
  std::vector<storage::MemoryChange> changes;
  changes.reserve(inserts.size());
  for (InsertOp& op : inserts) {
    op.instance.id = memory_.AllocateId();
    storage::MemoryChange change;
    change.kind = storage::MemoryChange::Kind::kInsert;
    change.instance = &op.instance;
    change.cloud = &op.cloud;
    changes.push_back(change);
  }
  const absl::Status committed = Commit(changes);
  for (InsertOp& op : inserts) {
    if (!committed.ok()) {
      op.done(committed);
      continue;
    }
    const InstanceId id = op.instance.id;
    // Validated before queueing and ids are fresh: this cannot fail.
    absl::Status inserted = memory_.Insert(std::move(op.instance));
    op.done(inserted.ok() ? absl::StatusOr<InstanceId>(id) : inserted);
  }
  inserts.clear();
}

void WritePipeline::ApplyDelete(DeleteOp& op) {
  if (!memory_.GetInstance(op.id).ok()) {
    op.done(absl::NotFoundError(
        absl::StrCat("instance ", op.id, " does not exist")));
    return;
  }
  storage::MemoryChange change;
  change.kind = storage::MemoryChange::Kind::kDelete;
  change.id = op.id;
  const absl::Status committed = Commit({&change, 1});
  op.done(committed.ok() ? memory_.DeleteInstance(op.id) : committed);
}

void WritePipeline::ApplyForget(ForgetOp& op) {
  bool known = false;
  for (const CategorySummary& category : memory_.Categories()) {
    known = known || category.name == op.label;
  }
  if (!known) {
    op.done(absl::NotFoundError(
        absl::StrCat("category '", op.label, "' has no instance")));
    return;
  }
  storage::MemoryChange change;
  change.kind = storage::MemoryChange::Kind::kForget;
  change.label = op.label;
  const absl::Status committed = Commit({&change, 1});
  if (!committed.ok()) {
    op.done(committed);
    return;
  }
  op.done(memory_.ForgetCategory(op.label));
}

}  // namespace objmem::server
