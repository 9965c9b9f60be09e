#include "tracking/linear_assignment.h"

#include <algorithm>
#include <cmath>

namespace objmem {
namespace {

// Solves rows <= columns with every pair finite: the classic potentials
// form, 1-based inside.
std::vector<int> Solve(const std::vector<std::vector<double>>& a) {
  const int n = static_cast<int>(a.size());
  const int m = static_cast<int>(a[0].size());
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0), v(m + 1, 0), least(m + 1);
  std::vector<int> row_of(m + 1, 0), way(m + 1, 0);
  std::vector<char> used(m + 1);
  for (int i = 1; i <= n; ++i) {
    row_of[0] = i;
    int column = 0;
    std::fill(least.begin(), least.end(), inf);
    std::fill(used.begin(), used.end(), 0);
    do {
      used[column] = 1;
      const int row = row_of[column];
      double delta = inf;
      int next = 0;
      for (int j = 1; j <= m; ++j) {
        if (used[j]) continue;
        const double reduced = a[row - 1][j - 1] - u[row] - v[j];
        if (reduced < least[j]) {
          least[j] = reduced;
          way[j] = column;
        }
        if (least[j] < delta) {
          delta = least[j];
          next = j;
        }
      }
      for (int j = 0; j <= m; ++j) {
        if (used[j]) {
          u[row_of[j]] += delta;
          v[j] -= delta;
        } else {
          least[j] -= delta;
        }
      }
      column = next;
    } while (row_of[column] != 0);
    do {
      const int previous = way[column];
      row_of[column] = row_of[previous];
      column = previous;
    } while (column != 0);
  }
  std::vector<int> assigned(n, -1);
  for (int j = 1; j <= m; ++j) {
    if (row_of[j] != 0) assigned[row_of[j] - 1] = j - 1;
  }
  return assigned;
}

}  // namespace

std::vector<int> AssignLeastCost(const std::vector<std::vector<double>>& cost) {
  const size_t rows = cost.size();
  if (rows == 0) return {};
  const size_t columns = cost[0].size();
  std::vector<int> assigned(rows, -1);
  if (columns == 0) return assigned;
  // A forbidden pair costs more than every allowed pair together, so that
  // the least total first pairs as many rows as it can.
  double total = 1;
  for (const std::vector<double>& row : cost) {
    for (double value : row) {
      if (std::isfinite(value)) total += std::abs(value);
    }
  }
  const double forbidden = 2 * total;
  const bool transpose = rows > columns;
  const size_t n = transpose ? columns : rows;
  const size_t m = transpose ? rows : columns;
  std::vector<std::vector<double>> a(n, std::vector<double>(m));
  for (size_t r = 0; r < rows; ++r) {
    for (size_t c = 0; c < columns; ++c) {
      const double value = std::isfinite(cost[r][c]) ? cost[r][c] : forbidden;
      (transpose ? a[c][r] : a[r][c]) = value;
    }
  }
  const std::vector<int> solved = Solve(a);
  for (size_t i = 0; i < n; ++i) {
    if (solved[i] < 0) continue;
    const size_t r = transpose ? static_cast<size_t>(solved[i]) : i;
    const size_t c = transpose ? i : static_cast<size_t>(solved[i]);
    if (std::isfinite(cost[r][c])) assigned[r] = static_cast<int>(c);
  }
  return assigned;
}

}  // namespace objmem
