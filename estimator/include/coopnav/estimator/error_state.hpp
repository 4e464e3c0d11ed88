// Layout of the filter's error state, eq. (1) of the paper plus the receiver clock:
// dp = [d lat (rad), d lon (rad), d h (m)], dv_ned (m/s), rho (attitude error in NED, rad),
// db_a (body, m/s^2), db_g (body, rad/s), d clock bias (m), d clock drift (m/s).
// Every error is "true minus estimated"; rho follows C_n^b(true) = C_n^b(est) (I - [rho x]).
#pragma once

#include <Eigen/Core>

namespace coopnav::estimator {

inline constexpr int kErrorStateDim = 17;

namespace error_index {
inline constexpr int kPosition = 0;     // d lat, d lon, d h
inline constexpr int kVelocity = 3;     // dv north, east, down
inline constexpr int kAttitude = 6;     // rho north, east, down
inline constexpr int kAccelBias = 9;    // body axes
inline constexpr int kGyroBias = 12;    // body axes
inline constexpr int kClockBias = 15;   // receiver clock bias, m
inline constexpr int kClockDrift = 16;  // receiver clock drift, m/s
}  // namespace error_index

using ErrorVector = Eigen::Matrix<double, kErrorStateDim, 1>;
using ErrorCovariance = Eigen::Matrix<double, kErrorStateDim, kErrorStateDim>;

}  // namespace coopnav::estimator
