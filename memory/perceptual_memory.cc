#include "memory/perceptual_memory.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <mutex>
#include <shared_mutex>

#include "absl/strings/str_cat.h"
#include "memory/worker_pool.h"
#include "recognition/color_descriptor.h"
#include "recognition/weighted_distance.h"

namespace objmem {

namespace {

// GOOD under Manhattan or Gower: a byte index bounds the shape's term.
bool ShapeIndexed(const RecognitionOptions& options) {
  return options.shape.kind == ShapeDescriptorKind::kGood &&
         (options.distance == DistanceFunction::kManhattan ||
          options.distance == DistanceFunction::kGower);
}

// ... and, with it, a colour histogram's.
bool ColorIndexed(const RecognitionOptions& options) {
  return ShapeIndexed(options) && options.color.space != ColorSpace::kNone &&
         IsColorHistogram(options.color.model);
}

// Whether every value is finite: none has the all-ones exponent of
// infinity and NaN. One pass of integer compares, which the compiler
// vectorizes (std::isfinite in a search that stops at the first failure
// was a twentieth of a small memory's search).
bool AllFinite(std::span<const float> values) {
  constexpr uint32_t kExponent = 0x7f800000;
  uint32_t non_finite = 0;
  for (float v : values) {
    non_finite |= (std::bit_cast<uint32_t>(v) & kExponent) == kExponent;
  }
  return non_finite == 0;
}

}  // namespace

absl::StatusOr<std::unique_ptr<PerceptualMemory>> PerceptualMemory::Create(
    const RecognitionOptions& options, RegroupPace pace) {
  if (absl::Status valid = ValidateRecognitionOptions(options); !valid.ok()) {
    return valid;
  }
  if (absl::Status simd = QuantizedL1Index::CheckSimdEnvironment();
      !simd.ok()) {
    return simd;
  }
  return std::unique_ptr<PerceptualMemory>(new PerceptualMemory(options, pace));
}

PerceptualMemory::PerceptualMemory(const RecognitionOptions& options,
                                   RegroupPace pace)
    : options_(options),
      dimension_(static_cast<size_t>(ShapeDescriptorSize(options.shape))),
      color_dimension_(static_cast<size_t>(ColorDescriptorSize(options.color))),
      // A term with a byte index keeps its exact values there.
      shapes_(ShapeIndexed(options) ? 0 : dimension_),
      colors_(ColorIndexed(options) ? 0 : color_dimension_),
      pace_(pace) {
  if (ShapeIndexed(options)) {
    // GOOD's three projections, each a histogram over its own points.
    l1_index_ = std::make_unique<QuantizedL1Index>(
        dimension_, QuantizedL1Index::kGoodStep, /*segments=*/3,
        QuantizedL1Index::kShapePool);
  }
  if (ColorIndexed(options)) {
    color_index_ = std::make_unique<QuantizedL1Index>(
        color_dimension_, QuantizedL1Index::kColorHistogramStep,
        /*segments=*/1, QuantizedL1Index::kHistogramPool);
  }
  if (BallIndex::Applies(options)) {
    balls_ = std::make_unique<BallIndex>(options, l1_index_.get(),
                                         color_index_.get());
  }
}

PerceptualMemory::~PerceptualMemory() {
  {
    std::lock_guard lock(upkeep_mutex_);
    stopping_ = true;
  }
  upkeep_cv_.notify_one();
  if (upkeeper_.joinable()) upkeeper_.join();
}

absl::Status PerceptualMemory::ValidateView(const ObjectView& view) const {
  if (view.shape.size() != dimension_) {
    return absl::InvalidArgumentError(absl::StrCat(
        "view.shape has ", view.shape.size(), " values; this memory's ",
        DescribeRecognitionOptions(options_), " needs ", dimension_));
  }
  // A memory without colour ignores a view's colour: memories stored before
  // the colour models kept three zeros for every shape-only view.
  if (color_dimension_ != 0 && view.color.size() != color_dimension_) {
    return absl::InvalidArgumentError(absl::StrCat(
        "view.color has ", view.color.size(), " values; this memory's ",
        DescribeRecognitionOptions(options_), " needs ", color_dimension_));
  }
  if (!AllFinite(view.shape) || !AllFinite(view.color)) {
    return absl::InvalidArgumentError("view has a non-finite value");
  }
  // The HSV equation's hue distance is a metric (which the balls' bounds
  // need) only over [0, 360]: every described view's hue is there.
  if (color_dimension_ != 0 && UsesHsvEquation(options_.color) &&
      !(view.color[0] >= 0 && view.color[0] <= 360)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "view.color hue is ", view.color[0], "; it must be in [0, 360]"));
  }
  return absl::OkStatus();
}

