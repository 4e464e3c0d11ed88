// Receiver byte streams (u-blox UBX RXM-RAWX + RXM-SFRBX, RTCM 3) decoded with
// RTKLIB's decoders into observation epochs and broadcast ephemerides.
//
// Bytes may come from a file, a serial device, a socket, or a DDS message, in
// pieces of any size: feed() keeps the decoder state between calls. Corrupt or
// truncated messages are skipped and counted, never fatal.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>

#include "coopnav/gnss/ephemeris.hpp"
#include "coopnav/gnss/navigation_data.hpp"
#include "coopnav/gnss/observation.hpp"

namespace coopnav::gnss {

enum class ReceiverFormat : std::uint8_t { ubx, rtcm3 };

struct DecoderCounters {
  std::uint64_t bytes = 0;
  std::uint64_t epochs = 0;       // observation epochs delivered
  std::uint64_t ephemerides = 0;  // ephemerides delivered
  std::uint64_t ionosphere_updates = 0;
  std::uint64_t decode_errors = 0;     // messages RTKLIB rejected (checksum, length, content)
  std::uint64_t backwards_epochs = 0;  // epochs not newer than the previous one: dropped
  std::uint64_t rejected_signals = 0;  // NaN/Inf or absurd observables removed
  std::uint64_t empty_epochs = 0;      // epochs left without a usable satellite: dropped
  // RTCM 3 messages refused before RTKLIB sees them: every type coopnav does not use (station and
  // antenna descriptors 1007/1008/1033, whose string lengths RTKLIB 2.4.3 writes unbounded, SSR,
  // proprietary), so a crafted one cannot reach those decoders.
  std::uint64_t refused_messages = 0;
};

class ReceiverDecoder {
 public:
  using EpochSink = std::function<void(const ObservationEpoch&)>;
  using EphemerisSink = std::function<void(const Ephemeris&)>;

  // receiver is the RTKLIB receiver number stamped on the epochs (1 rover, 2 base).
  explicit ReceiverDecoder(ReceiverFormat format, std::uint8_t receiver = 1);
  ~ReceiverDecoder();
  ReceiverDecoder(const ReceiverDecoder&) = delete;
  ReceiverDecoder& operator=(const ReceiverDecoder&) = delete;

  // RTCM 3 observation messages carry only the time of week: the decoder takes
  // the week from this time (by default the computer's clock, right for live
  // streams; a recorded log needs a time within half a week of it). UBX carries
  // the week itself and ignores it.
  void set_approximate_time(GpsTimeNs t_gps_ns);

  void on_epoch(EpochSink sink);
  void on_ephemeris(EphemerisSink sink);

  // Decodes a piece of a stream.
  void feed(std::span<const std::uint8_t> bytes);

  // Decodes a whole file with RTKLIB's file reader. Throws std::runtime_error
  // naming the file when it cannot be opened.
  void decode_file(const std::string& path);

  // Every ephemeris and ionosphere model decoded so far, ready for SPP / CDGNSS.
  const NavigationData& navigation() const;
  const DecoderCounters& counters() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace coopnav::gnss
