#include "coopnav/services/sensors/core.hpp"

#include <algorithm>

namespace coopnav::sensors_service {

std::string_view to_string(Phase p) {
  switch (p) {
    case Phase::waiting:
      return "waiting";
    case Phase::streaming:
      return "streaming";
    case Phase::done:
      return "done";
  }
  return "?";
}

SensorsCore::SensorsCore(Streams streams, CoreConfig config) : streams_(std::move(streams)), config_(config) {
  rejections_.emplace_back("sensors.time_backwards", 0);
}

void SensorsCore::set_phase(Phase p, std::int64_t t_ns) {
  if (p == phase_) return;
  phase_ = p;
  phase_since_ns_ = t_ns;
}

std::int64_t SensorsCore::next_due_gps_ns() const {
  std::int64_t next = 0;
  auto consider = [&next](std::int64_t t) {
    if (next == 0 || t < next) next = t;
  };
  if (i_imu_ < streams_.imu.size()) consider(streams_.imu[i_imu_].t_gps_ns);
  if (i_mag_ < streams_.mag.size()) consider(streams_.mag[i_mag_].t_gps_ns);
  if (i_truth_ < streams_.truth.size()) consider(streams_.truth[i_truth_].t_gps_ns);
  return next;
}

Due SensorsCore::step(std::int64_t now_gps_ns) {
  Due due;
  if (!started_) {
    // Start where the run is now: a restarted process does not replay the past.
    started_ = true;
    const std::int64_t from = now_gps_ns - config_.skip_older_than_ns;
    auto skip = [&](auto& v, std::size_t& i) {
      while (i < v.size() && v[i].t_gps_ns < from) ++i, ++skipped_;
    };
    skip(streams_.imu, i_imu_);
    skip(streams_.mag, i_mag_);
    skip(streams_.truth, i_truth_);
  }
  const std::int64_t until = config_.end_gps_ns > 0 ? std::min(now_gps_ns, config_.end_gps_ns) : now_gps_ns;
  // Each stream: due samples in order; one that does not move time forward is refused.
  auto take = [&](auto& v, std::size_t& i, std::int64_t& last, auto& out, std::uint64_t& handed,
                  std::size_t cap) {
    for (; i < v.size() && v[i].t_gps_ns <= until && out.size() < cap; ++i) {
      if (last != 0 && v[i].t_gps_ns <= last) {
        ++rejections_[0].second;
        continue;
      }
      last = v[i].t_gps_ns;
      out.push_back(v[i]);
      ++handed;
    }
  };
  take(streams_.imu, i_imu_, last_imu_ns_, due.imu, handed_imu_, config_.max_per_step);
  take(streams_.mag, i_mag_, last_mag_ns_, due.mag, handed_mag_, config_.max_per_step);
  take(streams_.truth, i_truth_, last_truth_ns_, due.truth, handed_truth_, config_.max_per_step);
  const bool exhausted =
      next_due_gps_ns() == 0 || (config_.end_gps_ns > 0 && next_due_gps_ns() > config_.end_gps_ns);
  if (exhausted && now_gps_ns >= until)
    set_phase(Phase::done, now_gps_ns);
  else if (!due.empty() || handed_imu_ + handed_mag_ + handed_truth_ > 0)
    set_phase(Phase::streaming, now_gps_ns);
  return due;
}

}  // namespace coopnav::sensors_service
