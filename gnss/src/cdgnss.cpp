#include "coopnav/gnss/cdgnss.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <stdexcept>

#include "cdgnss_options.hpp"
#include "coopnav/core/frames.hpp"
#include "coopnav/core/units.hpp"
#include "navigation_data_impl.hpp"
#include "observation_checks.hpp"
#include "rtklib_convert.hpp"

namespace coopnav::gnss {

const char* to_string(FixStatus status) {
  switch (status) {
    case FixStatus::none:
      return "none";
    case FixStatus::single:
      return "single";
    case FixStatus::float_ambiguities:
      return "float";
    case FixStatus::fixed:
      return "fixed";
  }
  return "none";
}

namespace rtk {

prcopt_t cdgnss_prcopt(const CdgnssOptions& o) {
  prcopt_t opt = prcopt_default;
  switch (o.mode) {
    case CdgnssMode::moving_base:
      opt.mode = PMODE_MOVEB;
      break;
    case CdgnssMode::kinematic:
      opt.mode = PMODE_KINEMA;
      break;
    case CdgnssMode::static_base:
      opt.mode = PMODE_STATIC;
      break;
  }
  opt.nf = std::clamp(o.frequencies, 1, 2);
  opt.navsys = (o.gps ? SYS_GPS : 0) | (o.glonass ? SYS_GLO : 0) | (o.galileo ? SYS_GAL : 0) |
               (o.beidou ? SYS_CMP : 0) | (o.qzss ? SYS_QZS : 0);
  opt.elmin = o.elevation_mask_deg * core::kDeg_rad;
  switch (o.ambiguity_mode) {
    case AmbiguityMode::off:
      opt.modear = ARMODE_OFF;
      break;
    case AmbiguityMode::continuous:
      opt.modear = ARMODE_CONT;
      break;
    case AmbiguityMode::instantaneous:
      opt.modear = ARMODE_INST;
      break;
    case AmbiguityMode::fix_and_hold:
      opt.modear = ARMODE_FIXHOLD;
      break;
  }
  opt.thresar[0] = o.ratio_threshold;
  // Broadcast ionosphere and Saastamoinen troposphere: they improve the SPP fixes
  // rtkpos makes of both receivers (in moving base the chief's position and the
  // NED frame come from it); double differences over short baselines cancel both.
  opt.ionoopt = IONOOPT_BRDC;
  opt.tropopt = TROPOPT_SAAS;
  opt.refpos = POSOPT_POS;
  for (int i = 0; i < 3; ++i) opt.rb[i] = o.base_ecef_m[i];
  return opt;
}

}  // namespace rtk

namespace {

constexpr GpsTimeNs kNoTime = std::numeric_limits<GpsTimeNs>::min();

struct EpochSlot {
  GpsTimeNs t_gps_ns = kNoTime;
  int n = 0;
  std::vector<obsd_t> obs;  // MAXOBS records, allocated once
  bool used() const { return t_gps_ns != kNoTime; }
};

std::vector<EpochSlot> make_slots(int count) {
  std::vector<EpochSlot> slots(static_cast<std::size_t>(std::max(count, 1)));
  for (auto& s : slots) s.obs.resize(MAXOBS);
  return slots;
}

// Converts, screens and tags an epoch into a slot. Returns false when nothing usable remains.
bool fill_slot(const ObservationEpoch& epoch, std::uint8_t receiver, EpochSlot* slot,
               std::uint64_t* rejected) {
  int n = 0;
  for (const SatelliteObservation& sat : epoch.satellites) {
    if (n >= MAXOBS) {
      ++*rejected;
      continue;
    }
    if (rtk::to_obsd(sat, epoch.t_gps_ns, receiver, &slot->obs[static_cast<std::size_t>(n)])) {
      ++n;
    } else {
      ++*rejected;
    }
  }
  slot->n = rtk::screen_epoch(slot->obs.data(), n, rejected);
  slot->t_gps_ns = epoch.t_gps_ns;
  return slot->n > 0;
}

// rtkinit() without its allocations: the filter forgets everything, the
// matrices keep their memory.
void restart_rtk(rtk_t* rtk, const prcopt_t& opt) {
  rtk->sol = sol_t{};
  for (double& v : rtk->rb) v = 0.0;
  rtk->tt = 0.0;
  std::memset(rtk->x, 0, sizeof(double) * static_cast<std::size_t>(rtk->nx));
  std::memset(rtk->P, 0,
              sizeof(double) * static_cast<std::size_t>(rtk->nx) * static_cast<std::size_t>(rtk->nx));
  std::memset(rtk->xa, 0, sizeof(double) * static_cast<std::size_t>(rtk->na));
  std::memset(rtk->Pa, 0,
              sizeof(double) * static_cast<std::size_t>(rtk->na) * static_cast<std::size_t>(rtk->na));
  rtk->nfix = 0;
  rtk->neb = 0;
  for (int i = 0; i < MAXSAT; ++i) {
    rtk->ambc[i] = ambc_t{};
    rtk->ssat[i] = ssat_t{};
  }
  std::memset(rtk->errbuf, 0, sizeof rtk->errbuf);
  rtk->opt = opt;
}

FixStatus status_of(int solq) {
  switch (solq) {
    case SOLQ_FIX:
      return FixStatus::fixed;
    case SOLQ_FLOAT:
      return FixStatus::float_ambiguities;
    case SOLQ_NONE:
      return FixStatus::none;
    default:
      return FixStatus::single;
  }
}

}  // namespace

struct Deputy {
  rtk_t rtk{};
  std::vector<EpochSlot> pending;
  std::vector<obsd_t> scratch;           // rover records then base records, 2 * MAXOBS
  GpsTimeNs last_accepted_ns = kNoTime;  // newest epoch taken in (pending or processed)
  GpsTimeNs last_processed_ns = kNoTime;
  GpsTimeNs last_solution_ns = kNoTime;
  Eigen::Vector3d last_r_sd_ecef_m = Eigen::Vector3d::Zero();
  DeputyHealth health;

