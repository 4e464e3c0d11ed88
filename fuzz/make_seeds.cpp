// Writes the seed corpora of fuzz/corpus/ from the project's own encoders and files:
//   tests/fuzz_make_seeds SOURCE_DIR OUT_DIR
// Messages: simulated GNSS epochs and broadcast orbits through services' to_message, and one
// well-formed message of every other type; receiver logs and RINEX: the first frames/epochs of
// RTKLIB's test data (.cache/rtklib/test/data, from scripts/setup); YAML: the repository's own
// scenario, vehicle, swarm and camera files; frames: small images through vision::write_image.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "coopnav/bus/topics.hpp"
#include "coopnav/gnss/observable_simulator.hpp"
#include "coopnav/services/raw_messages.hpp"
#include "coopnav/v1/cdgnss_baseline.pb.h"
#include "coopnav/v1/gnss_ephemeris.pb.h"
#include "coopnav/v1/gnss_fix.pb.h"
#include "coopnav/v1/gnss_raw.pb.h"
#include "coopnav/v1/imu.pb.h"
#include "coopnav/v1/mag.pb.h"
#include "coopnav/v1/nav_state.pb.h"
#include "coopnav/v1/sim_truth.pb.h"
#include "coopnav/v1/vehicle_status.pb.h"
#include "coopnav/v1/vision_los.pb.h"
#include "coopnav/vision/frame_source.hpp"
#include "fuzz_support.hpp"

namespace fs = std::filesystem;
using namespace coopnav;

namespace {

constexpr std::int64_t kStart_ns = 1'300'000'000'000'000'000;
constexpr std::int64_t kS = 1'000'000'000;

fs::path out_root;

void write(const std::string& harness, const std::string& name, const std::string& bytes) {
  const fs::path dir = out_root / harness;
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary) << bytes;
}

std::string read(const fs::path& p, std::size_t max_bytes = SIZE_MAX) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return {};
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return s.substr(0, max_bytes);
}

// The first `lines` lines of a text file.
std::string head_lines(const fs::path& p, int lines) {
  std::ifstream in(p);
  std::string out, line;
  for (int i = 0; i < lines && std::getline(in, line); ++i) out += line + "\n";
  return out;
}

// A message record of message_feed.hpp: tag (topic, sender, clock step), subject, payload.
void add(std::string& out, int topic, int sender, int advance, const std::string& subject,
         const google::protobuf::Message& m) {
  std::string b(1, static_cast<char>(subject.size()));
  b += subject;
  b += m.SerializeAsString();
  fuzz::append_record(out, static_cast<std::uint8_t>(topic | sender << 4 | advance << 6), b);
}

v1::NavState nav_state(std::int64_t t) {
  v1::NavState n;
  n.mutable_header()->set_t_gps_ns(t);
  n.mutable_q_nb()->set_w(1.0);
  for (const char* l : {"rho_n", "rho_e", "rho_d", "dv_n", "dv_e", "dv_d"}) {
    n.add_error_state_labels(l);
    n.mutable_error_covariance()->add_values(1e-6);
  }
  n.mutable_error_covariance()->set_rows(6);
  n.mutable_error_covariance()->set_cols(1);
  n.mutable_position()->set_lat_rad(0.7);
  n.mutable_position()->set_lon_rad(0.25);
  n.add_deputies_used("deputy1");
  return n;
}

v1::CdgnssBaseline baseline(std::int64_t t, const std::string& deputy) {
  v1::CdgnssBaseline b;
  b.mutable_header()->set_t_gps_ns(t);
  b.set_deputy(deputy);
  b.mutable_r_sd_ned_m()->set_x(60.0);
  b.mutable_r_sd_ned_m()->set_y(0.4);
  b.mutable_r_sd_ned_m()->set_z(-0.3);
  for (const double v : {1e-4, 0.0, 0.0, 1e-4, 0.0, 1e-4}) b.mutable_r_sd_cov_ned_m2()->add_upper(v);
  b.set_status(v1::FIX_STATUS_FIXED);
  return b;
}