absl::Status PerceptualMemory::Validate(std::string_view label,
                                        const ObjectView& view) const {
  if (absl::Status valid = ValidateLabel(label); !valid.ok()) return valid;
  return ValidateView(view);
}

InstanceId PerceptualMemory::AllocateId() { return next_id_.fetch_add(1); }

void PerceptualMemory::ReserveIdsBelow(InstanceId next) {
  InstanceId current = next_id_.load();
  while (current < next && !next_id_.compare_exchange_weak(current, next)) {
  }
}

absl::StatusOr<InstanceId> PerceptualMemory::Teach(std::string_view label,
                                                   ObjectView view,
                                                   Provenance provenance) {
  provenance.event = LearningEvent::kTeach;
  return Store(label, std::move(view), std::move(provenance));
}

absl::StatusOr<InstanceId> PerceptualMemory::Correct(std::string_view label,
                                                     ObjectView view,
                                                     Provenance provenance) {
  provenance.event = LearningEvent::kCorrect;
  return Store(label, std::move(view), std::move(provenance));
}

absl::StatusOr<InstanceId> PerceptualMemory::Store(std::string_view label,
                                                   ObjectView view,
                                                   Provenance provenance) {
  if (absl::Status valid = ValidateLabel(label); !valid.ok()) return valid;
  if (absl::Status valid = ValidateView(view); !valid.ok()) return valid;
  const InstanceId id = AllocateId();
  const Instance instance{id, std::string(label), std::move(view),
                          std::move(provenance)};
  std::unique_lock lock(mutex_);
  AppendLocked({&instance, 1});
  lock.unlock();
  return id;
}

absl::Status PerceptualMemory::Insert(std::span<const Instance> instances) {
  // Validated on every core: a bulk load's batch holds a few MB of values.
  std::vector<absl::Status> invalid(instances.size());
  WorkerPool::Shared().ParallelFor(
      instances.size(),
      [&](size_t i) {
        const Instance& instance = instances[i];
        absl::Status valid = Validate(instance.label, instance.view);
        if (valid.ok() && instance.id < 1) {
          valid = absl::InvalidArgumentError(
              absl::StrCat("instance id is ", instance.id, "; ids start at 1"));
        }
        if (!valid.ok()) {
          invalid[i] = absl::Status(
              valid.code(),
              absl::StrCat("instance ", instance.id, ": ", valid.message()));
        }
      },
      kParallelRows);
  for (const absl::Status& status : invalid) {
    if (!status.ok()) return status;
  }
  std::vector<InstanceId> ids;
  ids.reserve(instances.size());
  for (const Instance& instance : instances) ids.push_back(instance.id);
  std::sort(ids.begin(), ids.end());
  if (auto twice = std::adjacent_find(ids.begin(), ids.end());
      twice != ids.end()) {
    return absl::AlreadyExistsError(
        absl::StrCat("instance ", *twice, " comes twice"));
  }
  std::unique_lock lock(mutex_);
  for (InstanceId id : ids) {
    if (row_of_id_.contains(id)) {
      return absl::AlreadyExistsError(
          absl::StrCat("instance ", id, " already exists"));
    }
  }
  if (ids.empty()) return absl::OkStatus();
  // Ids chosen elsewhere (storage, the write pipeline): never allocate them.
  ReserveIdsBelow(ids.back() + 1);
  AppendLocked(instances);
  return absl::OkStatus();
}

