#include "coopnav/services/trajectory.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "coopnav/core/earth.hpp"
#include "coopnav/core/units.hpp"
#include "coopnav/gnss/solution_file.hpp"
#include "coopnav/v1/nav_state.pb.h"

namespace coopnav::services {
namespace {

constexpr const char* kCsvHeader =
    "t_gps_ns,mode,lat_deg,lon_deg,height_m,vn_mps,ve_mps,vd_mps,heading_deg,pitch_deg,roll_deg,"
    "sigma_n_m,sigma_e_m,sigma_d_m,sigma_heading_deg\n";

const char* mode_name(TrajectoryMode m) {
  switch (m) {
    case TrajectoryMode::aligning:
      return "aligning";
    case TrajectoryMode::navigating:
      return "navigating";
    case TrajectoryMode::degraded:
      return "degraded";
    case TrajectoryMode::failed:
      return "failed";
  }
  return "navigating";
}

bool ends_with(const std::string& s, std::string_view tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// [heading, pitch, roll] of C_b^n = Rz(heading) Ry(pitch) Rx(roll).
Eigen::Vector3d euler_321_rad(const Eigen::Quaterniond& q_nb) {
  const Eigen::Matrix3d C = q_nb.normalized().toRotationMatrix();
  return {std::atan2(C(1, 0), C(0, 0)), std::asin(std::clamp(-C(2, 0), -1.0, 1.0)),
          std::atan2(C(2, 1), C(2, 2))};
}

double sd(double variance) { return std::sqrt(std::max(0.0, variance)); }

std::string gps_seconds(std::int64_t t_ns) {
  char buf[48];
  const long long s = t_ns / 1'000'000'000, ns = t_ns % 1'000'000'000;
  std::snprintf(buf, sizeof buf, "%lld.%09lld", s - (ns < 0 ? 1 : 0), ns < 0 ? ns + 1'000'000'000 : ns);
  return buf;
}

}  // namespace

TrajectoryFormat trajectory_format(std::string_view name, const std::string& path) {
  if (name == "csv") return TrajectoryFormat::csv;
  if (name == "tum") return TrajectoryFormat::tum;
  if (name == "pos") return TrajectoryFormat::pos;
  if (!name.empty() && name != "auto")
    throw std::invalid_argument("trajectory format '" + std::string(name) + "' is not csv, tum, pos or auto");
  if (ends_with(path, ".tum")) return TrajectoryFormat::tum;
  if (ends_with(path, ".pos")) return TrajectoryFormat::pos;
  return TrajectoryFormat::csv;
}

const char* to_string(TrajectoryFormat f) {
  return f == TrajectoryFormat::tum ? "tum" : f == TrajectoryFormat::pos ? "pos" : "csv";
}

void set_covariance_from_error_state(TrajectorySample& s, const Eigen::Matrix<double, 6, 6>& P) {
  const double lat = s.position.lat_rad, h = s.position.height_m;
  const auto r = core::earth::radii_of_curvature(lat);
  // d north = (M + h) dlat, d east = (N + h) cos(lat) dlon, d down = -dh.
  const Eigen::Vector3d J((r.meridian_m + h), (r.transverse_m + h) * std::cos(lat), -1.0);
  s.P_r_ned_m2 = J.asDiagonal() * P.topLeftCorner<3, 3>() * J.asDiagonal();
  s.P_v_ned_m2 = P.bottomRightCorner<3, 3>();
}

TrajectorySample trajectory_sample(const v1::NavState& m) {
  TrajectorySample s;
  s.t_gps_ns = m.header().t_gps_ns();
  s.mode = m.mode() == v1::NAV_MODE_ALIGNING   ? TrajectoryMode::aligning
           : m.mode() == v1::NAV_MODE_DEGRADED ? TrajectoryMode::degraded
           : m.mode() == v1::NAV_MODE_FAILED   ? TrajectoryMode::failed
                                               : TrajectoryMode::navigating;
  s.position = {m.position().lat_rad(), m.position().lon_rad(), m.position().height_m()};
  s.v_ned_mps = {m.v_ned_mps().x(), m.v_ned_mps().y(), m.v_ned_mps().z()};
  s.q_nb = Eigen::Quaterniond(m.q_nb().w(), m.q_nb().x(), m.q_nb().y(), m.q_nb().z());
  if (s.q_nb.norm() < 0.5) s.q_nb = Eigen::Quaterniond::Identity();  // absent: no attitude known
  const auto& c = m.error_covariance();
  const int n = static_cast<int>(c.rows());
  if (n >= 9 && static_cast<int>(c.cols()) == n && c.values_size() == n * n) {
    Eigen::Matrix<double, 6, 6> P;
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) P(i, j) = c.values(i * n + j);
    set_covariance_from_error_state(s, P);
    s.heading_sigma_rad = sd(c.values(8 * n + 8));
  }
  return s;
}

std::optional<core::Geodetic> tum_origin_of(std::string_view first_line) {
  const auto at = first_line.find("origin_lat_deg=");
  if (at == std::string_view::npos) return std::nullopt;
  const std::string rest(first_line.substr(at));
  double lat = 0, lon = 0, h = 0;
  if (std::sscanf(rest.c_str(), "origin_lat_deg=%lf origin_lon_deg=%lf origin_height_m=%lf", &lat, &lon,
                  &h) != 3)
    return std::nullopt;
  return core::Geodetic{lat * core::kDeg_rad, lon * core::kDeg_rad, h};
}

TrajectoryWriter::TrajectoryWriter(const std::string& path, TrajectoryOptions options)
    : options_(std::move(options)), file_(path, options_.file) {
  header_due_ = file_.size_at_open() == 0;
  if (!header_due_ && options_.format == TrajectoryFormat::tum) {
    const std::string head = file_.read_existing(512);
    const auto origin = tum_origin_of(head.substr(0, head.find('\n')));
    if (!origin)
      throw std::runtime_error(path +
                               ": its first line names no origin (origin_lat_deg=...): not a coopnav TUM "
                               "file to append to");
    options_.tum_origin = origin;  // the file's frame, whatever was asked
  }
  if (!header_due_ && options_.format != TrajectoryFormat::csv)
    file_.write(std::string(options_.format == TrajectoryFormat::tum ? "#" : "%") +
                " appended after a restart\n");
}

void TrajectoryWriter::write(const TrajectorySample& s) {
  if (header_due_) {
    header_due_ = false;
    std::string h;
    switch (options_.format) {
      case TrajectoryFormat::csv:
        h = kCsvHeader;
        break;
      case TrajectoryFormat::tum: {
        if (!options_.tum_origin) options_.tum_origin = s.position;
        const core::Geodetic& o = *options_.tum_origin;
        char buf[256];
        std::snprintf(
            buf, sizeof buf,
            "# coopnav trajectory (TUM: t tx ty tz qx qy qz qw), t GPS s, NED frame tangent at "
            "origin_lat_deg=%.10f origin_lon_deg=%.10f origin_height_m=%.4f, body forward-right-down\n",
            o.lat_rad / core::kDeg_rad, o.lon_rad / core::kDeg_rad, o.height_m);
        h = buf;
        break;
      }
      case TrajectoryFormat::pos:
        h = gnss::solution_file_header(options_.program);
        break;
    }
    file_.write(std::move(h));
  }
  file_.write(line(s));
}

std::string TrajectoryWriter::line(const TrajectorySample& s) {
  char buf[512];
  const core::Geodetic& p = s.position;
  switch (options_.format) {
    case TrajectoryFormat::csv: {
      const Eigen::Vector3d e = euler_321_rad(s.q_nb) / core::kDeg_rad;
      std::snprintf(buf, sizeof buf,
                    "%lld,%s,%.9f,%.9f,%.3f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.3f,%.3f,%.3f,%.4f\n",
                    static_cast<long long>(s.t_gps_ns), mode_name(s.mode), p.lat_rad / core::kDeg_rad,
                    p.lon_rad / core::kDeg_rad, p.height_m, s.v_ned_mps.x(), s.v_ned_mps.y(), s.v_ned_mps.z(),
                    e.x(), e.y(), e.z(), sd(s.P_r_ned_m2(0, 0)), sd(s.P_r_ned_m2(1, 1)),
                    sd(s.P_r_ned_m2(2, 2)), s.heading_sigma_rad / core::kDeg_rad);
      return buf;
    }
    case TrajectoryFormat::tum: {
      const core::Geodetic& o = *options_.tum_origin;
      const Eigen::Vector3d r = core::ned_from_ecef(core::ecef_from_geodetic(p), o);
      // The body attitude in the origin's NED frame: C_tb = C_ne(origin) C_en(here) C_nb.
      const Eigen::Matrix3d C_tn = core::C_ne(o.lat_rad, o.lon_rad) * core::C_en(p.lat_rad, p.lon_rad);
      Eigen::Quaterniond q(C_tn * s.q_nb.normalized().toRotationMatrix());
      q.normalize();
      if (q.w() < 0) q.coeffs() = -q.coeffs();  // one sign for one attitude
      std::snprintf(buf, sizeof buf, "%s %.4f %.4f %.4f %.9f %.9f %.9f %.9f\n",
                    gps_seconds(s.t_gps_ns).c_str(), r.x(), r.y(), r.z(), q.x(), q.y(), q.z(), q.w());
      return buf;
    }
    case TrajectoryFormat::pos: {
      gnss::Solution g;
      g.t_gps_ns = s.t_gps_ns;
      g.r_e_m = core::ecef_from_geodetic(p);
      const Eigen::Matrix3d C = core::C_en(p.lat_rad, p.lon_rad);
      g.v_e_mps = C * s.v_ned_mps;
      g.P_r_e_m2 = C * s.P_r_ned_m2 * C.transpose();
      g.P_v_e_m2 = C * s.P_v_ned_m2 * C.transpose();
      // Navigating (or aligning) on code pseudoranges is RTKLIB's single class; without aiding
      // for too long, its dead reckoning class; a failed filter writes no line.
      g.quality = s.mode == TrajectoryMode::failed     ? gnss::SolutionQuality::none
                  : s.mode == TrajectoryMode::degraded ? gnss::SolutionQuality::dead_reckoning
                                                       : gnss::SolutionQuality::single;
      return gnss::solution_line(g);
    }
  }
  return {};
}

}  // namespace coopnav::services