void message_seeds() {
  const gnss::NavigationData nav = gnss::make_nominal_constellation(kStart_ns, 2.0);
  gnss::ObservableSimOptions o;
  o.seed = 3;
  gnss::ObservableSimulator sky(nav, o);
  const int chief = sky.add_receiver(), deputy = sky.add_receiver();
  const Eigen::Vector3d r_ecef_m(4'640'000.0, 1'170'000.0, 4'210'000.0), v = Eigen::Vector3d::Zero();
  std::vector<v1::GnssRawEpoch> chief_raw, deputy_raw;
  for (int k = 0; k < 3; ++k) {
    v1::GnssRawEpoch m;
    services::to_message(sky.observe(chief, kStart_ns + k * kS, r_ecef_m, v, 2), m);
    chief_raw.push_back(m);
    services::to_message(sky.observe(deputy, kStart_ns + k * kS, r_ecef_m + Eigen::Vector3d(60, 0, 0), v, 1),
                         m);
    deputy_raw.push_back(m);
  }
  std::vector<v1::GnssEphemeris> orbits;
  for (const gnss::Ephemeris& e : nav.ephemerides()) {
    v1::GnssEphemeris m;
    services::to_message(e, m);
    m.mutable_header()->set_t_gps_ns(kStart_ns);
    orbits.push_back(m);
    if (orbits.size() == 4) break;
  }
  const std::string orbit_subject = "G01";

  // cdgnss_node: topics raw (0), ephemeris (1), the chief's own receiver (2); deputy1 (sender 1),
  // epochs 1 s apart.
  {
    std::string s;
    for (const auto& e : orbits) add(s, 1, 1, 0, orbit_subject, e);
    for (std::size_t k = 0; k < chief_raw.size(); ++k) {
      add(s, 2, 0, k ? 2 : 0, "", chief_raw[k]);
      add(s, 0, 1, 0, "", deputy_raw[k]);
    }
    write("cdgnss_node", "two_receivers", s);
  }
  // estimator_node: imu (0), mag (1), raw (2), baseline (3), los (4), fix (5), ephemeris (6).
  {
    std::string s;
    for (int k = 0; k < 60; ++k) {
      v1::ImuSample imu;
      imu.mutable_header()->set_t_gps_ns(kStart_ns + k * 10'000'000);
      imu.mutable_rates()->mutable_specific_force_b_mps2()->set_z(-9.8);
      imu.mutable_rates()->mutable_angular_rate_b_radps()->set_x(1e-5);
      imu.set_interval_ns(10'000'000);
      add(s, 0, 0, k ? 1 : 0, "", imu);
    }
    v1::MagSample mag;
    mag.mutable_header()->set_t_gps_ns(kStart_ns + 500'000'000);
    mag.set_has_heading(true);
    mag.set_magnetic_heading_rad(0.5);
    mag.set_magnetic_heading_sigma_rad(0.02);
    add(s, 1, 0, 0, "", mag);
    v1::GnssFix fix;
    fix.mutable_header()->set_t_gps_ns(kStart_ns + 500'000'000);
    fix.set_status(v1::FIX_STATUS_SINGLE);
    fix.mutable_position()->set_lat_rad(0.7);
    fix.mutable_position()->set_lon_rad(0.25);
    fix.mutable_position()->set_height_m(100.0);
    add(s, 5, 0, 0, "", fix);
    add(s, 6, 0, 0, orbit_subject, orbits.front());
    add(s, 2, 0, 0, "", chief_raw.back());
    add(s, 3, 0, 0, "deputy1", baseline(kStart_ns + 500'000'000, "deputy1"));
    v1::VisionLos los;
    los.mutable_header()->set_t_gps_ns(kStart_ns + 500'000'000);
    los.set_deputy("deputy1");
    los.set_azimuth_rad(0.1);
    los.set_elevation_rad(0.05);
    for (const double x : {1e-6, 0.0, 1e-6}) los.mutable_azel_cov_rad2()->add_upper(x);
    add(s, 4, 0, 0, "deputy1", los);
    write("estimator_node", "static_chief", s);
  }
  // vision_node: baseline (0), nav/state (1).
  {
    std::string s;
    add(s, 1, 0, 0, "", nav_state(kStart_ns));
    add(s, 0, 0, 0, "deputy1", baseline(kStart_ns, "deputy1"));
    add(s, 1, 0, 2, "", nav_state(kStart_ns + 200'000'000));
    add(s, 0, 0, 0, "deputy1", baseline(kStart_ns + 200'000'000, "deputy1"));
    add(s, 1, 0, 2, "", nav_state(kStart_ns + 400'000'000));
    write("vision_node", "one_deputy", s);
  }
  // monitor_node: fix (0), baseline (1), los (2), nav (3), status (4), truth (5).
  {
    std::string s;
    v1::VehicleStatus st;
    st.mutable_header()->set_t_gps_ns(kStart_ns);
    st.set_service("estimator");
    st.set_state(v1::SERVICE_STATE_RUNNING);
    st.set_phase("navigating");
    auto* r = st.add_rejections();
    r->set_reason("estimator.stale_imu");
    r->set_count(2);
    add(s, 4, 0, 0, "estimator", st);
    add(s, 3, 0, 0, "", nav_state(kStart_ns));
    add(s, 1, 0, 0, "deputy1", baseline(kStart_ns, "deputy1"));
    v1::SimTruth truth;
    truth.mutable_header()->set_t_gps_ns(kStart_ns);
    add(s, 5, 0, 0, "", truth);
    st.set_service("gnss");
    add(s, 4, 1, 2, "gnss", st);
    write("monitor_node", "chief_and_deputy", s);
  }
  // envelope: one accepted sample per topic kind, headers matching their envelopes.
  {
    std::string s;
    const auto& table = bus::topic_table();
    for (std::size_t i = 0; i < table.size(); ++i) {
      if (table[i].name != bus::topic::nav_state && table[i].name != bus::topic::cdgnss_baseline) continue;
      v1::NavState n = nav_state(kStart_ns);
      v1::CdgnssBaseline b = baseline(kStart_ns, "deputy1");
      v1::Header* h = table[i].name == bus::topic::nav_state ? n.mutable_header() : b.mutable_header();
      h->set_schema(v1::SCHEMA_VERSION_1);
      h->set_vehicle("chief");
      h->set_seq(1);
      h->set_message_type(std::string(table[i].message_type));
      std::string rec;
      rec += static_cast<char>(5);
      rec += "chief";
      rec += static_cast<char>(table[i].name == bus::topic::nav_state ? 0 : 7);
      if (table[i].name != bus::topic::nav_state) rec += "deputy1";
      const std::uint64_t seq = 1, offset = 0;
      rec.append(reinterpret_cast<const char*>(&seq), 8);
      rec.append(reinterpret_cast<const char*>(&offset), 8);
      rec += table[i].name == bus::topic::nav_state ? n.SerializeAsString() : b.SerializeAsString();
      fuzz::append_record(s, static_cast<std::uint8_t>(i), rec);
    }
    write("envelope", "nav_and_baseline", s);
  }
}