void PerceptualMemory::AppendLocked(std::span<const Instance> instances) {
  const size_t first = id_of_row_.size();
  for (const Instance& instance : instances) {
    auto [it, inserted] = category_index_.try_emplace(
        instance.label, static_cast<uint32_t>(category_names_.size()));
    if (inserted) {
      category_names_.push_back(instance.label);
      category_tallies_.emplace_back();
    }
    CategoryTally& tally = category_tallies_[it->second];
    ++tally.instances;
    ++tally.robots[instance.provenance.robot_id];
    row_of_id_[instance.id] = id_of_row_.size();
    id_of_row_.push_back(instance.id);
    category_of_row_.push_back(it->second);
    auto [robot, new_robot] =
        robot_index_.try_emplace(instance.provenance.robot_id,
                                 static_cast<uint32_t>(robot_names_.size()));
    if (new_robot) robot_names_.push_back(instance.provenance.robot_id);
    provenance_of_row_.push_back(RowProvenance{instance.provenance.unix_micros,
                                               robot->second,
                                               instance.provenance.event});
  }
  // The descriptors, copied and quantized on every core: most of a bulk
  // load's time, and its first touch of the rows' pages.
  const size_t n = instances.size();
  shapes_.Grow(n);
  colors_.Grow(n);
  if (l1_index_) l1_index_->Grow(n);
  if (color_index_) color_index_->Grow(n);
  WorkerPool::Shared().ParallelFor(
      n,
      [&](size_t i) {
        const ObjectView& view = instances[i].view;
        shapes_.Fill(first + i, view.shape);
        colors_.Fill(first + i, view.color);
        if (l1_index_) l1_index_->Set(first + i, view.shape);
        if (color_index_) color_index_->Set(first + i, view.color);
      },
      kParallelRows);
  if (BallsInUseLocked()) {
    for (size_t row = first; row < first + n; ++row) {
      balls_->Add(static_cast<uint32_t>(row), RowsLocked());
    }
    appended_since_numbering_ += n;
    RenumberIfScatteredLocked();
  }
}

RowValues PerceptualMemory::RowLocked(uint32_t row) const {
  RowValues values{shapes_.View(row), colors_.View(row)};
  // An indexed term's values are rebuilt, into this thread's own rows.
  thread_local std::vector<float> shape, color;
  if (l1_index_) {
    shape.resize(dimension_);
    l1_index_->Values(row, shape.data());
    values.shape = shape;
  }
  if (color_index_) {
    color.resize(color_dimension_);
    color_index_->Values(row, color.data());
    values.color = color;
  }
  return values;
}

BallIndex::RowSource PerceptualMemory::RowsLocked() const {
  return [this](uint32_t row) { return RowLocked(row); };
}

BallIndex::Estimate PerceptualMemory::EstimateLocked() const {
  if (!l1_index_) return nullptr;
  return [this](uint32_t pivot, std::span<const uint32_t> rows, float* out) {
    const float w = options_.color_weight;
    std::fill_n(out, rows.size(), 0.0f);
    std::vector<uint32_t> sad(rows.size());
    // step·SAD for each indexed term; an unindexed colour (a mean) exactly,
    // from RAM.
    const auto add = [&](const QuantizedL1Index& index, float weight) {
      const QuantizedL1Index::Query query = index.RowQuery(pivot);
      const QuantizedL1Index::Query* one[] = {&query};
      index.SumsOfAbsoluteDifferences(one, rows, sad.data());
      for (size_t i = 0; i < rows.size(); ++i) {
        out[i] += weight * index.step() * static_cast<float>(sad[i]);
      }
    };
    if (w < 1) add(*l1_index_, 1 - w);
    if (!(w > 0)) return;
    if (color_index_) {
      add(*color_index_, w);
      return;
    }
    for (size_t i = 0; i < rows.size(); ++i) {
      out[i] +=
          w * ColorDissimilarity(colors_.View(pivot), colors_.View(rows[i]),
                                 options_.color, options_.distance);
    }
  };
}

void PerceptualMemory::BeginBulkInsert() {
  std::unique_lock lock(mutex_);
  bulk_inserting_ = true;
  regrouped_.reset();  // EndBulkInsert groups and numbers every row anew
  renumbering_ = false;
}

