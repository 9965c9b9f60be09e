#include "tracking/label_fusion.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

namespace objmem {
namespace {

void SortLargestFirst(std::vector<CategoryEvidence>& evidence) {
  std::sort(evidence.begin(), evidence.end(),
            [](const CategoryEvidence& a, const CategoryEvidence& b) {
              return a.evidence > b.evidence ||
                     (a.evidence == b.evidence && a.label < b.label);
            });
}

}  // namespace

std::vector<CategoryEvidence> ViewEvidence(const RecognitionResult& result,
                                           double temperature) {
  if (!result.known) return {};
  // A distance that is not a finite value >= 0 measures nothing (the
  // memory's never are; the check keeps a caller's mistake from spreading).
  std::map<std::string, float> nearest;  // per category
  for (const Neighbour& neighbour : result.neighbours) {
    if (!std::isfinite(neighbour.distance) || neighbour.distance < 0) {
      continue;
    }
    auto [at, inserted] = nearest.emplace(neighbour.label, neighbour.distance);
    if (!inserted) at->second = std::min(at->second, neighbour.distance);
  }
  if (nearest.empty()) return {};
  float least = std::numeric_limits<float>::infinity();
  for (const auto& [label, distance] : nearest) {
    least = std::min(least, distance);
  }
  const double d1 = std::max(static_cast<double>(least), 1e-6);
  std::vector<CategoryEvidence> evidence;
  double total = 0;
  for (const auto& [label, distance] : nearest) {
    const double weight = std::exp(-(distance - d1) / (temperature * d1));
    evidence.push_back({label, weight});
    total += weight;
  }
  for (CategoryEvidence& category : evidence) category.evidence /= total;
  SortLargestFirst(evidence);
  return evidence;
}

void LabelFusion::Add(std::vector<CategoryEvidence> view) {
  views_.push_back(std::move(view));
  if (views_.size() > window_) views_.pop_front();
  Fuse();
}

void LabelFusion::Teach(const std::string& label) {
  for (std::vector<CategoryEvidence>& view : views_) view = {{label, 1}};
  label_ = label;
  Fuse();
}

void LabelFusion::Fuse() {
  std::map<std::string, double> sums;
  for (const std::vector<CategoryEvidence>& view : views_) {
    for (const CategoryEvidence& category : view) {
      sums[category.label] += category.evidence;
    }
  }
  votes_.clear();
  const double views = static_cast<double>(views_.size());
  for (const auto& [label, sum] : sums) votes_.push_back({label, sum / views});
  SortLargestFirst(votes_);
  if (votes_.empty()) {
    confidence_ = 0;
    return;
  }
  auto current = std::find_if(
      votes_.begin(), votes_.end(),
      [this](const CategoryEvidence& vote) { return vote.label == label_; });
  const double held = current == votes_.end() ? 0 : current->evidence;
  if (label_.empty() || votes_.front().evidence > held + hysteresis_) {
    label_ = votes_.front().label;
    confidence_ = votes_.front().evidence;
  } else {
    confidence_ = held;
  }
}

}  // namespace objmem
