// Global assignment of detections to deputies: minimum total cost over all rows at once (Hungarian
// algorithm), each row may stay unassigned at `miss_cost`. Not greedy: two deputies crossing keep
// their IDs when the nearest detection of one is the true one of the other.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace coopnav::vision {

// cost(i, j): cost of giving column j to row i; entries >= infeasible_cost are forbidden (gated
// out). Returns, per row, the assigned column or -1.
std::vector<int> assign_global(const Eigen::MatrixXd& cost, double miss_cost, double infeasible_cost = 1e12);

// Squared Mahalanobis distance of a detection from a prediction.
double mahalanobis2(const Eigen::Vector2d& detection_px, const Eigen::Matrix2d& detection_cov,
                    const Eigen::Vector2d& predicted_px, const Eigen::Matrix2d& predicted_cov);

}  // namespace coopnav::vision