void PerceptualMemory::EndBulkInsert() {
  std::unique_lock lock(mutex_);
  if (!bulk_inserting_) return;
  bulk_inserting_ = false;
  if (balls_) {
    balls_->Build(id_of_row_.size(), RowsLocked(), EstimateLocked());
    PermuteRowsLocked(balls_->NumberInBallOrder());
    appended_since_numbering_ = 0;
  }
}

void PerceptualMemory::SwapRowsLocked(uint32_t a, uint32_t b) {
  balls_->SwapRows(a, b);
  if (l1_index_) l1_index_->SwapRows(a, b);
  if (color_index_) color_index_->SwapRows(a, b);
  shapes_.SwapRows(a, b);
  colors_.SwapRows(a, b);
  category_of_row_.SwapRows(a, b);
  id_of_row_.SwapRows(a, b);
  provenance_of_row_.SwapRows(a, b);
  row_of_id_[id_of_row_[a]] = a;
  row_of_id_[id_of_row_[b]] = b;
}

void PerceptualMemory::PermuteRowsLocked(std::span<const uint32_t> order) {
  std::vector<uint32_t> inverse(order.size());
  for (size_t i = 0; i < order.size(); ++i) {
    inverse[order[i]] = static_cast<uint32_t>(i);
  }
  // Each index's rows on a core of their own: most of the bytes.
  WorkerPool::Shared().ParallelFor(3, [&](size_t part) {
    if (part == 0 && l1_index_) l1_index_->Permute(order, inverse);
    if (part == 1 && color_index_) color_index_->Permute(order, inverse);
    if (part == 2) {
      shapes_.Permute(order);
      colors_.Permute(order);
      category_of_row_.Permute(order);
      id_of_row_.Permute(order);
      provenance_of_row_.Permute(order);
      for (auto& [id, row] : row_of_id_) row = inverse[row];
    }
  });
}

void PerceptualMemory::RemoveRowLocked(size_t row) {
  const size_t last = id_of_row_.size() - 1;
  if (BallsInUseLocked()) {
    balls_->Remove(static_cast<uint32_t>(row));
    if (row != last) {
      balls_->Renumber(static_cast<uint32_t>(last), static_cast<uint32_t>(row));
    }
  }
  if (l1_index_) l1_index_->RemoveRow(row);
  if (color_index_) color_index_->RemoveRow(row);
  CategoryTally& tally = category_tallies_[category_of_row_[row]];
  --tally.instances;
  auto robot = tally.robots.find(robot_names_[provenance_of_row_[row].robot]);
  if (--robot->second == 0) tally.robots.erase(robot);
  row_of_id_.erase(id_of_row_[row]);
  shapes_.RemoveRow(row);
  colors_.RemoveRow(row);
  category_of_row_.RemoveRow(row);
  id_of_row_.RemoveRow(row);
  provenance_of_row_.RemoveRow(row);
  if (row != last) row_of_id_[id_of_row_[row]] = row;
  if (regrouped_ && row < regrouped_rows_) {
    // The last row (not yet regrouped: regrouped_rows_ <= last) now has
    // this number.
    regrouped_->Remove(static_cast<uint32_t>(row));
    if (row != last) regrouped_->Add(static_cast<uint32_t>(row), RowsLocked());
  }
  RegroupIfDegradedLocked();
}

void PerceptualMemory::RegroupIfDegradedLocked() {
  if (!BallsInUseLocked() || regrouped_ || !balls_->Degraded()) return;
  regrouped_ = std::make_unique<BallIndex>(options_, l1_index_.get(),
                                           color_index_.get());
  regrouped_rows_ = 0;
  renumbering_ = false;
  WakeUpkeepLocked();
}

void PerceptualMemory::RenumberIfScatteredLocked() {
  const size_t rows = id_of_row_.size();
  if (!BallsInUseLocked() || regrouped_ || renumbering_ ||
      rows < kRenumberMinRows || appended_since_numbering_ * 4 < rows) {
    return;
  }
  renumbering_ = true;
  renumber_ball_ = renumber_member_ = renumber_row_ = 0;
  appended_since_numbering_ = 0;
  WakeUpkeepLocked();
}

