#include "coopnav/gnss/byte_stream.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace coopnav::gnss {
namespace {

speed_t baud_constant(int baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 921600:
      return B921600;
    default:
      throw std::runtime_error("unsupported serial baud rate " + std::to_string(baud));
  }
}

std::string error_text() { return std::strerror(errno); }

}  // namespace

ByteStream ByteStream::open_serial(const std::string& device, int baud) {
  const speed_t speed = baud_constant(baud);
  const int fd = ::open(device.c_str(), O_RDONLY | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error("cannot open serial device '" + device + "': " + error_text());
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) {
    ::close(fd);
    throw std::runtime_error("'" + device + "' is not a terminal device: " + error_text());
  }
  ::cfmakeraw(&tio);  // binary: no echo, no line discipline, 8 bits
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  ::cfsetispeed(&tio, speed);
  ::cfsetospeed(&tio, speed);
  if (::tcsetattr(fd, TCSANOW, &tio) != 0) {
    ::close(fd);
    throw std::runtime_error("cannot configure serial device '" + device + "': " + error_text());
  }
  return ByteStream(fd, device);
}

ByteStream ByteStream::connect_tcp(const std::string& host, std::uint16_t port) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  const std::string service = std::to_string(port);
  if (const int rc = ::getaddrinfo(host.c_str(), service.c_str(), &hints, &found); rc != 0) {
    throw std::runtime_error("cannot resolve '" + host + "': " + ::gai_strerror(rc));
  }
  int fd = -1;
  for (addrinfo* a = found; a != nullptr && fd < 0; a = a->ai_next) {
    fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
    if (fd >= 0 && ::connect(fd, a->ai_addr, a->ai_addrlen) != 0) {
      ::close(fd);
      fd = -1;
    }
  }
  ::freeaddrinfo(found);
  const std::string name = host + ":" + service;
  if (fd < 0) throw std::runtime_error("cannot connect to " + name + ": " + error_text());
  return ByteStream(fd, name);
}

ByteStream ByteStream::open_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error("cannot open '" + path + "': " + error_text());
  return ByteStream(fd, path);
}

ByteStream::ByteStream(ByteStream&& other) noexcept : fd_(other.fd_), name_(std::move(other.name_)) {
  other.fd_ = -1;
}

ByteStream& ByteStream::operator=(ByteStream&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = other.fd_;
    name_ = std::move(other.name_);
    other.fd_ = -1;
  }
  return *this;
}

ByteStream::~ByteStream() {
  if (fd_ >= 0) ::close(fd_);
}

long ByteStream::read_some(std::span<std::uint8_t> buffer, int timeout_ms) {
  if (fd_ < 0) return -1;
  pollfd p{fd_, POLLIN, 0};
  const int ready = ::poll(&p, 1, timeout_ms);
  if (ready == 0) return 0;
  if (ready < 0) return errno == EINTR ? 0 : -1;
  const ssize_t n = ::read(fd_, buffer.data(), buffer.size());
  if (n > 0) return static_cast<long>(n);
  if (n < 0 && (errno == EAGAIN || errno == EINTR)) return 0;
  return -1;  // 0 bytes after POLLIN: the other end closed (or a pseudo-terminal hung up)
}

std::uint64_t pump(ByteStream& stream, ReceiverDecoder& decoder, const std::function<bool()>& stop) {
  std::array<std::uint8_t, 4096> buffer;
  std::uint64_t total = 0;
  while (!(stop && stop())) {
    const long n = stream.read_some(buffer, 100);
    if (n < 0) break;
    if (n == 0) continue;
    decoder.feed(std::span<const std::uint8_t>(buffer.data(), static_cast<std::size_t>(n)));
    total += static_cast<std::uint64_t>(n);
  }
  return total;
}

}  // namespace coopnav::gnss
