// SensorsCore: a vehicle's sensor streams paced by the run clock. It holds the IMU, magnetometer
// and (in a simulation) truth samples of a source, in time order, and hands out at each step the
// ones whose time has come. A restarted process starts where the run is (samples more than
// `skip_older_than_ns` in the past are skipped, not replayed); a source that goes back in time is
// refused sample by sample (reason id "sensors.time_backwards"). Phases: waiting (before the
// first sample is due), streaming, done. The streams come from the command: the simulator's (a
// scenario) or a recorded IMU log (imu_log.hpp). No DDS, no Protobuf, no simulator here.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace coopnav::sensors_service {

enum class Phase { waiting, streaming, done };
std::string_view to_string(Phase p);

struct ImuOut {
  std::int64_t t_gps_ns = 0;
  Eigen::Vector3d specific_force_b_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_rate_b_radps = Eigen::Vector3d::Zero();
  std::uint64_t interval_ns = 0;  // since the previous sample of the source (0: first)
  std::uint64_t sensor_counter = 0;
};

struct MagOut {  // a compass heading (the simulated magnetometer's output)
  std::int64_t t_gps_ns = 0;
  double heading_rad = 0.0, heading_sigma_rad = 0.0;
  std::uint64_t sensor_counter = 0;
};

// What a simulation knows of the vehicle: its true state at t (published on sim/truth for the
// evaluator and the ground station only; never an input of a flight service).
struct TruthOut {
  std::int64_t t_gps_ns = 0;
  double lat_rad = 0.0, lon_rad = 0.0, height_m = 0.0;
  Eigen::Vector3d v_ned_mps = Eigen::Vector3d::Zero(), a_ned_mps2 = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_nb = Eigen::Quaterniond::Identity();
  Eigen::Vector3d euler_321_rad = Eigen::Vector3d::Zero();  // heading, pitch, roll
  Eigen::Vector3d omega_ib_b_radps = Eigen::Vector3d::Zero(), specific_force_b_mps2 = Eigen::Vector3d::Zero();
  bool has_biases = false;  // the chief's: the sensor models' true biases and receiver clock
  Eigen::Vector3d accel_bias_b_mps2 = Eigen::Vector3d::Zero(), gyro_bias_b_radps = Eigen::Vector3d::Zero();
  double clock_bias_m = 0.0, clock_drift_mps = 0.0;
};

struct Streams {
  std::vector<ImuOut> imu;
  std::vector<MagOut> mag;
  std::vector<TruthOut> truth;
};

struct Due {
  std::vector<ImuOut> imu;
  std::vector<MagOut> mag;
  std::vector<TruthOut> truth;
  bool empty() const { return imu.empty() && mag.empty() && truth.empty(); }
};

struct CoreConfig {
  std::int64_t end_gps_ns = 0;                      // nothing after it is handed out; 0: the streams' end
  std::int64_t skip_older_than_ns = 1'000'000'000;  // at the first step: the past is not replayed
  std::size_t max_per_step = 4096;                  // a step hands out at most this many IMU samples
};

class SensorsCore {
 public:
  SensorsCore(Streams streams, CoreConfig config);

  // The samples due at `now_gps_ns` since the previous step.
  Due step(std::int64_t now_gps_ns);
  Phase phase() const { return phase_; }
  std::int64_t phase_since_gps_ns() const { return phase_since_ns_; }
  // The stamp of the next sample that is not handed out yet (0 when done).
  std::int64_t next_due_gps_ns() const;

  std::uint64_t handed_out_imu() const { return handed_imu_; }
  std::uint64_t handed_out_mag() const { return handed_mag_; }
  std::uint64_t handed_out_truth() const { return handed_truth_; }
  std::uint64_t skipped() const { return skipped_; }  // in the past at the first step
  // (reason id, count): "sensors.time_backwards".
  const std::vector<std::pair<std::string, std::uint64_t>>& rejections() const { return rejections_; }

 private:
  void set_phase(Phase p, std::int64_t t_ns);
  Streams streams_;
  CoreConfig config_;
  std::size_t i_imu_ = 0, i_mag_ = 0, i_truth_ = 0;
  bool started_ = false;
  std::int64_t last_imu_ns_ = 0, last_mag_ns_ = 0, last_truth_ns_ = 0;
  std::uint64_t handed_imu_ = 0, handed_mag_ = 0, handed_truth_ = 0, skipped_ = 0;
  Phase phase_ = Phase::waiting;
  std::int64_t phase_since_ns_ = 0;
  std::vector<std::pair<std::string, std::uint64_t>> rejections_;
};

}  // namespace coopnav::sensors_service