void PerceptualMemory::WakeUpkeepLocked() {
  {
    std::lock_guard lock(upkeep_mutex_);
    upkeep_wanted_ = true;
    if (!upkeeper_.joinable()) {
      upkeeper_ = std::thread([this] { UpkeepLoop(); });
    }
  }
  upkeep_cv_.notify_one();
}

void PerceptualMemory::UpkeepLoop() {
  const auto stop = [this] { return stopping_; };
  std::unique_lock signal(upkeep_mutex_);
  while (true) {
    upkeep_cv_.wait(signal, [this] { return stopping_ || upkeep_wanted_; });
    if (stopping_) return;
    upkeep_wanted_ = false;
    // Readers (and writers) have the memory's lock between the steps.
    do {
      signal.unlock();
      const bool more = UpkeepStep();
      signal.lock();
      if (!more) break;
    } while (!upkeep_cv_.wait_for(signal, pace_.pause, stop));
  }
}

bool PerceptualMemory::UpkeepStep() {
  std::unique_ptr<BallIndex> replaced;  // freed after the lock
  std::unique_lock lock(mutex_);
  if (regrouped_) return RegroupStepLocked(replaced);
  if (renumbering_) return RenumberStepLocked();
  return false;
}

bool PerceptualMemory::RegroupStepLocked(std::unique_ptr<BallIndex>& replaced) {
  const auto until = std::chrono::steady_clock::now() + pace_.hold;
  const size_t rows = id_of_row_.size();
  const size_t most = std::max<size_t>(1, pace_.rows);
  for (size_t added = 0; regrouped_rows_ < rows && added < most; ++added) {
    regrouped_->Add(static_cast<uint32_t>(regrouped_rows_++), RowsLocked());
    if (std::chrono::steady_clock::now() >= until) break;
  }
  if (regrouped_rows_ < rows) return true;
  replaced = std::move(balls_);
  balls_ = std::move(regrouped_);
  ++regroupings_;
  // The new balls' members lie anywhere: number them next.
  appended_since_numbering_ = rows;
  RenumberIfScatteredLocked();
  return renumbering_;
}

bool PerceptualMemory::RenumberStepLocked() {
  const auto until = std::chrono::steady_clock::now() + pace_.hold;
  const size_t rows = id_of_row_.size();
  const size_t most = std::max<size_t>(1, pace_.rows);
  // Members already in place cost a look each: a hold looks at a few times
  // as many as it moves.
  for (size_t moved = 0, looked = 0; moved < most && looked < 4 * most;
       ++looked) {
    if (renumber_ball_ >= balls_->ball_count() || renumber_row_ >= rows) {
      renumbering_ = false;
      ++renumberings_;
      return false;
    }
    const std::span<const BallIndex::Member> members =
        balls_->members(static_cast<uint32_t>(renumber_ball_));
    if (renumber_member_ >= members.size()) {
      ++renumber_ball_;
      renumber_member_ = 0;
      continue;
    }
    const uint32_t row = members[renumber_member_++].row;
    // A row below the cursor has its place (or came there by a deletion,
    // which moves the last row into a hole): it stays.
    if (row < renumber_row_) continue;
    if (row != renumber_row_) {
      SwapRowsLocked(row, static_cast<uint32_t>(renumber_row_));
      ++moved;
    }
    ++renumber_row_;
    // A Teach's apply waits for no more than one row's move.
    if (mutex_.WriterWaiting() || std::chrono::steady_clock::now() >= until) {
      break;
    }
  }
  return true;
}

size_t PerceptualMemory::BallsInRowOrder() const {
  std::shared_lock lock(mutex_);
  if (!balls_) return 0;
  size_t in_order = 0;
  for (uint32_t b = 0; b < balls_->ball_count(); ++b) {
    const std::span<const BallIndex::Member> members = balls_->members(b);
    const auto [low, high] = std::minmax_element(
        members.begin(), members.end(),
        [](const BallIndex::Member& x, const BallIndex::Member& y) {
          return x.row < y.row;
        });
    if (high->row - low->row + 1 == members.size()) ++in_order;
  }
  return in_order;
}

