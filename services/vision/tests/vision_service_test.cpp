// The vision service on the in-process bus, on a step clock: the chief's estimator and gnss
// publish nav/state and cdgnss/baseline on their own buses, frames are rendered from the same
// geometry, and what the service publishes (vision/los, vehicle/status) is read back.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "coopnav/bus/bus.hpp"
#include "coopnav/bus/inproc.hpp"
#include "coopnav/bus/publisher.hpp"
#include "coopnav/bus/step_clock.hpp"
#include "coopnav/bus/subscription.hpp"
#include "coopnav/services/vision/core.hpp"
#include "coopnav/services/vision/node.hpp"
#include "coopnav/v1/cdgnss_baseline.pb.h"
#include "coopnav/v1/nav_state.pb.h"
#include "coopnav/v1/vehicle_status.pb.h"
#include "coopnav/v1/vision_los.pb.h"
#include "coopnav/vision/azel.hpp"
#include "coopnav/vision/renderer.hpp"

namespace coopnav::vision_service {
namespace {

constexpr std::int64_t kStart_ns = 1'400'000'000'000'000'000;
constexpr std::int64_t kS = 1'000'000'000;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

const Eigen::Vector3d kDeputy1_ned_m(60.0, 0.4, -0.3);
const Eigen::Vector3d kDeputy2_ned_m(60.0, -0.8, 0.4);

Config small_camera() {
  Config c;
  c.camera.fx_px = c.camera.fy_px = 1000.0;  // a 0.65 m deputy at 60 m spans 11 px
  c.camera.cx_px = c.camera.cy_px = 79.5;
  c.camera.width_px = c.camera.height_px = 160;
  return c;
}

class VisionService : public ::testing::Test {
 protected:
  VisionService() : domain_(next_domain++) {
    estimator_bus = std::make_unique<bus::Bus>(options("chief"));
    gnss_bus = std::make_unique<bus::Bus>(options("chief"));
    ground_bus = std::make_unique<bus::Bus>(options("ground"));
    nav_pub = std::make_unique<bus::Publisher<v1::NavState>>(*estimator_bus, bus::topic::nav_state);
    baseline_pub =
        std::make_unique<bus::Publisher<v1::CdgnssBaseline>>(*gnss_bus, bus::topic::cdgnss_baseline);
    los_sub = std::make_unique<bus::Subscription<v1::VisionLos>>(*ground_bus, bus::topic::vision_los);
    status_sub =
        std::make_unique<bus::Subscription<v1::VehicleStatus>>(*ground_bus, bus::topic::vehicle_status);
    start_service();
  }
  ~VisionService() override { stop_service(); }

  bus::BusOptions options(const std::string& vehicle) const {
    return bus::inproc::options(vehicle, clock, domain_);
  }
  void start_service() {
    vision_bus = std::make_unique<bus::Bus>(options("chief"));
    core = std::make_unique<Core>(small_camera(), clock.source());
    node = std::make_unique<Node>(*vision_bus, *core);
  }
  void stop_service() {
    node.reset();
    core.reset();
    vision_bus.reset();
  }

