#include "coopnav/gnss/receiver.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "navigation_data_impl.hpp"
#include "observation_checks.hpp"
#include "rtklib_convert.hpp"

namespace coopnav::gnss {
namespace {

// The RTCM 3 messages handed to RTKLIB: observations (legacy and MSM of every constellation),
// broadcast ephemerides and the station position. Anything else is refused before RTKLIB decodes
// it: coopnav uses nothing else, and RTKLIB 2.4.3's descriptor decoders (1007, 1008, 1033) copy
// wire-given lengths of up to 255 into 64-byte fields (upstream RTKLIB issue #799).
bool rtcm3_type_used(unsigned type) {
  if ((type >= 1001 && type <= 1006) || (type >= 1009 && type <= 1012)) return true;
  switch (type) {
    case 63:  // BeiDou ephemeris (RTKLIB's draft number)
    case 1019:
    case 1020:
    case 1041:
    case 1042:
    case 1044:
    case 1045:
    case 1046:
    case 1230:
      return true;
    default:
      break;
  }
  // MSM1-7 of GPS, GLONASS, Galileo, SBAS, QZSS, BeiDou, NavIC: 1071-1077 ... 1131-1137.
  return type >= 1071 && type <= 1137 && type % 10 >= 1 && type % 10 <= 7;
}

}  // namespace

struct ReceiverDecoder::Impl {
  ReceiverFormat format;
  std::uint8_t receiver;
  std::unique_ptr<raw_t> raw;    // UBX (large: ~MAXSAT subframe buffers)
  std::unique_ptr<rtcm_t> rtcm;  // RTCM 3 (large: SSR per satellite)
  EpochSink epoch_sink;
  EphemerisSink ephemeris_sink;
  NavigationData nav;
  DecoderCounters counters;
  GpsTimeNs last_epoch_ns = 0;
  bool have_epoch = false;
  ObservationEpoch epoch;        // reused between epochs
  std::vector<obsd_t> screened;  // reused between epochs