PerceptualMemory::BallStats PerceptualMemory::Balls() const {
  std::shared_lock lock(mutex_);
  BallStats stats;
  if (balls_) stats.balls = balls_->ball_count();
  stats.regrouping = regrouped_ != nullptr;
  stats.regroupings = regroupings_;
  stats.renumbering = renumbering_;
  stats.renumberings = renumberings_;
  return stats;
}

absl::Status PerceptualMemory::DeleteInstance(InstanceId id) {
  std::unique_lock lock(mutex_);
  auto it = row_of_id_.find(id);
  if (it == row_of_id_.end()) {
    return absl::NotFoundError(
        absl::StrCat("instance ", id, " does not exist"));
  }
  RemoveRowLocked(it->second);
  return absl::OkStatus();
}

absl::StatusOr<size_t> PerceptualMemory::ForgetCategory(
    std::string_view label) {
  std::unique_lock lock(mutex_);
  auto it = category_index_.find(std::string(label));
  if (it == category_index_.end() ||
      category_tallies_[it->second].instances == 0) {
    return absl::NotFoundError(
        absl::StrCat("category '", std::string(label), "' has no instance"));
  }
  const uint32_t category = it->second;
  const size_t forgotten = category_tallies_[category].instances;
  for (size_t row = id_of_row_.size(); row-- > 0;) {
    if (category_of_row_[row] == category) RemoveRowLocked(row);
  }
  return forgotten;
}

absl::StatusOr<RecognitionResult> PerceptualMemory::Recognize(
    const ObjectView& view, int top_k, const SearchParameters& parameters,
    SearchStats* stats) const {
  const RecognitionQuery query{&view, top_k, parameters};
  return std::move(RecognizeBatch({&query, 1}, stats).front());
}

absl::StatusOr<std::optional<float>> PerceptualMemory::NearestDistance(
    const ObjectView& view) const {
  absl::StatusOr<RecognitionResult> nearest = Recognize(view, 1);
  if (!nearest.ok()) return nearest.status();
  if (nearest->neighbours.empty()) return std::nullopt;
  return nearest->neighbours.front().distance;
}

std::vector<absl::StatusOr<RecognitionResult>> PerceptualMemory::RecognizeBatch(
    std::span<const RecognitionQuery> queries, SearchStats* stats) const {
  std::vector<absl::StatusOr<RecognitionResult>> results(
      queries.size(), absl::UnknownError("not recognized"));
  std::vector<size_t> valid;  // the queries to answer
  for (size_t q = 0; q < queries.size(); ++q) {
    if (absl::Status top_k = ValidateTopK(queries[q].top_k); !top_k.ok()) {
      results[q] = top_k;
    } else if (absl::Status view = ValidateView(*queries[q].view); !view.ok()) {
      results[q] = view;
    } else {
      valid.push_back(q);
    }
  }

  // The queries' codes need no lock: the indexes' layout never changes.
  // Only the balls read them (a scan measures every row).
  const bool balls = BallIndex::Applies(options_);
  std::vector<SearchQuery> search_queries;
  for (const size_t q : valid) {
    const ObjectView& view = *queries[q].view;
    search_queries.push_back(SearchQuery{
        view.shape, std::span<const float>(view.color).first(color_dimension_),
        balls && l1_index_ ? l1_index_->Quantize(view.shape)
                           : QuantizedL1Index::Query{},
        balls && color_index_ ? color_index_->Quantize(view.color)
                              : QuantizedL1Index::Query{}});
  }
  std::vector<SearchStats> query_stats(valid.size());
  std::shared_lock lock(mutex_);
  const SearchRows rows = SearchRowsLocked();
  const BallSearch ball_search(rows, options_);
  const ScanSearch scan(rows, options_);
  const MemorySearch& search =
      BallsInUseLocked() ? static_cast<const MemorySearch&>(ball_search) : scan;
  WorkerPool::Shared().ParallelFor(valid.size(), [&](size_t v) {
    const RecognitionQuery& query = queries[valid[v]];
    TopKResults found(static_cast<size_t>(query.top_k));
    search.Search(search_queries[v], FilterLocked(query.parameters), found,
                  query_stats[v]);
    results[valid[v]] = ResultLocked(found);
  });
  if (stats != nullptr) {
    for (const SearchStats& s : query_stats) *stats += s;
  }
  return results;
}

