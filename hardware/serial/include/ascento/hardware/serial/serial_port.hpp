// A serial line in raw mode (termios): 8N1, no flow control, no echo, no line discipline,
// non-blocking reads. For the IMU bridge (1 Mbaud) and the Multiflex (115200 baud).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace ascento::hardware::serial {

class SerialPort {
 public:
  // Opens and configures `path`. `baud` must be a standard termios rate (9600 .. 4000000).
  // Throws std::system_error naming the path (missing device, permission, not a tty) or
  // std::invalid_argument for an unsupported rate. Configure time only.
  SerialPort(const std::string& path, int baud);
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  // Reads what is available, up to `n` bytes: >= 0 bytes read, -errno on error. Never blocks.
  long read_some(std::uint8_t* buf, std::size_t n) noexcept;
  long write_some(const std::uint8_t* buf, std::size_t n) noexcept;
  bool wait_readable(std::int64_t timeout_ns) const noexcept;
  int fd() const noexcept { return fd_; }
  const std::string& path() const noexcept { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
};

// The termios speed constant of `baud`, or 0 if unsupported.
unsigned baud_constant(int baud) noexcept;

}  // namespace ascento::hardware::serial
