#ifndef OBJMEM_TRACKING_LINEAR_ASSIGNMENT_H_
#define OBJMEM_TRACKING_LINEAR_ASSIGNMENT_H_

#include <limits>
#include <vector>

namespace objmem {

// A pair that may not be assigned.
inline constexpr double kForbidden = std::numeric_limits<double>::infinity();

// The one-to-one assignment of rows to columns that pairs as many rows as
// the allowed pairs permit and, among those, has the least total cost (the
// Hungarian method, Kuhn 1955, with Jonker and Volgenant's shortest
// augmenting paths): `cost[r][c]` for every row r and column c, each finite
// or forbidden (kForbidden, or any value that is not finite). Returns, per row,
// its column or -1. Every row must have as many costs as the first; O(n²·m) for
// n = min(rows, columns). Deterministic: equal inputs give equal outputs.
std::vector<int> AssignLeastCost(const std::vector<std::vector<double>>& cost);

}  // namespace objmem

#endif  // OBJMEM_TRACKING_LINEAR_ASSIGNMENT_H_