void file_seeds(const fs::path& src) {
  const fs::path data = src / ".cache/rtklib/test/data";
  if (!fs::exists(data)) {
    std::cerr << "make_seeds: " << data << " missing (scripts/setup fetches it): no receiver/RINEX seeds\n";
  } else {
    write("ubx", "ubx_20080526", read(data / "rcvraw/ubx_20080526.ubx", 4096));
    write("rtcm3", "GMSD7_20121014", read(data / "rcvraw/GMSD7_20121014.rtcm3", 4096));
    write("rtcm3", "testglo", read(data / "rcvraw/testglo.rtcm3", 2048));
    write("rinex_obs", "07590920_05o", head_lines(data / "rinex/07590920.05o", 60));
    write("rinex_nav", "07590920_05n", head_lines(data / "rinex/07590920.05n", 40));
    write("rinex_nav", "brdc0910_09g", head_lines(data / "rinex/brdc0910.09g", 30));
  }
  write("scenario_yaml", "mu0_dchi70_r100", read(src / "sim/scenarios/paper/mu0_dchi70_r100.yaml"));
  for (const char* v : {"chief-camera", "ublox-icm-walk"})
    write("vehicle_yaml", v, read(src / "deploy/vehicles" / (std::string(v) + ".yaml")));
  for (const char* m : {"join_leave", "paper_mu0_dchi70_r100"})
    write("swarm_yaml", m, read(src / "deploy/swarm" / (std::string(m) + ".yaml")));
  write("swarm_yaml", "sources", read(src / "services/cli/tests/manifests/sources.yaml"));
  // calibration: the selector byte (0 OpenCV, 1 ROS, 2 Kalibr, 3 detect), then the file.
  write("calibration", "ros_chief_cam0", "\x01" + read(src / "deploy/cameras/chief-cam0.yaml"));
  write("calibration", "detect_chief_cam0", "\x03" + read(src / "deploy/cameras/chief-cam0.yaml"));
  write("calibration", "opencv",
        std::string("\x00", 1) +
            "%YAML:1.0\n---\nimage_width: 64\nimage_height: 48\ncamera_matrix: !!opencv-matrix\n"
            "   rows: 3\n   cols: 3\n   dt: d\n   data: [ 80., 0., 31.5, 0., 80., 23.5, 0., 0., 1. ]\n"
            "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n"
            "   data: [ -0.2, 0.05, 0., 0., 0. ]\n");
  write(
      "calibration", "kalibr",
      "\x02"
      "cam0:\n  T_cam_imu:\n  - [0.0, 1.0, 0.0, 0.02]\n  - [0.0, 0.0, 1.0, -0.01]\n"
      "  - [1.0, 0.0, 0.0, -0.15]\n  - [0.0, 0.0, 0.0, 1.0]\n  camera_model: pinhole\n"
      "  distortion_coeffs: [-0.01, 0.004, -0.002, 0.0005]\n  distortion_model: equidistant\n"
      "  intrinsics: [458.6, 457.3, 367.2, 248.4]\n  resolution: [752, 480]\n  timeshift_cam_imu: -0.003\n");
  // frame_source: the selector byte (0 png, 1 jpg, 2 pgm, 3 tif, 4 bmp, 5 avi), then the file.
  vision::Image img(16, 12, vision::PixelFormat::mono8);
  for (std::size_t i = 0; i < img.data.size(); ++i) img.data[i] = static_cast<std::uint8_t>(i * 7);
  const char* const ext[] = {"png", "jpg", "pgm", "tif", "bmp"};
  for (int k : {0, 2, 3, 4}) {
    const fs::path p = fuzz::scratch_dir() / (std::string("seed.") + ext[k]);
    if (vision::write_image(p.string(), img))
      write("frame_source", ext[k], std::string(1, char(k)) + read(p));
  }
  const fs::path avi = fuzz::scratch_dir() / "seed.avi";
  cv::VideoWriter video(avi.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, cv::Size(16, 12),
                        false);
  if (video.isOpened()) {
    const cv::Mat frame(12, 16, CV_8UC1, img.data.data());
    for (int k = 0; k < 2; ++k) video.write(frame);
    video.release();
    write("frame_source", "avi", "\x05" + read(avi));
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: fuzz_make_seeds SOURCE_DIR OUT_DIR\n";
    return 2;
  }
  out_root = argv[2];
  message_seeds();
  file_seeds(argv[1]);
  std::cout << "make_seeds: corpora in " << out_root << "\n";
  return 0;
}