  Deputy(const prcopt_t& opt, int buffered) : pending(make_slots(buffered)), scratch(2 * MAXOBS) {
    rtkinit(&rtk, &opt);
  }
  ~Deputy() { rtkfree(&rtk); }
  Deputy(const Deputy&) = delete;
  Deputy& operator=(const Deputy&) = delete;
};

struct CdgnssEngine::Impl {
  const NavigationData& nav;
  CdgnssOptions options;
  prcopt_t prcopt;
  BaselineSink sink;
  GpsTimeNs tolerance_ns;
  std::vector<EpochSlot> chief;  // ring of the newest chief epochs
  std::size_t chief_next = 0;
  GpsTimeNs chief_newest_ns = kNoTime;
  ChiefHealth chief_health;
  std::map<DeputyId, std::unique_ptr<Deputy>> deputies;

  Impl(const NavigationData& n, const CdgnssOptions& o, BaselineSink s)
      : nav(n),
        options(o),
        prcopt(rtk::cdgnss_prcopt(o)),
        sink(std::move(s)),
        tolerance_ns(static_cast<GpsTimeNs>(std::llround(o.pairing_tolerance_s * 1e9))),
        chief(make_slots(o.buffered_epochs)) {}

  const EpochSlot* chief_match(GpsTimeNs t) const {
    const EpochSlot* best = nullptr;
    GpsTimeNs best_dt = tolerance_ns + 1;
    for (const EpochSlot& s : chief) {
      if (!s.used()) continue;
      const GpsTimeNs dt = s.t_gps_ns > t ? s.t_gps_ns - t : t - s.t_gps_ns;
      if (dt < best_dt) {
        best_dt = dt;
        best = &s;
      }
    }
    return best;
  }

  void reset(Deputy& d) {
    restart_rtk(&d.rtk, prcopt);
    d.last_solution_ns = kNoTime;
    d.health.consecutive_failures = 0;
    ++d.health.resets;
  }

