// Where `coopnav gnss` takes its receiver from, besides the simulator: a recorded
// UBX / RTCM 3 log or a RINEX observation file replayed at its own epoch pacing, or a
// live receiver on a serial device or a TCP port (reconnected with backoff when it
// drops). Epochs and ephemerides come out in stream order; no DDS here.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "coopnav/gnss/byte_stream.hpp"
#include "coopnav/gnss/ephemeris.hpp"
#include "coopnav/gnss/navigation_data.hpp"
#include "coopnav/gnss/observation.hpp"
#include "coopnav/gnss/receiver.hpp"

namespace coopnav::cli {

// --source syntax:
//   sim                     the scenario's simulated receiver (default)
//   ubx:FILE | rtcm3:FILE   a recorded receiver log, replayed
//   rinex:OBS[,NAV...]      a RINEX observation file (and navigation files), replayed
//   serial:DEVICE[@BAUD]    a live receiver, raw 8N1 (default 115200 baud); --format ubx|rtcm3
//   tcp:HOST:PORT           a live receiver's (or str2str's) TCP server, as a client; --format
struct SourceSpec {
  enum class Kind : std::uint8_t { sim, file, rinex, serial, tcp };
  Kind kind = Kind::sim;
  gnss::ReceiverFormat format = gnss::ReceiverFormat::ubx;
  std::string path;                    // file: the log; rinex: OBS; serial: device; tcp: host
  std::vector<std::string> nav_files;  // rinex
  int baud = 115200;
  std::uint16_t port = 0;

  bool replayed() const { return kind == Kind::file || kind == Kind::rinex; }
  bool live() const { return kind == Kind::serial || kind == Kind::tcp; }
  std::string describe() const;
};

// Throws std::invalid_argument naming what is wrong. live_format applies to serial and tcp.
SourceSpec parse_source(const std::string& text,
                        gnss::ReceiverFormat live_format = gnss::ReceiverFormat::ubx);

// Decoder counters plus what the link did.
struct SourceCounters {
  gnss::DecoderCounters decoder;  // RINEX: epochs, ephemerides, backwards and empty epochs
  std::uint64_t connects = 0;     // live: successful (re)connections
  std::uint64_t disconnects = 0;  // live: connection lost or attempt failed
};

class ReceiverSource {
 public:
  using EpochSink = std::function<void(const gnss::ObservationEpoch&)>;
  using EphemerisSink = std::function<void(const gnss::Ephemeris&)>;
  using LogSink = std::function<void(const std::string&)>;

  // receiver: the RTKLIB receiver number stamped on the epochs. approx_time_gps_ns: the
  // week RTCM 3 needs (0: the computer's clock). Opens files at once: throws
  // std::runtime_error naming a file that cannot be read. Live sources connect in poll().
  ReceiverSource(SourceSpec spec, std::uint8_t receiver, gnss::GpsTimeNs approx_time_gps_ns,
                 LogSink log = {});
  ~ReceiverSource();
  ReceiverSource(const ReceiverSource&) = delete;
  ReceiverSource& operator=(const ReceiverSource&) = delete;

  // Replays: the first epoch's time tag (decodes ahead to it); nullopt for live
  // sources and for a replay without a single epoch.
  std::optional<gnss::GpsTimeNs> first_epoch_gps_ns();

  // Hands over, in stream order, the ephemerides and the epochs whose time tag is not
  // later than due_gps_ns (replays; live sources deliver as bytes arrive), waiting at
  // most timeout_ms for input. Returns false once a replay has delivered its last epoch.
  bool poll(gnss::GpsTimeNs due_gps_ns, int timeout_ms, const EpochSink& on_epoch,
            const EphemerisSink& on_ephemeris);

  // RINEX replays: the navigation files' ionosphere parameters; byte streams: the
  // decoder's navigation data (every ephemeris and ionosphere model so far).
  const gnss::NavigationData* navigation() const;
  SourceCounters counters() const;
  // Live sources: a link is up. Replays: always true.
  bool connected() const { return !spec_.live() || stream_.has_value(); }
  const SourceSpec& spec() const { return spec_; }

 private:
  using Event = std::variant<gnss::ObservationEpoch, gnss::Ephemeris>;
  long read_more(int timeout_ms);  // bytes fed; 0 none (yet); -1 the replayed file ended
  void log(const std::string& text) const;

  SourceSpec spec_;
  LogSink log_;
  std::unique_ptr<gnss::ReceiverDecoder> decoder_;
  std::optional<gnss::ByteStream> stream_;
  bool stream_ended_ = false;
  std::deque<Event> pending_;
  // RINEX
  std::unique_ptr<gnss::NavigationData> rinex_nav_;
  std::vector<gnss::ObservationEpoch> rinex_epochs_;
  std::vector<gnss::Ephemeris> rinex_ephemerides_;  // in order of transmission
  std::size_t rinex_epoch_ = 0, rinex_ephemeris_ = 0;
  SourceCounters rinex_counters_;
  gnss::GpsTimeNs last_epoch_ns_ = 0;
  // Live links: next attempt (steady clock, ns) and backoff, 0.5 s doubling to 8 s, reset by data.
  std::int64_t next_attempt_ns_ = 0;
  double backoff_s_ = 0.5;
  std::int64_t last_data_ns_ = 0;  // steady clock: a live link silent for 10 s is reopened
  std::uint64_t connects_ = 0, disconnects_ = 0;
};

}  // namespace coopnav::cli
