#include "ascento/hardware/serial/serial_port.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <stdexcept>
#include <system_error>

namespace ascento::hardware::serial {

unsigned baud_constant(int baud) noexcept {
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
    case 500000:
      return B500000;
    case 921600:
      return B921600;
    case 1000000:
      return B1000000;
    case 1500000:
      return B1500000;
    case 2000000:
      return B2000000;
    case 3000000:
      return B3000000;
    case 4000000:
      return B4000000;
    default:
      return 0;
  }
}

SerialPort::SerialPort(const std::string& path, int baud) : path_(path) {
  const unsigned speed = baud_constant(baud);
  if (speed == 0)
    throw std::invalid_argument("serial port " + path + ": unsupported baud rate " +
                                std::to_string(baud));
  fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0)
    throw std::system_error(errno, std::generic_category(), "serial port " + path + ": open");
  termios t{};
  if (::tcgetattr(fd_, &t) < 0) {
    const int e = errno;
    ::close(fd_);
    throw std::system_error(e, std::generic_category(), "serial port " + path + ": not a terminal");
  }
  ::cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cflag &= ~(CSTOPB | PARENB | CRTSCTS);
  t.c_iflag &= ~(IXON | IXOFF | IXANY);
  t.c_cc[VMIN] = 0;  // reads return what is there; poll() does the waiting
  t.c_cc[VTIME] = 0;
  ::cfsetispeed(&t, speed);
  ::cfsetospeed(&t, speed);
  if (::tcsetattr(fd_, TCSANOW, &t) < 0) {
    const int e = errno;
    ::close(fd_);
    throw std::system_error(e, std::generic_category(), "serial port " + path + ": tcsetattr");
  }
  ::tcflush(fd_, TCIOFLUSH);  // bytes from before we configured the line are of unknown framing
}

SerialPort::~SerialPort() {
  if (fd_ >= 0) ::close(fd_);
}

long SerialPort::read_some(std::uint8_t* buf, std::size_t n) noexcept {
  const ssize_t r = ::read(fd_, buf, n);
  if (r < 0) return (errno == EAGAIN || errno == EINTR) ? 0 : -errno;
  return r;
}

long SerialPort::write_some(const std::uint8_t* buf, std::size_t n) noexcept {
  const ssize_t r = ::write(fd_, buf, n);
  if (r < 0) return (errno == EAGAIN || errno == EINTR) ? 0 : -errno;
  return r;
}

bool SerialPort::wait_readable(std::int64_t timeout_ns) const noexcept {
  pollfd p{fd_, POLLIN, 0};
  timespec ts{static_cast<time_t>(timeout_ns / 1000000000LL),
              static_cast<long>(timeout_ns % 1000000000LL)};
  return ::ppoll(&p, 1, &ts, nullptr) > 0 && (p.revents & POLLIN);
}

}  // namespace ascento::hardware::serial
