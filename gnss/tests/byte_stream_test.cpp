// Receiver bytes over a TCP connection (loopback) and a serial line (a
// pseudo-terminal pair) decode to the same epochs as the file.
#include "coopnav/gnss/byte_stream.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <thread>
#include <vector>

#include "coopnav/testing/data.hpp"

namespace coopnav::gnss {
namespace {

std::optional<std::vector<std::uint8_t>> ubx_bytes() {
  const auto path = testing::data_file(testing::shared_data_dir(),
                                       "gnss/instinct_ublox_f9p/Spirent_F9P_static_15min_GE.ubx");
  if (!path) return std::nullopt;
  std::ifstream in(*path, std::ios::binary);
  return std::vector<std::uint8_t>{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::uint64_t epochs_of_file() {
  ReceiverDecoder d(ReceiverFormat::ubx);
  const auto bytes = ubx_bytes();
  d.feed(*bytes);
  return d.counters().epochs;
}

bool write_all(int fd, const std::uint8_t* data, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w <= 0) return false;
    data += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

TEST(ByteStream, TcpLoopbackGivesTheFileEpochs) {
  const auto bytes = ubx_bytes();
  COOPNAV_REQUIRE_DATA(bytes, "u-blox F9P UBX log");
  const int server = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(server, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);  // loopback only
  addr.sin_port = 0;                              // any free port
  ASSERT_EQ(::bind(server, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  ASSERT_EQ(::listen(server, 1), 0);
  socklen_t len = sizeof addr;
  ASSERT_EQ(::getsockname(server, reinterpret_cast<sockaddr*>(&addr), &len), 0);
  std::thread sender([&] {
    const int client = ::accept(server, nullptr, nullptr);
    if (client >= 0) {
      write_all(client, bytes->data(), bytes->size());
      ::close(client);
    }
  });
  ByteStream stream = ByteStream::connect_tcp("127.0.0.1", ntohs(addr.sin_port));
  ReceiverDecoder decoder(ReceiverFormat::ubx);
  const std::uint64_t fed = pump(stream, decoder);
  sender.join();
  ::close(server);
  EXPECT_EQ(fed, bytes->size());
  EXPECT_EQ(decoder.counters().epochs, epochs_of_file());
}

TEST(ByteStream, SerialLineGivesTheFileEpochs) {
  const auto bytes = ubx_bytes();
  COOPNAV_REQUIRE_DATA(bytes, "u-blox F9P UBX log");
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
  ASSERT_GE(master, 0);
  ASSERT_EQ(::grantpt(master), 0);
  ASSERT_EQ(::unlockpt(master), 0);
  const std::string slave = ::ptsname(master);
  termios tio{};
  ASSERT_EQ(::tcgetattr(master, &tio), 0);
  ::cfmakeraw(&tio);
  ASSERT_EQ(::tcsetattr(master, TCSANOW, &tio), 0);
  ByteStream stream = ByteStream::open_serial(slave, 115200);
  ReceiverDecoder decoder(ReceiverFormat::ubx);
  std::thread sender([&] { write_all(master, bytes->data(), bytes->size()); });
  // Stop once everything written has been decoded (a pseudo-terminal has no end-of-file while open).
  const std::uint64_t fed = pump(stream, decoder, [&] { return decoder.counters().bytes >= bytes->size(); });
  sender.join();
  ::close(master);
  EXPECT_EQ(fed, bytes->size());
  EXPECT_EQ(decoder.counters().epochs, epochs_of_file());
}

TEST(ByteStream, UnavailableSourcesAreClearErrors) {
  EXPECT_THROW(ByteStream::open_serial("/nonexistent/ttyUSB9", 115200), std::runtime_error);
  EXPECT_THROW(ByteStream::open_serial("/dev/null", 115200), std::runtime_error);  // not a terminal
  EXPECT_THROW(ByteStream::open_serial("/dev/null", 12345), std::runtime_error);   // no such baud rate
  EXPECT_THROW(ByteStream::open_file("/nonexistent/log.ubx"), std::runtime_error);
  EXPECT_THROW(ByteStream::connect_tcp("127.0.0.1", 1), std::runtime_error);  // nothing listens
}

}  // namespace
}  // namespace coopnav::gnss