  static v1::NavState nav_state(std::int64_t t_ns,
                                const Eigen::Quaterniond& q = Eigen::Quaterniond::Identity(),
                                double var_rad2 = 1e-6) {
    v1::NavState n;
    n.mutable_header()->set_t_gps_ns(t_ns);
    n.mutable_q_nb()->set_w(q.w());
    n.mutable_q_nb()->set_x(q.x());
    n.mutable_q_nb()->set_y(q.y());
    n.mutable_q_nb()->set_z(q.z());
    for (const char* l : {"dlat", "dlon", "dh", "rho_n", "rho_e", "rho_d"}) n.add_error_state_labels(l);
    n.mutable_error_covariance()->set_rows(6);
    n.mutable_error_covariance()->set_cols(1);
    for (double v : {1e-12, 1e-12, 1.0, var_rad2, var_rad2, var_rad2})
      n.mutable_error_covariance()->add_values(v);
    return n;
  }
  static v1::CdgnssBaseline baseline(const std::string& deputy, std::int64_t t_ns,
                                     const Eigen::Vector3d& r_m) {
    v1::CdgnssBaseline b;
    b.mutable_header()->set_t_gps_ns(t_ns);
    b.set_deputy(deputy);
    b.mutable_r_sd_ned_m()->set_x(r_m.x());
    b.mutable_r_sd_ned_m()->set_y(r_m.y());
    b.mutable_r_sd_ned_m()->set_z(r_m.z());
    for (double v : {1e-4, 0.0, 0.0, 1e-4, 0.0, 1e-4}) b.mutable_r_sd_cov_ned_m2()->add_upper(v);
    return b;
  }
  void publish_nav(std::int64_t t_ns, const Eigen::Quaterniond& q = Eigen::Quaterniond::Identity()) {
    auto m = nav_state(t_ns, q);
    ASSERT_EQ(nav_pub->publish(m), bus::PublishResult::ok);
  }
  void publish_baseline(const std::string& deputy, std::int64_t t_ns, const Eigen::Vector3d& r_m) {
    auto m = baseline(deputy, t_ns, r_m);
    ASSERT_EQ(baseline_pub->publish(m, deputy), bus::PublishResult::ok);
  }

  // The body-fixed camera's view (chief level, facing north) of the deputies at r_sd_ned, stamped t.
  FrameInput frame(std::int64_t t_ns, const std::vector<Eigen::Vector3d>& deputies_ned_m) const {
    vision::RendererParams p;
    p.seed = 7;
    p.cloud_cover = 0.3;
    const vision::CameraModel cam = small_camera().camera;
    const vision::FrameRenderer renderer(cam, p);
    std::vector<vision::RenderDeputy> ds;
    for (const Eigen::Vector3d& r : deputies_ned_m) {
      vision::RenderDeputy d;
      d.deputy_id = static_cast<int>(ds.size()) + 1;
      d.r_cd_cv_m = cam.C_bc_cv * (r - cam.r_sc_b_m);  // q_nb = I
      d.span_m = 0.65;
      ds.push_back(d);
    }
    FrameInput f;
    f.image = renderer.render(t_ns / kS, ds).image;
    f.t_gps_ns = t_ns;
    f.index = t_ns / kS;
    return f;
  }
  // One epoch at t: nav/state and baselines of `deputies`, the clock past the association wait, the frame.
  FrameOutcome epoch(std::int64_t t_ns, const std::vector<std::pair<std::string, Eigen::Vector3d>>& deputies,
                     const std::vector<Eigen::Vector3d>& in_view) {
    clock.set(t_ns);
    publish_nav(t_ns);
    for (const auto& [id, r] : deputies) publish_baseline(id, t_ns, r);
    clock.advance_by(core->config().association_wait_ns);
    return node->process(frame(t_ns, in_view));
  }
  std::vector<v1::VisionLos> take_los() {
    std::vector<v1::VisionLos> out;
    while (auto m = los_sub->take()) out.push_back(m->message);
    return out;
  }
  v1::VehicleStatus last_status() {
    node->publish_status();
    v1::VehicleStatus s;
    while (auto m = status_sub->take()) s = m->message;
    return s;
  }
  static std::uint64_t rejections(const v1::VehicleStatus& s, const std::string& why) {
    for (const auto& r : s.rejections())
      if (r.reason() == why) return r.count();
    return 0;
  }
  // Az/El of the true LOS in the chief's CRF (forward camera, level chief: CRF = NED).
  static vision::AzEl true_azel(const Eigen::Vector3d& r_ned_m) { return vision::azel_from_crf(r_ned_m); }