  Impl(ReceiverFormat f, std::uint8_t rcv) : format(f), receiver(rcv), screened(MAXOBS) {
    if (format == ReceiverFormat::ubx) {
      raw = std::make_unique<raw_t>();
      if (!init_raw(raw.get(), STRFMT_UBX))
        throw std::runtime_error("RTKLIB init_raw failed (out of memory)");
    } else {
      rtcm = std::make_unique<rtcm_t>();
      if (!init_rtcm(rtcm.get())) throw std::runtime_error("RTKLIB init_rtcm failed (out of memory)");
    }
  }
  ~Impl() {
    if (raw) free_raw(raw.get());
    if (rtcm) free_rtcm(rtcm.get());
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  const nav_t& decoder_nav() const { return raw ? raw->nav : rtcm->nav; }
  const obs_t& decoder_obs() const { return raw ? raw->obs : rtcm->obs; }

  void deliver_epoch() {
    const obs_t& obs = decoder_obs();
    const int n = std::min(obs.n, MAXOBS);
    if (n <= 0) return;
    std::copy_n(obs.data, n, screened.begin());
    const int kept = rtk::screen_epoch(screened.data(), n, &counters.rejected_signals);
    if (kept == 0) {
      ++counters.empty_epochs;
      return;
    }
    const GpsTimeNs t = rtk::from_gtime(screened[0].time);
    if (have_epoch && t <= last_epoch_ns) {
      ++counters.backwards_epochs;
      return;
    }
    rtk::from_obsd_epoch(screened.data(), kept, &epoch);
    epoch.receiver = receiver;
    if (raw) {  // UBX reports lock time per signal
      for (SatelliteObservation& sat : epoch.satellites) {
        const int s = rtk::to_rtklib_sat(sat.satellite);
        for (int f = 0; f < kSignalSlots; ++f)
          sat.signals[static_cast<std::size_t>(f)].lock_time_s = raw->lockt[s - 1][f];
      }
    }
    last_epoch_ns = t;
    have_epoch = true;
    ++counters.epochs;
    if (epoch_sink) epoch_sink(epoch);
  }

  void deliver_ephemeris(int sat, int set) {
    const nav_t& src = decoder_nav();
    if (sat <= 0 || sat > MAXSAT) return;
    int prn = 0;
    Ephemeris out;
    if (satsys(sat, &prn) == SYS_GLO) {
      if (prn < 1 || prn > src.ng) return;
      GlonassEphemeris g;
      if (!rtk::from_geph(src.geph[prn - 1], &g)) return;
      out = g;
    } else {
      const int index = sat - 1 + MAXSAT * std::clamp(set, 0, 1);
      if (index >= src.n) return;
      KeplerEphemeris k;
      if (!rtk::from_eph(src.eph[index], &k)) return;
      out = k;
    }
    if (!nav.add(out)) return;
    ++counters.ephemerides;
    if (ephemeris_sink) ephemeris_sink(out);
  }

  void deliver_ionosphere() {
    const nav_t& src = decoder_nav();
    nav_t& dst = nav.impl().nav;
    std::copy(std::begin(src.ion_gps), std::end(src.ion_gps), dst.ion_gps);
    std::copy(std::begin(src.ion_gal), std::end(src.ion_gal), dst.ion_gal);
    std::copy(std::begin(src.ion_cmp), std::end(src.ion_cmp), dst.ion_cmp);
    std::copy(std::begin(src.utc_gps), std::end(src.utc_gps), dst.utc_gps);
    ++counters.ionosphere_updates;
  }

  // One RTKLIB decoder return code.
  void handle(int status) {
    switch (status) {
      case -1:
        ++counters.decode_errors;
        break;
      case 1:
        deliver_epoch();
        break;
      case 2:
        deliver_ephemeris(raw ? raw->ephsat : rtcm->ephsat, raw ? raw->ephset : rtcm->ephset);
        break;
      case 9:
        deliver_ionosphere();
        break;
      default:
        break;  // 0: message incomplete; 3, 5, 10, ...: SBAS, station, SSR: not used here
    }
  }
};

ReceiverDecoder::ReceiverDecoder(ReceiverFormat format, std::uint8_t receiver)
    : impl_(std::make_unique<Impl>(format, receiver)) {}
ReceiverDecoder::~ReceiverDecoder() = default;

void ReceiverDecoder::set_approximate_time(GpsTimeNs t_gps_ns) {
  if (impl_->rtcm) impl_->rtcm->time = rtk::to_gtime(t_gps_ns);
}

void ReceiverDecoder::on_epoch(EpochSink sink) { impl_->epoch_sink = std::move(sink); }
void ReceiverDecoder::on_ephemeris(EphemerisSink sink) { impl_->ephemeris_sink = std::move(sink); }

void ReceiverDecoder::feed(std::span<const std::uint8_t> bytes) {
  Impl& m = *impl_;
  m.counters.bytes += bytes.size();
  if (m.raw) {
    for (std::uint8_t b : bytes) m.handle(input_ubx(m.raw.get(), b));
  } else {
    rtcm_t* r = m.rtcm.get();
    for (std::uint8_t b : bytes) {
      // The last byte of a frame whose CRC holds: refuse a message type RTKLIB must not decode
      // (a frame with a bad CRC goes on to RTKLIB, which drops it and is counted below).
      if (r->nbyte >= 3 && r->nbyte + 1 == r->len + 3 && r->len >= 5) {
        r->buff[r->nbyte] = b;
        if (rtk_crc24q(r->buff, r->len) == getbitu(r->buff, r->len * 8, 24) &&
            !rtcm3_type_used(getbitu(r->buff, 24, 12))) {
          r->nbyte = 0;
          ++m.counters.refused_messages;
          continue;
        }
      }
      const int in_frame = r->nbyte;
      const int status = input_rtcm3(r, b);
      // RTKLIB drops a frame with a bad CRC-24Q silently: count it here.
      if (status == 0 && in_frame > 0 && r->nbyte == 0 && r->len > 0 &&
          rtk_crc24q(r->buff, r->len) != getbitu(r->buff, r->len * 8, 24)) {
        ++m.counters.decode_errors;
      }
      m.handle(status);
    }
  }
}

void ReceiverDecoder::decode_file(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) throw std::runtime_error("cannot open receiver log '" + path + "'");
  Impl& m = *impl_;
  if (m.rtcm) {  // through feed(), which counts CRC failures input_rtcm3f() would hide
    std::vector<std::uint8_t> chunk(65536);
    std::size_t n = 0;
    while ((n = std::fread(chunk.data(), 1, chunk.size(), f)) > 0)
      feed(std::span<const std::uint8_t>(chunk.data(), n));
    std::fclose(f);
    return;
  }
  for (;;) {
    const int status = m.raw ? input_ubxf(m.raw.get(), f) : input_rtcm3f(m.rtcm.get(), f);
    if (status == -2) break;  // end of file
    m.handle(status);
  }
  const long size = std::ftell(f);
  if (size > 0) m.counters.bytes += static_cast<std::uint64_t>(size);
  std::fclose(f);
}

const NavigationData& ReceiverDecoder::navigation() const { return impl_->nav; }
const DecoderCounters& ReceiverDecoder::counters() const { return impl_->counters; }

}  // namespace coopnav::gnss