SearchRows PerceptualMemory::SearchRowsLocked() const {
  return SearchRows{id_of_row_.size(), &id_of_row_,        balls_.get(),
                    l1_index_.get(),   color_index_.get(), &shapes_,
                    &colors_,          RowsLocked()};
}

RowFilter PerceptualMemory::FilterLocked(
    const SearchParameters& parameters) const {
  if (!parameters.filters()) return nullptr;
  // Per category or robot number, whether it is admitted; unset admits all.
  const auto admitted = [](const std::vector<std::string>& names,
                           const auto& index, size_t count) {
    std::optional<std::vector<bool>> numbers;
    if (names.empty()) return numbers;
    numbers.emplace(count, false);
    for (const std::string& name : names) {
      if (auto it = index.find(name); it != index.end()) {
        (*numbers)[it->second] = true;
      }
    }
    return numbers;
  };
  return [this,
          categories = admitted(parameters.categories, category_index_,
                                category_names_.size()),
          robots = admitted(parameters.robots, robot_index_,
                            robot_names_.size())](uint32_t row) {
    return (!categories || (*categories)[category_of_row_[row]]) &&
           (!robots || (*robots)[provenance_of_row_[row].robot]);
  };
}

RecognitionResult PerceptualMemory::ResultLocked(
    const TopKResults& found) const {
  RecognitionResult result;
  for (const TopKResults::Entry& entry : found.entries()) {
    result.neighbours.push_back(
        Neighbour{entry.key, category_names_[category_of_row_[entry.row]],
                  entry.distance});
  }
  if (!result.neighbours.empty()) {
    result.distance = result.neighbours.front().distance;
    result.known = !options_.unknown_threshold ||
                   result.distance <= *options_.unknown_threshold;
    if (result.known) result.label = result.neighbours.front().label;
  }
  return result;
}

absl::StatusOr<Instance> PerceptualMemory::GetInstance(InstanceId id) const {
  std::shared_lock lock(mutex_);
  auto it = row_of_id_.find(id);
  if (it == row_of_id_.end()) {
    return absl::NotFoundError(
        absl::StrCat("instance ", id, " does not exist"));
  }
  const size_t row = it->second;
  Instance instance;
  instance.id = id;
  instance.label = category_names_[category_of_row_[row]];
  const RowValues values = RowLocked(static_cast<uint32_t>(row));
  instance.view.shape.assign(values.shape.begin(), values.shape.end());
  instance.view.color.assign(values.color.begin(), values.color.end());
  const RowProvenance& provenance = provenance_of_row_[row];
  instance.provenance = Provenance{robot_names_[provenance.robot],
                                   provenance.unix_micros, provenance.event};
  return instance;
}

std::vector<CategorySummary> PerceptualMemory::Categories() const {
  std::shared_lock lock(mutex_);
  std::vector<CategorySummary> categories;
  for (size_t i = 0; i < category_names_.size(); ++i) {
    const CategoryTally& tally = category_tallies_[i];
    if (tally.instances == 0) continue;
    CategorySummary& summary = categories.emplace_back();
    summary.name = category_names_[i];
    summary.instance_count = tally.instances;
    for (const auto& [robot, count] : tally.robots) {
      summary.robots.push_back(robot);
    }
  }
  std::sort(categories.begin(), categories.end(),
            [](const CategorySummary& a, const CategorySummary& b) {
              return a.name < b.name;
            });
  return categories;
}

size_t PerceptualMemory::size() const {
  std::shared_lock lock(mutex_);
  return id_of_row_.size();
}

size_t PerceptualMemory::DescriptorBytes() const {
  std::shared_lock lock(mutex_);
  return shapes_.bytes() + colors_.bytes() +
         (l1_index_ ? l1_index_->bytes() : 0) +
         (color_index_ ? color_index_->bytes() : 0) +
         (balls_ ? balls_->bytes() : 0);
}

}  // namespace objmem
