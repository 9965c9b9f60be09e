#include "server/write_pipeline.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <future>

#include "absl/strings/str_cat.h"

namespace objmem::server {
namespace {

// The most inserts one transaction carries; bounds the latency of the first.
constexpr size_t kMaxGroup = WritePipeline::kMaxInsertGroup;
// Changes read from the log per query while catching up.
constexpr int kLogPage = 1000;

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
                           Provenance provenance, storage::Requester requester,
                           InsertDone done,
                           std::optional<storage::ReviewAnswer> answers) {
  if (absl::Status valid = memory_.Validate(label, view); !valid.ok()) {
    done(valid);
    return;
  }
  Instance instance{0, std::move(label), std::move(view),
                    std::move(provenance)};
  Enqueue(InsertOp{std::move(instance), std::move(cloud), std::move(requester),
                   std::move(done), 1, std::move(answers)});
}

void WritePipeline::InsertAll(std::string label, std::vector<NewView> views,
                              Provenance provenance,
                              storage::Requester requester,
                              InsertAllDone done) {
  if (views.empty() || views.size() > kMaxInsertGroup) {
    done(absl::InvalidArgumentError(absl::StrCat("a group of ", views.size(),
                                                 " views; it must be 1 to ",
                                                 kMaxInsertGroup)));
    return;
  }
  for (const NewView& view : views) {
    if (absl::Status valid = memory_.Validate(label, view.view); !valid.ok()) {
      done(valid);
      return;
    }
  }
  // One transaction answers every op alike: the first failure, or all ids.
  struct Gathered {
    std::mutex mutex;
    std::vector<Written> written;
    size_t left;
    absl::Status status;
    InsertAllDone done;
  };
  auto gathered = std::make_shared<Gathered>();
  gathered->written.resize(views.size());
  gathered->left = views.size();
  gathered->done = std::move(done);
  std::vector<InsertOp> ops;
  ops.reserve(views.size());
  for (size_t i = 0; i < views.size(); ++i) {
    Instance instance{0, label, std::move(views[i].view), provenance};
    instance.provenance.track = std::move(views[i].track);
    ops.push_back(InsertOp{std::move(instance), std::move(views[i].cloud),
                           requester,
                           [gathered, i](absl::StatusOr<Written> written) {
                             std::unique_lock lock(gathered->mutex);
                             if (written.ok()) {
                               gathered->written[i] = *written;
                             } else if (gathered->status.ok()) {
                               gathered->status = written.status();
                             }
                             if (--gathered->left > 0) return;
                             lock.unlock();
                             if (gathered->status.ok()) {
                               gathered->done(std::move(gathered->written));
                             } else {
                               gathered->done(gathered->status);
                             }
                           },
                           i == 0 ? views.size() : 0, std::nullopt});
  }
  EnqueueAll(std::move(ops));
}

void WritePipeline::Delete(InstanceId id, storage::Requester requester,
                           RemoveDone done) {
  Enqueue(DeleteOp{id, std::move(requester), std::move(done)});
}

void WritePipeline::Forget(std::string label, storage::Requester requester,
                           RemoveDone done) {
  Enqueue(ForgetOp{std::move(label), std::move(requester), std::move(done)});
}

void WritePipeline::CatchUp() {
  std::lock_guard lock(mutex_);
  if (stopping_ || catch_up_queued_) return;
  catch_up_queued_ = true;
  queue_.push_back(CatchUpOp{});
  wake_.notify_one();
}

absl::Status WritePipeline::CatchUpAndWait() {
  std::promise<absl::Status> caught_up;
  Enqueue(CatchUpOp{[&](absl::Status status) { caught_up.set_value(status); }});
  return caught_up.get_future().get();
}

void WritePipeline::EnqueueAll(std::vector<InsertOp> ops) {
  {
    std::lock_guard lock(mutex_);
    if (!stopping_) {
      for (InsertOp& op : ops) queue_.push_back(std::move(op));
      wake_.notify_one();
      return;
    }
  }
  const absl::Status stopped =
      absl::UnavailableError("the server is shutting down; retry elsewhere");
  for (InsertOp& op : ops) op.done(stopped);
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
                        [&](ForgetOp& o) { o.done(stopped); },
                        [&](CatchUpOp& o) {
                          if (o.done) o.done(stopped);
                        }},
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

template <typename F>
auto WritePipeline::Timed(F commit) {
  const auto start = std::chrono::steady_clock::now();
  auto committed = commit();
  metrics_.RecordCommit(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count());
  return committed;
}

void WritePipeline::Run() {
  while (true) {
    std::deque<Op> batch;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping and drained
      batch.swap(queue_);
      catch_up_queued_ = false;
    }
    log_read_to_end_ = false;
    unreachable_ = absl::OkStatus();
    // Consecutive inserts share one transaction; a delete or forget depends
    // on what is stored, so the inserts before it are committed first. A
    // catch-up commutes with every change (changes name what they touch):
    // it runs once, after the batch's commits, which it never delays.
    std::vector<InsertOp> inserts;
    std::vector<CatchUpOp> catch_ups;
    for (Op& op : batch) {
      if (auto* insert = std::get_if<InsertOp>(&op)) {
        // A group starts a transaction of its own when it would not fit; a
        // review's answer has one of its own, since it may fail alone.
        if (inserts.size() + insert->group > kMaxGroup || insert->answers) {
          CommitInserts(inserts);
        }
        const bool alone = insert->answers.has_value();
        inserts.push_back(std::move(*insert));
        if (alone) CommitInserts(inserts);
        continue;
      }
      if (auto* catch_up = std::get_if<CatchUpOp>(&op)) {
        catch_ups.push_back(std::move(*catch_up));
        continue;
      }
      CommitInserts(inserts);
      if (auto* remove = std::get_if<DeleteOp>(&op)) {
        CommitRemoval(Timed([&] {
                        return store_.CommitDelete(remove->id,
                                                   remove->requester);
                      }),
                      remove->done);
      }
      if (auto* forget = std::get_if<ForgetOp>(&op)) {
        CommitRemoval(Timed([&] {
                        return store_.CommitForget(forget->label,
                                                   forget->requester);
                      }),
                      forget->done);
      }
    }
    CommitInserts(inserts);
    if (catch_ups.empty()) continue;
    // A commit of this batch read the whole log after it was asked for; a
    // commit of it that found the database unreachable answers for the
    // catch-up too, rather than keeping the next writes waiting for a
    // second timeout.
    const absl::Status applied = log_read_to_end_ ? absl::OkStatus()
                                 : absl::IsUnavailable(unreachable_)
                                     ? unreachable_
                                     : ApplyLog();
    if (!applied.ok()) {
      spdlog::warn("catching up with the log failed (will retry): {}",
                   std::string(applied.message()));
    }
    for (CatchUpOp& catch_up : catch_ups) {
      if (catch_up.done) catch_up.done(applied);
    }
  }
}

