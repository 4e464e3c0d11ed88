#include "coopnav/gnss/solution_file.hpp"

#include <stdexcept>

#include "rtklib_convert.hpp"

namespace coopnav::gnss {
namespace {

solopt_t pos_options() {
  solopt_t o = solopt_default;
  o.posf = SOLF_LLH;
  o.times = TIMES_GPST;
  o.timef = 1;  // yyyy/mm/dd hh:mm:ss
  o.timeu = 3;  // ms
  o.degf = 0;
  o.outhead = 1;
  o.outvel = 1;
  o.height = 0;       // ellipsoidal
  o.maxsolstd = 0.0;  // write every solution whatever its sigma
  o.sep[0] = '\0';    // blank separated, as rtkpost writes
  return o;
}

// RTKLIB keeps {xx, yy, zz, xy, yz, zx} as float.
void to_rtklib(const Eigen::Matrix3d& P, float* q) {
  q[0] = static_cast<float>(P(0, 0));
  q[1] = static_cast<float>(P(1, 1));
  q[2] = static_cast<float>(P(2, 2));
  q[3] = static_cast<float>(P(0, 1));
  q[4] = static_cast<float>(P(1, 2));
  q[5] = static_cast<float>(P(2, 0));
}

Eigen::Matrix3d from_rtklib(const float* q) {
  Eigen::Matrix3d P;
  P << q[0], q[3], q[5], q[3], q[1], q[4], q[5], q[4], q[2];
  return P;
}

}  // namespace

std::string solution_file_header(const std::string& program) {
  const solopt_t o = pos_options();
  std::string out = "% program   : " + program + "\n";
  std::vector<unsigned char> buf(4096);
  const int n = outsolheads(buf.data(), &o);
  out.append(reinterpret_cast<const char*>(buf.data()), static_cast<std::size_t>(std::max(n, 0)));
  return out;
}

std::string solution_line(const Solution& s) {
  sol_t sol{};
  sol.time = rtk::to_gtime(s.t_gps_ns);
  for (int i = 0; i < 3; ++i) {
    sol.rr[i] = s.r_e_m[i];
    sol.rr[i + 3] = s.v_e_mps[i];
  }
  to_rtklib(s.P_r_e_m2, sol.qr);
  to_rtklib(s.P_v_e_m2, sol.qv);
  sol.type = 0;  // ECEF; outsols writes it as latitude/longitude/height
  sol.stat = static_cast<std::uint8_t>(s.quality);
  sol.ns = static_cast<std::uint8_t>(std::clamp(s.satellites, 0, 255));
  const solopt_t o = pos_options();
  const double rb[3] = {0.0, 0.0, 0.0};
  std::vector<unsigned char> buf(4096);
  const int n = outsols(buf.data(), &sol, rb, &o);
  return std::string(reinterpret_cast<const char*>(buf.data()), static_cast<std::size_t>(std::max(n, 0)));
}

std::vector<Solution> read_solution_file(const std::string& path) {
  solbuf_t buf{};
  std::string name = path;
  char* files[1] = {name.data()};
  if (readsol(files, 1, &buf) == 0) {
    freesolbuf(&buf);
    throw std::runtime_error(path + ": RTKLIB's readsol reads no solution from it");
  }
  std::vector<Solution> out;
  out.reserve(static_cast<std::size_t>(buf.n));
  for (int i = 0; i < buf.n; ++i) {
    const sol_t* sol = getsol(&buf, i);
    Solution s;
    s.t_gps_ns = rtk::from_gtime(sol->time);
    for (int k = 0; k < 3; ++k) {
      s.r_e_m[k] = sol->rr[k];
      s.v_e_mps[k] = sol->rr[k + 3];
    }
    s.P_r_e_m2 = from_rtklib(sol->qr);
    s.P_v_e_m2 = from_rtklib(sol->qv);
    s.quality = static_cast<SolutionQuality>(sol->stat);
    s.satellites = sol->ns;
    out.push_back(s);
  }
  freesolbuf(&buf);
  return out;
}

}  // namespace coopnav::gnss
