// UBX or RTCM 3 bytes through coopnav's receiver layer (gnss::ReceiverDecoder, RTKLIB's decoders
// behind it), in pieces as a serial port delivers them. FUZZ_RECEIVER_FORMAT picks the format.
#include <algorithm>
#include <cstdint>
#include <span>

#include "coopnav/gnss/receiver.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace coopnav::gnss;
  ReceiverDecoder decoder(ReceiverFormat::FUZZ_RECEIVER_FORMAT);
  // A fixed week for RTCM's time of week: the same input decodes the same way on every run.
  decoder.set_approximate_time(1'300'000'000'000'000'000);
  std::size_t epochs = 0;
  decoder.on_epoch([&](const ObservationEpoch& e) { epochs += e.satellites.size(); });
  decoder.on_ephemeris([&](const Ephemeris&) { ++epochs; });
  const std::span<const std::uint8_t> bytes(data, size);
  // Pieces of 1..64 bytes, their sizes from the data itself: frames split at every offset.
  std::size_t at = 0;
  while (at < bytes.size()) {
    const std::size_t n = std::min<std::size_t>(bytes.size() - at, 1 + (bytes[at] & 63));
    decoder.feed(bytes.subspan(at, n));
    at += n;
  }
  (void)decoder.navigation();
  return 0;
}
