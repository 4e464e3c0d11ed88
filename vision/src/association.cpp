#include "coopnav/vision/association.hpp"

#include <Eigen/LU>
#include <cmath>
#include <limits>

namespace coopnav::vision {

std::vector<int> assign_global(const Eigen::MatrixXd& cost, double miss_cost, double infeasible_cost) {
  const int n = static_cast<int>(cost.rows()), m = static_cast<int>(cost.cols());
  std::vector<int> result(static_cast<std::size_t>(n), -1);
  if (n == 0) return result;
  // Columns: the m detections, then one "miss" column per row. Rows <= columns.
  const int cols = m + n;
  auto c = [&](int i, int j) {
    if (j < m) {
      const double v = cost(i, j);
      return std::isfinite(v) && v < infeasible_cost ? v : infeasible_cost;
    }
    return miss_cost;
  };
  // Hungarian algorithm with potentials (1-based), O(n^2 (n + m)).
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(static_cast<std::size_t>(n + 1), 0.0), v(static_cast<std::size_t>(cols + 1), 0.0);
  std::vector<int> p(static_cast<std::size_t>(cols + 1), 0), way(static_cast<std::size_t>(cols + 1), 0);
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::vector<double> minv(static_cast<std::size_t>(cols + 1), inf);
    std::vector<char> used(static_cast<std::size_t>(cols + 1), 0);
    do {
      used[static_cast<std::size_t>(j0)] = 1;
      const int i0 = p[static_cast<std::size_t>(j0)];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= cols; ++j) {
        if (used[static_cast<std::size_t>(j)]) continue;
        const double cur =
            c(i0 - 1, j - 1) - u[static_cast<std::size_t>(i0)] - v[static_cast<std::size_t>(j)];
        if (cur < minv[static_cast<std::size_t>(j)]) {
          minv[static_cast<std::size_t>(j)] = cur;
          way[static_cast<std::size_t>(j)] = j0;
        }
        if (minv[static_cast<std::size_t>(j)] < delta) {
          delta = minv[static_cast<std::size_t>(j)];
          j1 = j;
        }
      }
      for (int j = 0; j <= cols; ++j) {
        if (used[static_cast<std::size_t>(j)]) {
          u[static_cast<std::size_t>(p[static_cast<std::size_t>(j)])] += delta;
          v[static_cast<std::size_t>(j)] -= delta;
        } else {
          minv[static_cast<std::size_t>(j)] -= delta;
        }
      }
      j0 = j1;
    } while (p[static_cast<std::size_t>(j0)] != 0);
    do {
      const int j1 = way[static_cast<std::size_t>(j0)];
      p[static_cast<std::size_t>(j0)] = p[static_cast<std::size_t>(j1)];
      j0 = j1;
    } while (j0 != 0);
  }
  for (int j = 1; j <= m; ++j) {
    const int i = p[static_cast<std::size_t>(j)];
    if (i > 0 && c(i - 1, j - 1) < infeasible_cost) result[static_cast<std::size_t>(i - 1)] = j - 1;
  }
  return result;
}

double mahalanobis2(const Eigen::Vector2d& z, const Eigen::Matrix2d& R, const Eigen::Vector2d& zp,
                    const Eigen::Matrix2d& P) {
  const Eigen::Matrix2d S = R + P;
  const Eigen::Vector2d d = z - zp;
  const double det = S.determinant();
  if (!(det > 0.0) || !d.allFinite()) return std::numeric_limits<double>::infinity();
  return d.dot(S.inverse() * d);
}

}  // namespace coopnav::vision
