#include "receiver_source.hpp"

#include <poll.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "coopnav/gnss/rinex.hpp"

namespace coopnav::cli {
namespace {

constexpr std::int64_t kSilentLinkNs = 10'000'000'000;

std::int64_t steady_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> out;
  std::size_t pos = 0;
  for (;;) {
    const std::size_t at = text.find(sep, pos);
    out.push_back(text.substr(pos, at == std::string::npos ? std::string::npos : at - pos));
    if (at == std::string::npos) return out;
    pos = at + 1;
  }
}

int parse_int(const std::string& text, const std::string& what, long lo, long hi) {
  std::size_t used = 0;
  long v = 0;
  try {
    v = std::stol(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (text.empty() || used != text.size() || v < lo || v > hi)
    throw std::invalid_argument("--source: " + what + " '" + text + "' is not a number in [" +
                                std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<int>(v);
}

const char* format_name(gnss::ReceiverFormat f) { return f == gnss::ReceiverFormat::ubx ? "ubx" : "rtcm3"; }

// When a receiver would have had an ephemeris: its transmission time, never after its
// reference time (some files leave the transmission time empty).
gnss::GpsTimeNs release_time(const gnss::Ephemeris& e) {
  if (const auto* k = std::get_if<gnss::KeplerEphemeris>(&e)) {
    if (k->transmission_gps_ns <= 0) return k->toe_gps_ns;
    return std::min(k->transmission_gps_ns, k->toe_gps_ns);
  }
  const auto& g = std::get<gnss::GlonassEphemeris>(e);
  return g.frame_time_gps_ns > 0 ? std::min(g.frame_time_gps_ns, g.toe_gps_ns) : g.toe_gps_ns;
}

}  // namespace

std::string SourceSpec::describe() const {
  switch (kind) {
    case Kind::sim:
      return "sim";
    case Kind::file:
      return std::string(format_name(format)) + ":" + path;
    case Kind::rinex: {
      std::string s = "rinex:" + path;
      for (const auto& n : nav_files) s += "," + n;
      return s;
    }
    case Kind::serial:
      return "serial:" + path + "@" + std::to_string(baud) + " (" + format_name(format) + ")";
    case Kind::tcp:
      return "tcp:" + path + ":" + std::to_string(port) + " (" + format_name(format) + ")";
  }
  return "?";
}

SourceSpec parse_source(const std::string& text, gnss::ReceiverFormat live_format) {
  SourceSpec s;
  if (text == "sim") return s;
  const std::size_t colon = text.find(':');
  const std::string kind = text.substr(0, colon);
  const std::string rest = colon == std::string::npos ? std::string() : text.substr(colon + 1);
  const std::string usage =
      " (sim | ubx:FILE | rtcm3:FILE | rinex:OBS[,NAV...] | serial:DEVICE[@BAUD] | tcp:HOST:PORT)";
  if (colon == std::string::npos || rest.empty())
    throw std::invalid_argument("--source: '" + text + "' is not a source" + usage);
  if (kind == "ubx" || kind == "rtcm3") {
    s.kind = SourceSpec::Kind::file;
    s.format = kind == "ubx" ? gnss::ReceiverFormat::ubx : gnss::ReceiverFormat::rtcm3;
    s.path = rest;
  } else if (kind == "rinex") {
    auto parts = split(rest, ',');
    for (const auto& p : parts)
      if (p.empty()) throw std::invalid_argument("--source: empty file name in '" + text + "'");
    s.kind = SourceSpec::Kind::rinex;
    s.path = parts.front();
    s.nav_files.assign(parts.begin() + 1, parts.end());
  } else if (kind == "serial") {
    s.kind = SourceSpec::Kind::serial;
    s.format = live_format;
    const std::size_t at = rest.rfind('@');
    s.path = rest.substr(0, at);
    if (at != std::string::npos) s.baud = parse_int(rest.substr(at + 1), "baud rate", 1200, 4'000'000);
    if (s.path.empty()) throw std::invalid_argument("--source: no device in '" + text + "'");
  } else if (kind == "tcp") {
    s.kind = SourceSpec::Kind::tcp;
    s.format = live_format;
    const std::size_t at = rest.rfind(':');
    if (at == std::string::npos || at == 0)
      throw std::invalid_argument("--source: expected tcp:HOST:PORT, got '" + text + "'");
    s.path = rest.substr(0, at);
    if (s.path.size() > 2 && s.path.front() == '[' && s.path.back() == ']')
      s.path = s.path.substr(1, s.path.size() - 2);
    s.port = static_cast<std::uint16_t>(parse_int(rest.substr(at + 1), "port", 1, 65535));
  } else {
    throw std::invalid_argument("--source: unknown kind '" + kind + "'" + usage);
  }
  return s;
}

ReceiverSource::ReceiverSource(SourceSpec spec, std::uint8_t receiver, gnss::GpsTimeNs approx_time_gps_ns,
                               LogSink log)
    : spec_(std::move(spec)), log_(std::move(log)) {
  if (spec_.kind == SourceSpec::Kind::sim)
    throw std::invalid_argument("ReceiverSource: the simulator is not a receiver source");
  if (spec_.kind == SourceSpec::Kind::rinex) {
    gnss::RinexObservations obs = gnss::read_rinex_observations(spec_.path, receiver);
    rinex_epochs_ = std::move(obs.epochs);
    rinex_nav_ = std::make_unique<gnss::NavigationData>(
        spec_.nav_files.empty() ? gnss::NavigationData() : gnss::NavigationData::from_rinex(spec_.nav_files));
    rinex_ephemerides_ = rinex_nav_->ephemerides();
    std::stable_sort(
        rinex_ephemerides_.begin(), rinex_ephemerides_.end(),
        [](const gnss::Ephemeris& a, const gnss::Ephemeris& b) { return release_time(a) < release_time(b); });
    return;
  }
  decoder_ = std::make_unique<gnss::ReceiverDecoder>(spec_.format, receiver);
  if (approx_time_gps_ns > 0) decoder_->set_approximate_time(approx_time_gps_ns);
  decoder_->on_epoch([this](const gnss::ObservationEpoch& e) { pending_.emplace_back(e); });
  decoder_->on_ephemeris([this](const gnss::Ephemeris& e) { pending_.emplace_back(e); });
  if (spec_.kind == SourceSpec::Kind::file) stream_.emplace(gnss::ByteStream::open_file(spec_.path));
}

ReceiverSource::~ReceiverSource() = default;

void ReceiverSource::log(const std::string& text) const {
  if (log_) log_(text);
}

std::optional<gnss::GpsTimeNs> ReceiverSource::first_epoch_gps_ns() {
  if (spec_.kind == SourceSpec::Kind::rinex) {
    if (rinex_epochs_.empty()) return std::nullopt;
    return rinex_epochs_.front().t_gps_ns;
  }
  if (spec_.kind != SourceSpec::Kind::file) return std::nullopt;
  for (;;) {
    for (const Event& e : pending_)
      if (const auto* epoch = std::get_if<gnss::ObservationEpoch>(&e)) return epoch->t_gps_ns;
    if (read_more(0) < 0) return std::nullopt;
  }
}

long ReceiverSource::read_more(int timeout_ms) {
  std::array<std::uint8_t, 4096> buffer;
  if (spec_.kind == SourceSpec::Kind::file) {
    if (stream_ended_) return -1;
    const long n = stream_->read_some(buffer, timeout_ms);
    if (n < 0) stream_ended_ = true;
    if (n > 0) decoder_->feed(std::span<const std::uint8_t>(buffer.data(), static_cast<std::size_t>(n)));
    return n;
  }
  // Live: (re)connect when due, read what came, drop the link on an error or hang-up.
  auto retry_later = [&](const std::string& why, const char* what) {
    ++disconnects_;
    char text[64];
    std::snprintf(text, sizeof text, "; %s in %.1f s", what, backoff_s_);
    log(why + text);
    next_attempt_ns_ = steady_now_ns() + static_cast<std::int64_t>(backoff_s_ * 1e9);
    backoff_s_ = std::min(8.0, backoff_s_ * 2.0);
  };
  if (!stream_) {
    const std::int64_t now = steady_now_ns();
    if (now >= next_attempt_ns_) {
      try {
        stream_.emplace(spec_.kind == SourceSpec::Kind::serial
                            ? gnss::ByteStream::open_serial(spec_.path, spec_.baud)
                            : gnss::ByteStream::connect_tcp(spec_.path, spec_.port));
        ++connects_;
        last_data_ns_ = steady_now_ns();
        log("connected to " + spec_.describe());
      } catch (const std::exception& e) {
        retry_later(e.what(), "retrying");
      }
    }
    if (!stream_) {
      const std::int64_t wait_ms =
          std::min<std::int64_t>(timeout_ms, (next_attempt_ns_ - steady_now_ns()) / 1'000'000);
      if (wait_ms > 0) ::poll(nullptr, 0, static_cast<int>(wait_ms));
      return 0;
    }
  }
  const long n = stream_->read_some(buffer, timeout_ms);
  if (n > 0) {
    backoff_s_ = 0.5;
    last_data_ns_ = steady_now_ns();
    decoder_->feed(std::span<const std::uint8_t>(buffer.data(), static_cast<std::size_t>(n)));
    return n;
  }
  if (n < 0) {
    stream_.reset();
    retry_later("lost " + spec_.describe(), "reconnecting");
  } else if (steady_now_ns() - last_data_ns_ > kSilentLinkNs) {
    // A receiver sends every epoch: a link silent this long is half-open or the receiver hung.
    stream_.reset();
    retry_later("no data from " + spec_.describe() + " for 10 s", "reconnecting");
  }
  return 0;
}

bool ReceiverSource::poll(gnss::GpsTimeNs due_gps_ns, int timeout_ms, const EpochSink& on_epoch,
                          const EphemerisSink& on_ephemeris) {
  if (spec_.kind == SourceSpec::Kind::rinex) {
    auto& c = rinex_counters_.decoder;
    // Ephemerides known at the first epoch go out at once, later ones when the replay reaches them.
    const gnss::GpsTimeNs first = rinex_epochs_.empty() ? 0 : rinex_epochs_.front().t_gps_ns;
    for (; rinex_epoch_ < rinex_epochs_.size() || rinex_ephemeris_ < rinex_ephemerides_.size();) {
      const gnss::GpsTimeNs t_eph = rinex_ephemeris_ < rinex_ephemerides_.size()
                                        ? std::max(first, release_time(rinex_ephemerides_[rinex_ephemeris_]))
                                        : std::numeric_limits<gnss::GpsTimeNs>::max();
      const gnss::GpsTimeNs t_obs = rinex_epoch_ < rinex_epochs_.size()
                                        ? rinex_epochs_[rinex_epoch_].t_gps_ns
                                        : std::numeric_limits<gnss::GpsTimeNs>::max();
      if (t_eph <= t_obs) {
        if (t_eph > due_gps_ns && t_eph != first) break;
        ++c.ephemerides;
        on_ephemeris(rinex_ephemerides_[rinex_ephemeris_++]);
        continue;
      }
      if (t_obs > due_gps_ns) break;
      const gnss::ObservationEpoch& e = rinex_epochs_[rinex_epoch_++];
      if (e.t_gps_ns <= last_epoch_ns_) {
        ++c.backwards_epochs;
        continue;
      }
      last_epoch_ns_ = e.t_gps_ns;
      if (e.satellites.empty()) {
        ++c.empty_epochs;
        continue;
      }
      ++c.epochs;
      on_epoch(e);
    }
    // Done with the last epoch: ephemerides transmitted after it belong to no replayed epoch.
    if (rinex_epoch_ >= rinex_epochs_.size()) return false;
    if (timeout_ms > 0) ::poll(nullptr, 0, timeout_ms);
    return true;
  }
  const bool replay = spec_.kind == SourceSpec::Kind::file;
  // Read until an epoch is waiting (replay: it holds the stream until due) or, live, until
  // the input is drained; at most 256 KiB per call so the caller stays responsive.
  for (int reads = 0; reads < 64; ++reads) {
    bool waiting = false;
    for (const Event& e : pending_) waiting = waiting || std::holds_alternative<gnss::ObservationEpoch>(e);
    if (replay && waiting) break;
    const long n = read_more(replay || reads > 0 ? 0 : timeout_ms);
    if (n < 0 || (!replay && n == 0)) break;
  }
  while (!pending_.empty()) {
    Event& front = pending_.front();
    if (auto* e = std::get_if<gnss::ObservationEpoch>(&front)) {
      if (replay && e->t_gps_ns > due_gps_ns) break;
      on_epoch(*e);
    } else {
      on_ephemeris(std::get<gnss::Ephemeris>(front));
    }
    pending_.pop_front();
  }
  if (replay && stream_ended_ && pending_.empty()) return false;
  if (replay && !pending_.empty() && timeout_ms > 0) ::poll(nullptr, 0, std::min(timeout_ms, 5));
  return true;
}

const gnss::NavigationData* ReceiverSource::navigation() const {
  if (rinex_nav_) return rinex_nav_.get();
  if (decoder_) return &decoder_->navigation();
  return nullptr;
}

SourceCounters ReceiverSource::counters() const {
  if (spec_.kind == SourceSpec::Kind::rinex) return rinex_counters_;
  SourceCounters c;
  c.decoder = decoder_->counters();
  c.connects = connects_;
  c.disconnects = disconnects_;
  return c;
}

}  // namespace coopnav::cli