  static inline int next_domain = 40;
  int domain_;
  bus::StepClock clock{kStart_ns};
  std::unique_ptr<bus::Bus> estimator_bus, gnss_bus, ground_bus, vision_bus;
  std::unique_ptr<bus::Publisher<v1::NavState>> nav_pub;
  std::unique_ptr<bus::Publisher<v1::CdgnssBaseline>> baseline_pub;
  std::unique_ptr<bus::Subscription<v1::VisionLos>> los_sub;
  std::unique_ptr<bus::Subscription<v1::VehicleStatus>> status_sub;
  std::unique_ptr<Core> core;
  std::unique_ptr<Node> node;
};

TEST_F(VisionService, DetectsTheDeputyAndPublishesItsLosAndStatus) {
  // GIVEN the chief's nav/state and deputy1's baseline at t, and the camera's frame of deputy1 at t
  const std::int64_t t = kStart_ns + 10 * kS;
  // WHEN the frame is due and processed
  const FrameOutcome out = epoch(t, {{"deputy1", kDeputy1_ned_m}}, {kDeputy1_ned_m});
  // THEN one vision/los for deputy1 at the frame's stamp, within 0.5 px (0.5 mrad) of the truth
  std::string dbg;
  for (const auto& [k, v] : core->rejections()) dbg += k + "=" + std::to_string(v) + " ";
  for (const auto& c : vision_bus->counters()) dbg += c.topic + ":" + std::to_string(c.accepted) + " ";
  dbg += " deputies " + std::to_string(core->deputies().size());
  ASSERT_EQ(out.los.size(), 1u) << (out.missed.empty() ? out.bad_frame : out.missed.front().second) << dbg;
  const auto los = take_los();
  ASSERT_EQ(los.size(), 1u);
  EXPECT_EQ(los[0].deputy(), "deputy1");
  EXPECT_EQ(los[0].header().t_gps_ns(), t);
  EXPECT_EQ(los[0].header().vehicle(), "chief");
  const vision::AzEl truth = true_azel(kDeputy1_ned_m);
  EXPECT_NEAR(los[0].azimuth_rad(), truth.az_rad, 5e-4);
  EXPECT_NEAR(los[0].elevation_rad(), truth.el_rad, 5e-4);
  ASSERT_EQ(los[0].azel_cov_rad2().upper_size(), 3);
  EXPECT_GT(los[0].azel_cov_rad2().upper(0), 0.0);
  // AND vehicle/status says tracking, with no rejection
  const v1::VehicleStatus s = last_status();
  EXPECT_EQ(s.service(), "vision");
  EXPECT_EQ(s.phase(), "tracking");
  EXPECT_EQ(s.rejections_size(), 0);
}

TEST_F(VisionService, WaitsForAttitudeAndCountsFramesBeforeIt) {
  // GIVEN a baseline but no nav/state yet
  const std::int64_t t = kStart_ns + 5 * kS;
  clock.set(t);
  publish_baseline("deputy1", t, kDeputy1_ned_m);
  clock.advance_by(kS);
  // WHEN a frame arrives
  const FrameOutcome out = node->process(frame(t, {kDeputy1_ned_m}));
  // THEN nothing is published, the frame is counted under vision.no_attitude, the phase says why
  EXPECT_TRUE(out.los.empty());
  EXPECT_TRUE(take_los().empty());
  const v1::VehicleStatus s = last_status();
  EXPECT_EQ(s.phase(), "waiting_for_attitude");
  EXPECT_EQ(rejections(s, reason::no_attitude), 1u);
  // AND once nav/state comes, the next frame is measured
  EXPECT_EQ(epoch(t + kS, {{"deputy1", kDeputy1_ned_m}}, {kDeputy1_ned_m}).los.size(), 1u);
  EXPECT_EQ(last_status().phase(), "tracking");
}

TEST_F(VisionService, DeputyJoiningAndLeavingMidRun) {
  // GIVEN deputy1 flying from the start, deputy2 joining at 3 s and leaving (no more baselines) after 6 s
  std::map<std::string, int> los_per_deputy;
  std::string missed;
  for (int k = 0; k < 20; ++k) {
    const std::int64_t t = kStart_ns + k * kS;
    std::vector<std::pair<std::string, Eigen::Vector3d>> flying{{"deputy1", kDeputy1_ned_m}};
    std::vector<Eigen::Vector3d> in_view{kDeputy1_ned_m};
    if (k >= 3 && k <= 6) {
      flying.emplace_back("deputy2", kDeputy2_ned_m);
      in_view.push_back(kDeputy2_ned_m);
    }
    // WHEN every epoch's frame (body-fixed camera: every deputy with a baseline is searched) is processed
    const FrameOutcome out = epoch(t, flying, in_view);
    for (const auto& [id, why] : out.missed) missed += std::to_string(k) + " " + id + ": " + why + "; ";
    for (const auto& l : take_los()) ++los_per_deputy[l.deputy()];
    if (k == 5) {
      const auto ids = core->deputies();
      EXPECT_EQ(ids, (std::vector<std::string>{"deputy1", "deputy2"}));
    }
  }
  // THEN deputy1 is measured in every frame, deputy2 in the four it flew, and it is forgotten after it left
  EXPECT_EQ(los_per_deputy["deputy1"], 20) << missed;
  EXPECT_EQ(los_per_deputy["deputy2"], 4);
  EXPECT_EQ(core->deputies(), (std::vector<std::string>{"deputy1"}));
  EXPECT_EQ(last_status().phase(), "tracking");
}

TEST_F(VisionService, RestartsOfTheServiceAndOfTheEstimator) {
  // GIVEN a service that tracks deputy1
  ASSERT_EQ(epoch(kStart_ns + kS, {{"deputy1", kDeputy1_ned_m}}, {kDeputy1_ned_m}).los.size(), 1u);
  // WHEN the vision process is killed and started again
  bus::inproc::kill(*vision_bus);
  stop_service();
  start_service();
  // THEN it waits for the next nav/state (volatile), then measures again from the next epoch
  EXPECT_EQ(core->phase(), Phase::waiting_for_attitude);
  EXPECT_EQ(epoch(kStart_ns + 2 * kS, {{"deputy1", kDeputy1_ned_m}}, {kDeputy1_ned_m}).los.size(), 1u);
  // WHEN the estimator restarts (its sequence numbers start at 1 again), cleanly and after a kill
  nav_pub.reset();
  nav_pub = std::make_unique<bus::Publisher<v1::NavState>>(*estimator_bus, bus::topic::nav_state);
  EXPECT_EQ(epoch(kStart_ns + 3 * kS, {{"deputy1", kDeputy1_ned_m}}, {kDeputy1_ned_m}).los.size(), 1u);
  bus::inproc::kill(*estimator_bus);
  nav_pub.reset();
  estimator_bus = std::make_unique<bus::Bus>(options("chief"));
  nav_pub = std::make_unique<bus::Publisher<v1::NavState>>(*estimator_bus, bus::topic::nav_state);
  EXPECT_EQ(epoch(kStart_ns + 4 * kS, {{"deputy1", kDeputy1_ned_m}}, {kDeputy1_ned_m}).los.size(), 1u);
  // THEN its nav/states are taken at once: nothing refused as a sequence regression
  EXPECT_EQ(rejections(last_status(), reason::sequence_regression), 0u);
}

TEST_F(VisionService, StaleLateOutOfOrderAndDuplicatedInputs) {
  const std::int64_t t = kStart_ns + 30 * kS;
  clock.set(t);
  // GIVEN nav/states arriving out of order around t, and a stale one
  publish_nav(t + 200'000'000);
  publish_nav(t - 200'000'000);
  publish_nav(t - 25 * kS);
  // AND deputy1's baseline for t twice, and one 11 s old
  publish_baseline("deputy1", t, kDeputy1_ned_m);
  publish_baseline("deputy1", t, kDeputy1_ned_m);
  publish_baseline("deputy1", t - 11 * kS, kDeputy1_ned_m);
  clock.advance_by(kS);
  // WHEN the frame at t is processed
  const FrameOutcome out = node->process(frame(t, {kDeputy1_ned_m}));
  // THEN it is measured from the bracketing attitudes and the one baseline
  EXPECT_EQ(out.los.size(), 1u);
  // WHEN a baseline for an epoch behind the processed frame arrives
  publish_baseline("deputy1", t - 2 * kS, kDeputy1_ned_m);
  node->step();
  // THEN each refusal is counted under its reason, and the out-of-order nav/states were used
  const v1::VehicleStatus s = last_status();
  EXPECT_EQ(rejections(s, reason::baseline_duplicate), 1u);
  EXPECT_EQ(rejections(s, reason::baseline_stale), 1u);
  EXPECT_EQ(rejections(s, reason::baseline_late), 1u);
  EXPECT_EQ(rejections(s, reason::attitude_stale), 1u);
  EXPECT_EQ(rejections(s, reason::attitude_duplicate), 0u);
}

TEST_F(VisionService, ClockJumpsForwardAndBack) {
  // GIVEN a service tracking deputy1
  ASSERT_EQ(epoch(kStart_ns + kS, {{"deputy1", kDeputy1_ned_m}}, {kDeputy1_ned_m}).los.size(), 1u);
  // WHEN the clock jumps an hour ahead and a frame comes with no new input
  clock.set(kStart_ns + 3600 * kS);
  FrameOutcome out = node->process(frame(kStart_ns + 3600 * kS - kS, {kDeputy1_ned_m}));
  // THEN nothing old is used: the attitude is too old to extrapolate, the deputy has left
  EXPECT_TRUE(out.los.empty());
  EXPECT_TRUE(core->deputies().empty());
  EXPECT_EQ(core->phase(), Phase::waiting_for_attitude);
  // AND with fresh inputs it measures again
  EXPECT_EQ(epoch(kStart_ns + 3601 * kS, {{"deputy1", kDeputy1_ned_m}}, {kDeputy1_ned_m}).los.size(), 1u);
  // WHEN the clock jumps back an hour
  clock.set(kStart_ns + 2 * kS);
  node->step();
  // THEN what now lies in the future is dropped, and the inputs of the present are used
  EXPECT_TRUE(core->deputies().empty());
  EXPECT_EQ(core->phase(), Phase::waiting_for_attitude);
  EXPECT_EQ(epoch(kStart_ns + 2 * kS, {{"deputy1", kDeputy1_ned_m}}, {kDeputy1_ned_m}).los.size(), 1u);
}

TEST_F(VisionService, NanAndInfFieldsAreRefusedWithTheirReason) {
  const std::int64_t t = kStart_ns + 8 * kS;
  clock.set(t);
  // GIVEN a nav/state with a NaN quaternion, one with an Inf attitude variance, baselines with NaN and Inf
  auto n1 = nav_state(t);
  n1.mutable_q_nb()->set_x(kNaN);
  ASSERT_EQ(nav_pub->publish(n1), bus::PublishResult::ok);
  auto n2 = nav_state(t, Eigen::Quaterniond::Identity(), kInf);
  ASSERT_EQ(nav_pub->publish(n2), bus::PublishResult::ok);
  auto b1 = baseline("deputy1", t, Eigen::Vector3d(kNaN, 0.0, 0.0));
  ASSERT_EQ(baseline_pub->publish(b1, "deputy1"), bus::PublishResult::ok);
  auto b2 = baseline("deputy1", t, kDeputy1_ned_m);
  b2.mutable_r_sd_cov_ned_m2()->set_upper(3, kInf);
  ASSERT_EQ(baseline_pub->publish(b2, "deputy1"), bus::PublishResult::ok);
  clock.advance_by(kS);
  // WHEN the frame comes
  const FrameOutcome out = node->process(frame(t, {kDeputy1_ned_m}));
  // THEN nothing is measured from them, and each is counted under its reason
  EXPECT_TRUE(out.los.empty());
  const v1::VehicleStatus s = last_status();
  EXPECT_EQ(rejections(s, reason::attitude_invalid), 1u);
  EXPECT_EQ(rejections(s, reason::attitude_covariance_invalid), 1u);
  EXPECT_EQ(rejections(s, reason::baseline_invalid), 2u);
  EXPECT_EQ(rejections(s, reason::no_baseline), 1u);
}

TEST(VisionServiceCore, AbsurdlyLargeCovariancesAndBaselinesAreRefusedWithTheirReason) {
  // GIVEN a core with an attitude, and a baseline whose covariance is 1e280 m2 (finite: it passed the
  // checks, and its search window overflowed an int), one 1e6 km long, and an attitude of 1e200 rad2
  Core core(small_camera(), [] { return kStart_ns; });
  NavStateInput n;
  n.t_gps_ns = kStart_ns;
  n.q_nb_wxyz = {1.0, 0.0, 0.0, 0.0};
  n.labels = {"rho_n", "rho_e", "rho_d"};
  n.cov_rows = 3;
  n.cov_cols = 1;
  n.cov_values = {1e-6, 1e-6, 1e-6};
  ASSERT_EQ(core.on_nav_state(n), nullptr);
  BaselineInput b;
  b.deputy = "deputy1";
  b.t_gps_ns = kStart_ns;
  b.r_sd_ned_m = kDeputy1_ned_m;
  b.cov_upper_m2 = {1e280, 0.0, 0.0, 1e280, 0.0, 1e280};
  // WHEN they are handed to the core
  const char* huge_cov = core.on_baseline(b);
  b.cov_upper_m2 = {1e-4, 0.0, 0.0, 1e-4, 0.0, 1e-4};
  b.r_sd_ned_m = {1e9, 0.0, 0.0};
  const char* far = core.on_baseline(b);
  n.t_gps_ns = kStart_ns - 1;
  n.cov_values = {1e200, 1e-6, 1e-6};
  const char* huge_att = core.on_nav_state(n);
  // THEN each is refused under its reason id, and no deputy is kept
  EXPECT_STREQ(huge_cov, reason::baseline_invalid);
  EXPECT_STREQ(far, reason::baseline_invalid);
  EXPECT_STREQ(huge_att, reason::attitude_covariance_invalid);
  EXPECT_TRUE(core.deputies().empty());
  EXPECT_EQ(core.rejections().at(reason::baseline_invalid), 2u);
}

TEST(VisionServiceCore, CraftedCovarianceSizeIsRefusedWithoutOverflow) {
  // GIVEN nav/states whose covariance claims 2^32-1 columns, or more labels than values
  NavStateInput n;
  n.t_gps_ns = kStart_ns;
  n.labels = {"rho_n", "rho_e", "rho_d"};
  n.cov_rows = n.cov_cols = 0xFFFFFFFFu;
  n.cov_values = {1e-6, 1e-6, 1e-6};
  // WHEN they are read
  const AttitudeOrReason huge = attitude_from(n);
  n.cov_rows = n.cov_cols = 3;
  const AttitudeOrReason short_full = attitude_from(n);
  n.cov_values.assign(9, 0.0);
  n.cov_values[0] = n.cov_values[4] = n.cov_values[8] = 4e-6;
  const AttitudeOrReason full = attitude_from(n);
  // THEN the crafted ones are refused with the reason id, and a well-formed full matrix is read
  EXPECT_FALSE(huge.attitude);
  EXPECT_STREQ(huge.reason, reason::attitude_covariance_invalid);
  EXPECT_FALSE(short_full.attitude);
  ASSERT_TRUE(full.attitude);
  EXPECT_DOUBLE_EQ(full.attitude->P_att_rad2(2, 2), 4e-6);
}

TEST_F(VisionService, FloodsDoNotCrowdOutTheChief) {
  const std::int64_t t = kStart_ns + 12 * kS;
  clock.set(t);
  // GIVEN a deputy that floods nav/state and cdgnss/baseline as itself, 5000 each, between two steps
  bus::Bus deputy_bus(options("deputy1"));
  bus::Publisher<v1::NavState> deputy_nav(deputy_bus, bus::topic::nav_state);
  bus::Publisher<v1::CdgnssBaseline> deputy_baselines(deputy_bus, bus::topic::cdgnss_baseline);
  for (int i = 0; i < 5000; ++i) {
    auto n = nav_state(t, Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ())));
    ASSERT_EQ(deputy_nav.publish(n), bus::PublishResult::ok);
    auto b = baseline("deputy1", t, Eigen::Vector3d(10.0, 10.0, 0.0));
    ASSERT_EQ(deputy_baselines.publish(b, "deputy1"), bus::PublishResult::ok);
  }
  // AND the chief's gnss publishing deputy1's baselines every millisecond
  publish_nav(t);
  publish_baseline("deputy1", t, kDeputy1_ned_m);
  for (int i = 1; i <= 40; ++i) publish_baseline("deputy1", t + i * 1'000'000, kDeputy1_ned_m);
  clock.advance_by(kS);
  // WHEN the frame is processed
  const FrameOutcome out = node->process(frame(t, {kDeputy1_ned_m}));
  // THEN the chief's own inputs are used, the flood is counted and refused
  ASSERT_EQ(out.los.size(), 1u);
  EXPECT_NEAR(out.los[0].az_rad, true_azel(kDeputy1_ned_m).az_rad, 5e-4);
  const v1::VehicleStatus s = last_status();
  EXPECT_EQ(rejections(s, reason::wrong_vehicle), 10000u);
  EXPECT_EQ(rejections(s, reason::baseline_flood), 40u);
}

