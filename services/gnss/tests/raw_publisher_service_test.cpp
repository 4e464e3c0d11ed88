// A vehicle's raw publisher on the in-process bus and a step clock (GIVEN/WHEN/THEN): receiver
// epochs from gnss::ObservableSimulator through the core's checks to gnss/raw and an RTKLIB SPP
// gnss/fix, orbits latched on gnss/ephemeris for late joiners, refusals counted by reason id on
// vehicle/status, restarts, and the chief's own epochs feeding its CDGNSS in the same process.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <set>

#include "coopnav/bus/inproc.hpp"
#include "coopnav/bus/step_clock.hpp"
#include "coopnav/bus/subscription.hpp"
#include "coopnav/bus/topics.hpp"
#include "coopnav/core/units.hpp"
#include "coopnav/gnss/observable_simulator.hpp"
#include "coopnav/gnss/time.hpp"
#include "coopnav/services/gnss/cdgnss_node.hpp"
#include "coopnav/services/gnss/raw_publisher_node.hpp"
#include "coopnav/v1/gnss_ephemeris.pb.h"
#include "coopnav/v1/gnss_fix.pb.h"
#include "coopnav/v1/gnss_raw.pb.h"
#include "coopnav/v1/vehicle_status.pb.h"
#include "on_the_bus.hpp"

namespace coopnav::gnss_service {
namespace {

constexpr int kDomain = 8;
constexpr std::int64_t kEpoch_ns = 200'000'000;  // 5 Hz
const gnss::GpsTimeNs kStart_ns = gnss::gps_time_from_week_tow(2244, 36030.0);
const Eigen::Vector3d kStuttgart_ecef_m{4157177.0658, 671230.4766, 4774767.0311};

bus::BusOptions inproc(const std::string& vehicle, const bus::StepClock& clock) {
  return testing::inproc(vehicle, clock, kDomain);
}

std::uint64_t reason(const v1::VehicleStatus& s, const std::string& id) {
  for (const auto& r : s.rejections())
    if (r.reason() == id) return r.count();
  return 0;
}

// One vehicle's receiver service: its bus, the navigation data, the core and the node.
struct Publisher {
  Publisher(const std::string& vehicle, const bus::StepClock& clock, RawPublisherNodeOptions o = {})
      : bus(inproc(vehicle, clock)), core(nav), node(bus, core, std::move(o)) {}
  bus::Bus bus;
  gnss::NavigationData nav;
  RawPublisherCore core;
  RawPublisherNode node;
};

class RawPublisherOnTheBus : public ::testing::Test {
 protected:
  void SetUp() override {
    gnss::ObservableSimOptions o;
    o.seed = 11;
    sky = std::make_unique<gnss::ObservableSimulator>(orbits, o);
    rx = sky->add_receiver();
    start();
  }
  void start() {
    RawPublisherNodeOptions o;
    o.source = "receiver";
    o.receiver_model = "simulated F9P";
    publisher = std::make_unique<Publisher>("deputy1", clock, o);
    publisher->core.add_navigation(orbits);
  }
  RawPublisherCore& core() { return publisher->core; }
  RawPublisherNode& node() { return publisher->node; }

  // The receiver's epoch at the clock's time, the vehicle standing still.
  gnss::ObservationEpoch observe() {
    return sky->observe(rx, clock.now_gps_ns(), kStuttgart_ecef_m, Eigen::Vector3d::Zero());
  }
  // One poll of the service (while it runs) at the clock's time, then the clock one epoch on.
  void poll() {
    if (publisher) node().poll(clock.now_gps_ns());
    bus::inproc::check_deadlines(kDomain);
    clock.advance_by(kEpoch_ns);
  }
  void run(double seconds, bool receiving = true) {
    for (int k = 0; k < static_cast<int>(std::lround(seconds * 1e9 / kEpoch_ns)); ++k) {
      if (receiving && publisher) core().add_epoch(observe());
      poll();
    }
  }
  std::vector<v1::GnssRawEpoch> raws() {
    std::vector<v1::GnssRawEpoch> out;
    while (auto r = raw_seen.take()) out.push_back(r->message);
    return out;
  }
  std::vector<v1::GnssFix> fixes() {
    std::vector<v1::GnssFix> out;
    while (auto r = fix_seen.take()) out.push_back(r->message);
    return out;
  }
  // The last vehicle/status of subject "gnss" (latched: a reader created now gets it).
  std::optional<v1::VehicleStatus> status() {
    bus::Subscription<v1::VehicleStatus> s(ground, bus::topic::vehicle_status);
    std::optional<v1::VehicleStatus> out;
    while (auto r = s.take())
      if (r->subject == "gnss") out = r->message;
    return out;
  }
  // Every gnss/ephemeris subject a reader joining now is handed.
  std::set<std::string> latched_subjects() {
    bus::Subscription<v1::GnssEphemeris> s(ground, bus::topic::gnss_ephemeris);
    std::set<std::string> out;
    while (auto r = s.take()) out.insert(r->subject);
    return out;
  }