  void solve(DeputyId id, Deputy& d, const EpochSlot& rover, const EpochSlot& base) {
    if (d.last_processed_ns != kNoTime &&
        static_cast<double>(rover.t_gps_ns - d.last_processed_ns) * 1e-9 > options.reset_after_gap_s) {
      reset(d);  // a long outage: old ambiguities and states are stale
    }
    d.last_processed_ns = rover.t_gps_ns;
    const int nu = rover.n, nr = base.n;
    std::copy_n(rover.obs.begin(), nu, d.scratch.begin());
    std::copy_n(base.obs.begin(), nr, d.scratch.begin() + nu);
    rtkpos(&d.rtk, d.scratch.data(), nu + nr, &nav.impl().nav);
    const sol_t& sol = d.rtk.sol;
    DeputyHealth& h = d.health;
    h.last_status = status_of(sol.stat);
    if (sol.stat == SOLQ_NONE) {
      ++h.epochs_failed;
      if (++h.consecutive_failures >= options.reset_after_failed_epochs) reset(d);
      return;
    }
    h.consecutive_failures = 0;
    ++h.epochs_solved;
    if (sol.stat == SOLQ_FIX) ++h.epochs_fixed;
    if (sol.stat == SOLQ_FLOAT) ++h.epochs_float;
    h.last_ratio = sol.ratio;
    h.last_age_s = sol.age;
    h.satellites_used = ConstellationCount{};
    for (int i = 0; i < nu; ++i) {
      const int sat = rover.obs[static_cast<std::size_t>(i)].sat;
      if (!d.rtk.ssat[sat - 1].vsat[0]) continue;
      switch (satsys(sat, nullptr)) {
        case SYS_GPS:
          ++h.satellites_used.gps;
          break;
        case SYS_GLO:
          ++h.satellites_used.glonass;
          break;
        case SYS_GAL:
          ++h.satellites_used.galileo;
          break;
        case SYS_CMP:
          ++h.satellites_used.beidou;
          break;
        case SYS_QZS:
          ++h.satellites_used.qzss;
          break;
        default:
          break;
      }
    }

    CdgnssBaseline b;
    b.deputy = id;
    // The deputy's time tag corrected by its receiver clock (from its SPP): true GPST.
    b.t_gps_ns = rtk::from_gtime(sol.time);
    const double* rb = d.rtk.rb;
    b.r_chief_ecef_m = Eigen::Vector3d(rb[0], rb[1], rb[2]);
    b.r_sd_ecef_m = Eigen::Vector3d(sol.rr[0] - rb[0], sol.rr[1] - rb[1], sol.rr[2] - rb[2]);
    double pos[3];
    ecef2pos(rb, pos);
    const Eigen::Matrix3d C_ne = core::C_ne(pos[0], pos[1]);  // ECEF -> NED at the chief
    Eigen::Matrix3d cov_ecef;
    cov_ecef << sol.qr[0], sol.qr[3], sol.qr[5], sol.qr[3], sol.qr[1], sol.qr[4], sol.qr[5], sol.qr[4],
        sol.qr[2];
    b.r_sd_ned_m = C_ne * b.r_sd_ecef_m;
    b.cov_r_sd_ned_m2 = C_ne * cov_ecef * C_ne.transpose();
    b.status = h.last_status;
    b.ratio = sol.ratio;
    b.satellites = sol.ns;
    b.age_s = sol.age;

    bool jumped = false;
    if (d.last_solution_ns != kNoTime) {
      const double dt_s = static_cast<double>(b.t_gps_ns - d.last_solution_ns) * 1e-9;
      jumped = (b.r_sd_ecef_m - d.last_r_sd_ecef_m).norm() >
               options.reset_on_jump_m + options.max_relative_speed_mps * dt_s;
    }
    d.last_solution_ns = b.t_gps_ns;
    d.last_r_sd_ecef_m = b.r_sd_ecef_m;
    if (sink) sink(b);
    if (jumped) reset(d);  // one of the two solutions is wrong; start the ambiguities again
  }

