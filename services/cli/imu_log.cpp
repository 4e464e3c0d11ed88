#include "imu_log.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <stdexcept>
#include <string_view>

#include "coopnav/core/units.hpp"
#include "coopnav/estimator/nav_state.hpp"
#include "coopnav/gnss/time.hpp"

namespace coopnav::cli {
namespace {

enum class LineKind { sample, malformed, non_finite };

// Splits "a, b, c" into numbers; fails on anything that is not a complete number.
LineKind parse_fields(std::string_view line, double* out, int min_fields, int max_fields, int* count) {
  *count = 0;
  bool finite = true;
  while (true) {
    while (!line.empty() && (line.front() == ' ' || line.front() == '\t')) line.remove_prefix(1);
    const std::size_t comma = line.find(',');
    std::string_view field = line.substr(0, comma);
    while (!field.empty() && (field.back() == ' ' || field.back() == '\t' || field.back() == '\r'))
      field.remove_suffix(1);
    if (field.empty() || *count >= max_fields) return LineKind::malformed;
    double v = 0.0;
    const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), v);
    if (ec != std::errc() || end != field.data() + field.size()) {
      // from_chars reads "nan" and "inf"; anything else that is not a number is malformed.
      return LineKind::malformed;
    }
    if (!std::isfinite(v)) finite = false;
    out[(*count)++] = v;
    if (comma == std::string_view::npos) break;
    line.remove_prefix(comma + 1);
  }
  if (*count < min_fields) return LineKind::malformed;
  return finite ? LineKind::sample : LineKind::non_finite;
}

int week_from_comment(std::string_view line) {
  const std::size_t at = line.find("GPS week ");
  if (at == std::string_view::npos) return 0;
  const std::string_view rest = line.substr(at + 9);
  int week = 0;
  const auto [end, ec] = std::from_chars(rest.data(), rest.data() + rest.size(), week);
  return ec == std::errc() && end != rest.data() ? week : 0;
}

}  // namespace

ImuLog read_imu_log(const std::string& path, const ImuLogOptions& options) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot be read");
  ImuLog log;
  log.gps_week = options.gps_week;
  std::string line;
  bool header_allowed = true;
  std::int64_t last_ns = 0;
  auto reject = [&](std::uint64_t& counter, const char* reason) {
    ++counter;
    if (log.first_rejection.empty())
      log.first_rejection = "line " + std::to_string(log.counters.lines) + ": " + reason;
  };
  while (std::getline(in, line)) {
    ++log.counters.lines;
    if (line.empty() || line == "\r") continue;
    if (line.front() == '#') {
      if (log.gps_week == 0) log.gps_week = week_from_comment(line);
      continue;
    }
    const char c = line.front();
    const bool numeric_start = (c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.' || c == ' ';
    if (header_allowed && !numeric_start) {  // the column names
      header_allowed = false;
      continue;
    }
    header_allowed = false;
    double v[8];
    int n = 0;
    const LineKind kind = parse_fields(line, v, 7, 8, &n);
    if (kind == LineKind::malformed) {
      reject(log.counters.malformed, "not 7 or 8 numbers");
      continue;
    }
    if (kind == LineKind::non_finite) {
      reject(log.counters.non_finite, "NaN or Inf");
      continue;
    }
    if (log.gps_week <= 0) {
      throw std::runtime_error(path + ": no GPS week (give --week, or a '# GPS week N' comment line)");
    }
    ImuLogSample s;
    s.t_gps_ns = gnss::gps_time_from_week_tow(log.gps_week, v[0] + options.time_offset_s);
    if (!log.samples.empty() && s.t_gps_ns <= last_ns) {
      reject(log.counters.backwards, "stamp not after the previous sample's");
      continue;
    }
    s.specific_force_b_mps2 = options.C_bs * Eigen::Vector3d(v[1], v[2], v[3]);
    s.angular_rate_b_radps = options.C_bs * Eigen::Vector3d(v[4], v[5], v[6]);
    s.sensor_counter = n == 8 && v[7] >= 0.0 ? static_cast<std::uint64_t>(v[7]) : log.counters.lines;
    last_ns = s.t_gps_ns;
    log.samples.push_back(s);
  }
  log.counters.samples = log.samples.size();
  return log;
}

Eigen::Matrix3d sensor_to_body_from_rpy_deg(double roll_deg, double pitch_deg, double yaw_deg) {
  using core::kDeg_rad;
  return estimator::q_nb_from_euler_321(yaw_deg * kDeg_rad, pitch_deg * kDeg_rad, roll_deg * kDeg_rad)
      .toRotationMatrix()
      .transpose();
}

}  // namespace coopnav::cli