  bus::StepClock clock{kStart_ns};
  gnss::NavigationData orbits = gnss::make_nominal_constellation(kStart_ns, 2.0);
  std::unique_ptr<gnss::ObservableSimulator> sky;
  int rx = 0;
  bus::Bus ground{inproc("ground", clock)};
  bus::Subscription<v1::GnssRawEpoch> raw_seen{ground, bus::topic::gnss_raw};
  bus::Subscription<v1::GnssFix> fix_seen{ground, bus::topic::gnss_fix};
  std::unique_ptr<Publisher> publisher;
};

TEST_F(RawPublisherOnTheBus, ReceiverEpochsArePublishedOnGnssRawWithAnSppFixEach) {
  // GIVEN a vehicle's receiver service with the constellation's orbits
  // WHEN its receiver hands over 2 s of epochs
  std::vector<gnss::ObservationEpoch> sent;
  for (int k = 0; k < 10; ++k) {
    sent.push_back(observe());
    core().add_epoch(sent.back());
    poll();
  }
  // THEN every epoch is on gnss/raw as the receiver made it, with the service's source and model
  const auto r = raws();
  ASSERT_EQ(r.size(), sent.size());
  for (std::size_t i = 0; i < r.size(); ++i) {
    EXPECT_EQ(r[i].header().t_gps_ns(), sent[i].t_gps_ns);
    EXPECT_EQ(r[i].satellites_size(), static_cast<int>(sent[i].satellites.size()));
    EXPECT_EQ(r[i].header().source(), "receiver");
    EXPECT_EQ(r[i].receiver_model(), "simulated F9P");
  }
  // and an SPP fix per epoch, within metres of where the antenna is, with its covariance
  const auto f = fixes();
  ASSERT_EQ(f.size(), sent.size());
  for (const auto& fix : f) {
    const Eigen::Vector3d r_m(fix.r_ecef_m().x(), fix.r_ecef_m().y(), fix.r_ecef_m().z());
    EXPECT_LT((r_m - kStuttgart_ecef_m).norm(), 15.0);
    EXPECT_EQ(fix.solver(), "rtklib-pntpos");
    EXPECT_EQ(fix.position_cov_ned_m2().upper_size(), 6);
  }
  EXPECT_EQ(node().raw_published(), 10u);
  EXPECT_EQ(node().fixes_published(), 10u);
  // and vehicle/status says publishing since the first epoch, refusing nothing
  const auto s = status();
  ASSERT_TRUE(s);
  EXPECT_EQ(s->phase(), "publishing");
  EXPECT_EQ(s->phase_since_gps_ns(), kStart_ns);
  EXPECT_EQ(s->state(), v1::SERVICE_STATE_RUNNING);
  EXPECT_EQ(s->rejections_size(), 0);
}

TEST_F(RawPublisherOnTheBus, TimeGoingBackwardsIsRefusedAndCountedOnVehicleStatus) {
  // GIVEN a publishing service
  run(1.0);
  const gnss::ObservationEpoch last = observe();
  core().add_epoch(last);
  poll();
  raws();
  // WHEN its receiver repeats the last epoch and then sends one from 1 s before it
  core().add_epoch(last);
  gnss::ObservationEpoch older = last;
  older.t_gps_ns -= 1'000'000'000;
  core().add_epoch(older);
  poll();
  // THEN neither reaches gnss/raw, each is counted under its reason id in vehicle/status
  EXPECT_TRUE(raws().empty());
  node().publish_status(clock.now_gps_ns());
  const auto s = status();
  ASSERT_TRUE(s);
  EXPECT_EQ(reason(*s, "gnss.duplicate_epoch"), 1u);
  EXPECT_EQ(reason(*s, "gnss.time_backwards"), 1u);
  // and the next epoch goes out
  run(0.2);
  EXPECT_EQ(raws().size(), 1u);
  EXPECT_EQ(core().rejections().total(), 2u);
}

TEST_F(RawPublisherOnTheBus, NonFiniteSignalsAreRemovedAndAnEpochLeftEmptyIsRefused) {
  // GIVEN a publishing service
  run(0.4);
  raws();
  // WHEN an epoch carries a NaN pseudorange and an Inf carrier phase, and the next only NaNs
  gnss::ObservationEpoch bad = observe();
  const std::size_t satellites = bad.satellites.size();
  bad.satellites.at(0).signals.at(0).pseudorange_m = std::numeric_limits<double>::quiet_NaN();
  bad.satellites.at(1).signals.at(0).carrier_phase_cycles = std::numeric_limits<double>::infinity();
  core().add_epoch(bad);
  poll();
  gnss::ObservationEpoch nan = observe();
  for (auto& s : nan.satellites) s.signals.at(0).pseudorange_m = std::nan("");
  core().add_epoch(nan);
  poll();
  // THEN the first goes out without those two satellites (their only signal), the second not at all
  const auto r = raws();
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].satellites_size(), static_cast<int>(satellites) - 2);
  for (const auto& s : r[0].satellites())
    for (const auto& sig : s.signals()) EXPECT_TRUE(std::isfinite(sig.pseudorange_m()));
  const ReasonCounts rejected = node().all_rejections();
  EXPECT_EQ(rejected.of("gnss.non_finite_signal"), 2u + nan.satellites.size());
  EXPECT_EQ(rejected.of("gnss.empty_epoch"), 1u);
  EXPECT_EQ(status()->state(), v1::SERVICE_STATE_RUNNING);
}