  // Processes a deputy's pending epochs in time order while their chief epoch
  // is known; drops those whose chief epoch can no longer come.
  void drain(DeputyId id, Deputy& d) {
    for (;;) {
      EpochSlot* oldest = nullptr;
      for (EpochSlot& s : d.pending) {
        if (s.used() && (oldest == nullptr || s.t_gps_ns < oldest->t_gps_ns)) oldest = &s;
      }
      if (oldest == nullptr) return;
      if (const EpochSlot* base = chief_match(oldest->t_gps_ns)) {
        solve(id, d, *oldest, *base);
      } else if (chief_newest_ns != kNoTime && oldest->t_gps_ns + tolerance_ns < chief_newest_ns) {
        ++d.health.unmatched_epochs;  // the chief has moved past it: its epoch is missing or evicted
      } else {
        return;  // the chief epoch may still arrive
      }
      oldest->t_gps_ns = kNoTime;
    }
  }
};

CdgnssEngine::CdgnssEngine(const NavigationData& nav, const CdgnssOptions& options, BaselineSink sink)
    : impl_(std::make_unique<Impl>(nav, options, std::move(sink))) {
  if (options.frequencies < 1 || options.frequencies > 2) {
    throw std::invalid_argument("CdgnssOptions::frequencies must be 1 or 2");
  }
  if (!(options.pairing_tolerance_s >= 0.0 && options.pairing_tolerance_s < 0.5)) {
    throw std::invalid_argument("CdgnssOptions::pairing_tolerance_s must be in [0, 0.5) s");
  }
  if (options.mode != CdgnssMode::moving_base && options.base_ecef_m.norm() < 6.0e6) {
    throw std::invalid_argument("kinematic and static modes need CdgnssOptions::base_ecef_m (ECEF, m)");
  }
  if (impl_->prcopt.navsys == 0) throw std::invalid_argument("CdgnssOptions: no constellation enabled");
}

CdgnssEngine::~CdgnssEngine() = default;

bool CdgnssEngine::add_deputy(DeputyId id) {
  auto [it, inserted] = impl_->deputies.try_emplace(id);
  if (!inserted) return false;
  it->second = std::make_unique<Deputy>(impl_->prcopt, impl_->options.buffered_epochs);
  return true;
}

bool CdgnssEngine::remove_deputy(DeputyId id) { return impl_->deputies.erase(id) > 0; }

bool CdgnssEngine::has_deputy(DeputyId id) const { return impl_->deputies.count(id) > 0; }

std::vector<DeputyId> CdgnssEngine::deputies() const {
  std::vector<DeputyId> ids;
  ids.reserve(impl_->deputies.size());
  for (const auto& [id, d] : impl_->deputies) ids.push_back(id);
  return ids;
}

void CdgnssEngine::push_chief(const ObservationEpoch& epoch) {
  Impl& m = *impl_;
  ChiefHealth& h = m.chief_health;
  ++h.epochs_received;
  if (m.chief_newest_ns != kNoTime) {
    if (epoch.t_gps_ns == m.chief_newest_ns) {
      ++h.duplicate_epochs;
      return;
    }
    if (epoch.t_gps_ns < m.chief_newest_ns) {
      ++h.backwards_epochs;
      return;
    }
  }
  EpochSlot& slot = m.chief[m.chief_next];
  if (!fill_slot(epoch, 2, &slot, &h.rejected_signals)) {
    slot.t_gps_ns = kNoTime;
    return;
  }
  m.chief_next = (m.chief_next + 1) % m.chief.size();
  m.chief_newest_ns = epoch.t_gps_ns;
  for (auto& [id, d] : m.deputies) m.drain(id, *d);
}

bool CdgnssEngine::push_deputy(DeputyId id, const ObservationEpoch& epoch) {
  Impl& m = *impl_;
  auto it = m.deputies.find(id);
  if (it == m.deputies.end()) return false;
  Deputy& d = *it->second;
  DeputyHealth& h = d.health;
  ++h.epochs_received;
  if (d.last_accepted_ns != kNoTime) {
    if (epoch.t_gps_ns == d.last_accepted_ns) {
      ++h.duplicate_epochs;
      return true;
    }
    if (epoch.t_gps_ns < d.last_accepted_ns) {
      ++h.backwards_epochs;
      return true;
    }
  }
  // A free slot, or the oldest pending epoch gives way.
  EpochSlot* slot = nullptr;
  for (EpochSlot& s : d.pending) {
    if (!s.used()) {
      slot = &s;
      break;
    }
    if (slot == nullptr || s.t_gps_ns < slot->t_gps_ns) slot = &s;
  }
  if (slot->used()) ++h.unmatched_epochs;
  if (!fill_slot(epoch, 1, slot, &h.rejected_signals)) {
    slot->t_gps_ns = kNoTime;
    return true;
  }
  d.last_accepted_ns = epoch.t_gps_ns;
  m.drain(id, d);
  return true;
}

bool CdgnssEngine::reset_deputy(DeputyId id) {
  auto it = impl_->deputies.find(id);
  if (it == impl_->deputies.end()) return false;
  impl_->reset(*it->second);
  return true;
}

const DeputyHealth* CdgnssEngine::health(DeputyId id) const {
  auto it = impl_->deputies.find(id);
  return it == impl_->deputies.end() ? nullptr : &it->second->health;
}

const ChiefHealth& CdgnssEngine::chief_health() const { return impl_->chief_health; }

const CdgnssOptions& CdgnssEngine::options() const { return impl_->options; }

}  // namespace coopnav::gnss