void WritePipeline::CommitInserts(std::vector<InsertOp>& inserts) {
  if (inserts.empty()) return;
  std::vector<storage::Insertion> insertions;
  insertions.reserve(inserts.size());
  for (InsertOp& op : inserts) {
    insertions.push_back({&op.instance, &op.cloud, &op.requester,
                          op.answers ? &*op.answers : nullptr});
  }
  // The log is read in the commit's round trip: the changes of others
  // that came between are applied with no round trip of their own.
  const absl::StatusOr<storage::Inserted> committed = Timed([&] {
    return store_.CommitInserts(
        insertions, storage::LogRead{version_.applied(), kLogPage, uncertain_});
  });
  if (!committed.ok()) {
    // A lost connection may hide a commit: read our own back for a while.
    uncertain_ = true;
    if (absl::IsUnavailable(committed.status()))
      unreachable_ = committed.status();
    for (InsertOp& op : inserts) op.done(committed.status());
    inserts.clear();
    return;
  }
  const storage::MemoryVersion last = committed->last;
  const storage::MemoryVersion first =
      last - static_cast<storage::MemoryVersion>(inserts.size()) + 1;
  std::vector<Written> written;
  for (size_t i = 0; i < inserts.size(); ++i) {
    inserts[i].instance.id = committed->ids[i];
    written.push_back(
        {committed->ids[i], first + static_cast<storage::MemoryVersion>(i)});
  }
  // Applied at once, even when another replica's changes came between and
  // are not applied yet: changes name the instances they touch, so they
  // commute, and the log brings ours without their data (we have it).
  for (InsertOp& op : inserts) {
    // Validated before queueing and ids are fresh: this cannot fail.
    if (absl::Status inserted = memory_.Insert({&op.instance, 1});
        !inserted.ok()) {
      spdlog::error("a committed instance cannot be applied: {}",
                    std::string(inserted.message()));
    }
  }
  if (committed->log) {
    for (const storage::LoggedChange& change : *committed->log) Apply(change);
    if (!committed->log->empty()) {
      version_.Advance(committed->log->back().version);
    }
    log_read_to_end_ = committed->log->size() < static_cast<size_t>(kLogPage);
  }
  AdvancePast(first, last);
  // Durable and applied here: acknowledged.
  for (size_t i = 0; i < inserts.size(); ++i) inserts[i].done(written[i]);
  inserts.clear();
}