TEST_F(RawPublisherOnTheBus, OrbitsAreLatchedForAReaderThatJoinsLate) {
  // GIVEN a service that latched the nearest record of each satellite at its start, and then
  // decoded a newer orbit of one satellite
  core().publish_nearest(orbits, kStart_ns, "assisted");
  poll();
  const std::size_t satellites = latched_subjects().size();
  ASSERT_EQ(satellites, 48u);  // the nominal GPS and Galileo constellations
  gnss::Ephemeris newer = orbits.ephemerides().front();
  std::visit([](auto& k) { k.toe_gps_ns += 2 * 3600'000'000'000LL; }, newer);
  core().add_ephemeris(newer);
  run(1.0);
  // WHEN a reader joins a minute later
  clock.advance_by(60'000'000'000);
  bus::Subscription<v1::GnssEphemeris> late(ground, bus::topic::gnss_ephemeris);
  // THEN it is handed one record per satellite and message, the decoded one where it is newer
  std::map<std::string, v1::GnssEphemeris> got;
  while (auto r = late.take()) got[r->subject] = r->message;
  EXPECT_EQ(got.size(), satellites);
  std::size_t decoded = 0;
  for (const auto& [key, m] : got) {
    EXPECT_TRUE(m.has_kepler()) << key;
    decoded += m.header().source() == "receiver";
  }
  EXPECT_EQ(decoded, 1u);
  EXPECT_EQ(node().ephemerides_published(EphemerisOut::Kind::latched), satellites);
  EXPECT_EQ(node().ephemerides_published(EphemerisOut::Kind::decoded), 1u);
}

TEST_F(RawPublisherOnTheBus, IonosphereParametersArePublishedWhenTheyChange) {
  // GIVEN a receiver whose decoder holds GPS Klobuchar parameters
  gnss::NavigationData decoded;
  gnss::IonosphereUtc gps;
  gps.ionosphere = {1.1e-8, 1.5e-8, -6.0e-8, -1.2e-7, 9.0e4, 1.3e5, -6.6e4, -5.2e5};
  ASSERT_TRUE(decoded.set_ionosphere_utc(gps));
  // WHEN the core is told of them three times, the third after the receiver decoded new ones
  core().add_ionosphere_utc(decoded);
  run(0.2);
  core().add_ionosphere_utc(decoded);
  run(0.2);
  gps.ionosphere[0] = 1.2e-8;
  ASSERT_TRUE(decoded.set_ionosphere_utc(gps));
  core().add_ionosphere_utc(decoded);
  run(0.2);
  // THEN gnss/ephemeris carries them under iono/GPS twice, the latest for a late joiner, and the
  // navigation data SPP solves with holds the latest
  EXPECT_EQ(node().ephemerides_published(EphemerisOut::Kind::ionosphere_utc), 2u);
  bus::Subscription<v1::GnssEphemeris> late(ground, bus::topic::gnss_ephemeris);
  std::size_t iono = 0;
  while (auto r = late.take()) iono += r->subject == "iono/GPS";
  EXPECT_EQ(iono, 1u);
  ASSERT_EQ(publisher->nav.ionosphere_utc().size(), 1u);
  EXPECT_EQ(publisher->nav.ionosphere_utc()[0].ionosphere[0], 1.2e-8);
}

TEST_F(RawPublisherOnTheBus, SimulatedChiefPublishesItsMeasurementLevelEpochsAndKeepsItsObservedOnes) {
  // GIVEN a chief whose gnss/raw carries measurement-level pseudoranges with their sigma, and
  // whose observed epochs stay in the process
  RawPublisherNodeOptions o;
  o.chief = true;
  o.pseudorange_sigma_m = 2.0;
  publisher = std::make_unique<Publisher>("chief", clock, o);
  core().add_navigation(orbits);
  // WHEN observed epochs come at 5 Hz and measurement-level ones at 1 Hz, stamps interleaved
  std::size_t own = 0, fixes_made = 0;
  for (int k = 0; k < 10; ++k) {
    gnss::ObservationEpoch observed = observe();
    core().add_epoch(observed, {.publish = false, .solve = true});
    if (k % 5 == 0) {
      gnss::ObservationEpoch measured = observed;
      measured.t_gps_ns -= 1;  // older than the observed epoch just queued: another stream
      core().add_epoch(measured, {.publish = true, .solve = false});
    }
    const RawPublisherOutput& out = node().poll(clock.now_gps_ns());
    own += out.own.size();
    fixes_made += out.fixes.size();
    clock.advance_by(kEpoch_ns);
  }
  // THEN gnss/raw has the measurement-level ones only, each signal with its sigma; the observed
  // ones give the fixes and come out for the chief's CDGNSS; no stream refuses the other's stamps
  const auto r = raws();
  ASSERT_EQ(r.size(), 2u);
  for (const auto& s : r[0].satellites()) EXPECT_EQ(s.signals(0).pseudorange_sigma_m(), 2.0);
  EXPECT_EQ(own, 10u);
  EXPECT_EQ(fixes_made, 10u);
  EXPECT_EQ(core().rejections().total(), 0u);
  EXPECT_EQ(status()->role(), v1::VEHICLE_ROLE_CHIEF);
}

TEST_F(RawPublisherOnTheBus, RestartedPublisherStartsOverAndLatchesItsOrbitsAgain) {
  // GIVEN a publishing service with its orbits latched
  core().publish_nearest(orbits, kStart_ns, "assisted");
  run(2.0);
  raws();
  // WHEN its process stops for 2 s and starts again
  publisher.reset();
  EXPECT_TRUE(latched_subjects().empty());  // the writer is gone, and its latched samples with it
  run(2.0, false);
  start();
  EXPECT_EQ(core().phase(), RawPublisherPhase::waiting_for_receiver);
  core().publish_nearest(orbits, clock.now_gps_ns(), "assisted");
  run(1.0);
  // THEN it publishes the receiver's epochs again from the present, its orbits are latched anew,
  // and its vehicle/status tells the new start
  EXPECT_EQ(raws().size(), 5u);
  EXPECT_EQ(latched_subjects().size(), 48u);
  node().publish_status(clock.now_gps_ns());
  const auto s = status();
  ASSERT_TRUE(s);
  EXPECT_EQ(s->phase(), "publishing");
  EXPECT_EQ(s->phase_since_gps_ns(), kStart_ns + 20 * kEpoch_ns);
  EXPECT_EQ(s->uptime_ns(), 5 * kEpoch_ns);
  EXPECT_EQ(core().rejections().total(), 0u);
}

TEST_F(RawPublisherOnTheBus, SilentReceiverOrLostLinkDegradesAndDecoderDropsAreReasonIds) {
  // GIVEN a publishing service
  run(1.0);
  ASSERT_EQ(core().phase(), RawPublisherPhase::publishing);
  // WHEN its receiver falls silent for 6 s
  run(6.0, false);
  // THEN it reports receiver_silent (degraded), and publishing again at the next epoch
  EXPECT_EQ(status()->phase(), "receiver_silent");
  EXPECT_EQ(status()->state(), v1::SERVICE_STATE_DEGRADED);
  run(0.2);
  EXPECT_EQ(core().phase(), RawPublisherPhase::publishing);
  // WHEN the live link drops, and the decoder reports corrupt bytes and an unusable orbit comes
  core().set_receiver_connected(false);
  gnss::DecoderCounters c;
  c.decode_errors = 7;
  c.backwards_epochs = 2;
  core().set_decoder_counters(c);
  gnss::KeplerEphemeris unknown;
  unknown.satellite = {gnss::Constellation::gps, 0};  // no such satellite
  core().add_ephemeris(unknown);
  run(0.2);
  // THEN the phase says so at once, and vehicle/status counts each under its reason id
  const auto s = status();
  ASSERT_TRUE(s);
  EXPECT_EQ(s->phase(), "receiver_silent");
  EXPECT_EQ(reason(*s, "gnss.decode_error"), 7u);
  EXPECT_EQ(reason(*s, "gnss.decoder_backwards_epoch"), 2u);
  EXPECT_EQ(reason(*s, "gnss.unusable_ephemeris"), 1u);
  // and a clock that jumps back is counted without a silence measured from the future
  core().set_receiver_connected(true);
  clock.set(clock.now_gps_ns() - 10'000'000'000);
  run(0.2, false);
  EXPECT_EQ(node().all_rejections().of("gnss.clock_backwards"), 1u);
  EXPECT_EQ(core().phase(), RawPublisherPhase::publishing);
}

TEST_F(RawPublisherOnTheBus, ChiefsOwnEpochsFeedItsCdgnssAndItsEchoIsNoImpostor) {
  // GIVEN a chief whose raw publisher and CDGNSS share one bus and one navigation data, and a
  // deputy's publisher 50 m east of it
  RawPublisherNodeOptions chief_options;
  chief_options.chief = true;
  Publisher chief("chief", clock, chief_options);
  chief.core.add_navigation(orbits);
  CdgnssConfig config;
  config.chief = "chief";
  config.engine.frequencies = 1;
  CdgnssCore cdgnss(chief.nav, config);
  CdgnssNode cdgnss_node(chief.bus, cdgnss);
  const int chief_rx = sky->add_receiver();
  const Eigen::Vector3d r_east_m =
      Eigen::Vector3d(-std::sin(core::deg_to_rad(9.172)), std::cos(core::deg_to_rad(9.172)), 0.0) * 50.0;
  // WHEN 6 s of epochs pass, each receiver's through its publisher
  std::vector<gnss::CdgnssBaseline> baselines;
  for (int k = 0; k < 30; ++k) {
    const std::int64_t t = clock.now_gps_ns();
    chief.core.add_epoch(sky->observe(chief_rx, t, kStuttgart_ecef_m, Eigen::Vector3d::Zero(), 2));
    core().add_epoch(sky->observe(rx, t, kStuttgart_ecef_m + r_east_m, Eigen::Vector3d::Zero()));
    node().poll(t);
    const RawPublisherOutput& own = chief.node.poll(t);
    for (const auto& e : own.own) cdgnss_node.own_epoch(e);
    for (const auto& e : own.raw) cdgnss_node.own_published(e.t_gps_ns, e.satellites.size());
    for (const auto& b : cdgnss_node.poll(t)) baselines.push_back(b.baseline);
    clock.advance_by(kEpoch_ns);
  }
  // THEN the chief solves the deputy's baseline from its own epochs, fixed within centimetres,
  // and its gnss/raw echo is never taken for a second vehicle claiming its id
  ASSERT_GT(baselines.size(), 20u);
  EXPECT_EQ(baselines.back().status, gnss::FixStatus::fixed);
  EXPECT_LT((baselines.back().r_sd_ecef_m - r_east_m).norm(), 0.05);
  EXPECT_EQ(cdgnss.deputies(), std::vector<std::string>{"deputy1"});
  EXPECT_EQ(cdgnss_node.all_rejections().of("cdgnss.chief_id_claimed"), 0u);
  EXPECT_EQ(chief.node.raw_published(), 30u);
}

}  // namespace
}  // namespace coopnav::gnss_service