TEST_F(VisionService, SecondVehicleClaimingTheChiefsIdIsRefused) {
  // GIVEN the genuine estimator publishing for a while
  for (int k = 1; k <= 5; ++k) {
    clock.set(kStart_ns + k * kS);
    publish_nav(kStart_ns + k * kS);
  }
  // AND an impostor claiming "chief" that publishes a wrong attitude (30 deg of heading) between them
  bus::Bus impostor(options("chief"));
  bus::Publisher<v1::NavState> fake(impostor, bus::topic::nav_state);
  const std::int64_t t = kStart_ns + 6 * kS;
  clock.set(t);
  auto wrong = nav_state(t, Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ())));
  ASSERT_EQ(fake.publish(wrong), bus::PublishResult::ok);
  // WHEN the genuine epoch and its frame follow
  wrong = nav_state(t + 100'000'000, Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ())));
  ASSERT_EQ(fake.publish(wrong), bus::PublishResult::ok);
  const FrameOutcome out = epoch(t, {{"deputy1", kDeputy1_ned_m}}, {kDeputy1_ned_m});
  // THEN the impostor's samples are refused as sequence regressions and the LOS is right
  ASSERT_EQ(out.los.size(), 1u);
  EXPECT_NEAR(out.los[0].az_rad, true_azel(kDeputy1_ned_m).az_rad, 5e-4);
  EXPECT_EQ(rejections(last_status(), reason::sequence_regression), 2u);
}

