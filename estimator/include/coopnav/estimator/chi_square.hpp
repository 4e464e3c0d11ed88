// Chi-square distribution: CDF and quantile, used to size the innovation gates.
#pragma once

namespace coopnav::estimator {

double chi_square_cdf(double x, int dof);
// x with chi_square_cdf(x, dof) = probability (0 < probability < 1).
double chi_square_quantile(double probability, int dof);

}  // namespace coopnav::estimator
