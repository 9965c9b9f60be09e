#ifndef OBJMEM_TRACKING_LABEL_FUSION_H_
#define OBJMEM_TRACKING_LABEL_FUSION_H_

#include <deque>
#include <string>
#include <vector>

#include "memory/perceptual_memory.h"

namespace objmem {

// How much a view, or a track's views together, speak for one category.
struct CategoryEvidence {
  std::string label;
  double evidence = 0;
};

// One view's evidence from its recognition (TrackerOptions'
// fusion_temperature): the categories among its neighbours, each
// exp(−(d_c − d_1) / (temperature · d_1)) normalized to sum 1, largest
// first (ties by label). d_c is the nearest distance of category c, d_1 the
// nearest of all (taken as at least 1e-6), and every category of the memory
// not among the neighbours is at least as far as the farthest of them, so
// one neighbour of one category is all its evidence. Empty for an unknown
// answer (no neighbour, or beyond the memory's threshold): a view that
// speaks for nothing. Neighbours whose distance is not finite and >= 0 are
// left out.
std::vector<CategoryEvidence> ViewEvidence(const RecognitionResult& result,
                                           double temperature);

// A track's fused label: the category with the largest mean evidence over
// its last `window` views, with hysteresis (TrackerOptions' fusion_*). Its
// confidence is that mean: the share of the views' evidence that speaks
// for it, views that spoke for nothing included.
//
// Not thread-safe: one per track, used by its session.
class LabelFusion {
 public:
  LabelFusion(int window, double hysteresis)
      : window_(window), hysteresis_(hysteresis) {}

  // A new view's evidence (ViewEvidence; empty when it spoke for nothing);
  // the oldest view leaves the window when it is full.
  void Add(std::vector<CategoryEvidence> view);

  // The track was taught `label`: every view in the window now speaks for
  // it alone (its views are the memory's instances of it from now on), so
  // the next frame says `label` without waiting for new evidence.
  void Teach(const std::string& label);

  // Empty until a view spoke for a category.
  const std::string& label() const { return label_; }
  double confidence() const { return confidence_; }
  // Each category's mean evidence over the window, largest first (ties by
  // label): the votes behind the fused label.
  const std::vector<CategoryEvidence>& votes() const { return votes_; }

 private:
  void Fuse();

  const size_t window_;
  const double hysteresis_;
  std::deque<std::vector<CategoryEvidence>> views_;
  std::vector<CategoryEvidence> votes_;
  std::string label_;
  double confidence_ = 0;
};

}  // namespace objmem

#endif  // OBJMEM_TRACKING_LABEL_FUSION_H_