TEST_F(VisionService, BadFramesAreCountedAndSkipped) {
  // GIVEN a service with its inputs
  const std::int64_t t = kStart_ns + 4 * kS;
  ASSERT_EQ(epoch(t, {{"deputy1", kDeputy1_ned_m}}, {kDeputy1_ned_m}).los.size(), 1u);
  // WHEN a 4x4 frame, an empty one and a 16-bit one come
  FrameInput small;
  small.image = vision::Image(4, 4, vision::PixelFormat::mono8);
  small.name = "small.pgm";
  FrameInput empty;
  FrameInput wide = frame(t, {kDeputy1_ned_m});
  wide.image = vision::Image(160, 160, vision::PixelFormat::mono16);
  // THEN each is refused with the reason, and the service goes on
  EXPECT_NE(node->process(small).bad_frame.find("small.pgm: frame is 4x4"), std::string::npos);
  EXPECT_FALSE(node->process(empty).bad_frame.empty());
  EXPECT_FALSE(node->process(wide).bad_frame.empty());
  EXPECT_EQ(rejections(last_status(), reason::bad_frame), 3u);
  EXPECT_EQ(epoch(t + kS, {{"deputy1", kDeputy1_ned_m}}, {kDeputy1_ned_m}).los.size(), 1u);
}

}  // namespace
}  // namespace coopnav::vision_service