void WritePipeline::CommitRemoval(absl::StatusOr<storage::Removal> removal,
                                  const RemoveDone& done) {
  if (!removal.ok()) {
    done(removal.status());
    return;
  }
  RemoveFromMemory(removal->removed);
  AdvancePast(removal->version, removal->version);
  done(Removed{removal->removed.size(), removal->version});
}

void WritePipeline::AdvancePast(storage::MemoryVersion first,
                                storage::MemoryVersion last) {
  if (version_.applied() >= last) {
    // Read with the commit: nothing to do.
  } else if (version_.applied() == first - 1) {
    version_.Advance(last);
  } else if (absl::Status applied = ApplyLog(); !applied.ok()) {
    // Another replica's changes came between: applying them makes the
    // version count ours too. Should that fail, the next catch-up does it.
    spdlog::warn("catching up after a commit failed (will retry): {}",
                 std::string(applied.message()));
    return;
  }
  // Everything before this commit is applied now. A commit whose outcome
  // was lost held the log's row lock until it ended, so it is among them.
  uncertain_ = false;
}

absl::Status WritePipeline::ApplyLog() {
  while (true) {
    absl::StatusOr<std::vector<storage::LoggedChange>> changes =
        store_.ReadLog({version_.applied(), kLogPage, uncertain_});
    if (!changes.ok()) return changes.status();
    if (changes->empty()) return absl::OkStatus();
    for (const storage::LoggedChange& change : *changes) Apply(change);
    version_.Advance(changes->back().version);
    // A short page is the log's end: no round trip to hear so.
    if (changes->size() < static_cast<size_t>(kLogPage)) {
      return absl::OkStatus();
    }
  }
}

void WritePipeline::Apply(const storage::LoggedChange& change) {
  if (change.kind != storage::LoggedChange::Kind::kInsert) {
    RemoveFromMemory(change.removed);
    return;
  }
  if (!change.inserted || memory_.GetInstance(change.inserted->id).ok()) {
    return;  // ours (applied at commit), removed again later, or applied
  }
  if (absl::Status inserted = memory_.Insert({&*change.inserted, 1});
      !inserted.ok()) {
    spdlog::error("change {} (instance {}) cannot be applied: {}",
                  change.version, change.inserted->id,
                  std::string(inserted.message()));
  }
}

void WritePipeline::RemoveFromMemory(const std::vector<InstanceId>& ids) {
  // An id already gone was removed by an earlier change of the log.
  for (InstanceId id : ids) memory_.DeleteInstance(id).IgnoreError();
}

}  // namespace objmem::server
