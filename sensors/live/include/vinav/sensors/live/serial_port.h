// Byte streams from the operating system: a serial port opened raw through termios at a chosen baud rate, or a
// borrowed descriptor such as stdin, read with a timeout.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>

namespace vinav::live {

/// A readable file descriptor, owned (closed on destruction) or borrowed (stdin). Move-only.
class ByteStream {
 public:
  enum class Read { Data, Timeout, End };

  ByteStream() = default;
  /// Whether fd is a terminal is read here: after a hang-up isatty() itself fails.
  ByteStream(int fd, bool owned, std::string name);
  ~ByteStream();
  ByteStream(ByteStream&& other) noexcept;
  ByteStream& operator=(ByteStream&& other) noexcept;
  ByteStream(const ByteStream&) = delete;
  ByteStream& operator=(const ByteStream&) = delete;

  /// Waits up to timeout for bytes; Data with *n > 0, Timeout, or End (end of file: a closed pipe, stdin at EOF).
  /// Throws DeviceError(Unplugged) when the device goes away (EIO, ENXIO, ENODEV: a USB adapter pulled out).
  Read read_some(std::uint8_t* buffer, std::size_t capacity, std::size_t* n, std::chrono::milliseconds timeout);
  /// Writes all bytes (tests, configuring a device); throws DeviceError on failure.
  void write_all(const std::uint8_t* bytes, std::size_t n);
  int fd() const { return fd_; }
  const std::string& name() const { return name_; }

 private:
  int fd_ = -1;
  bool owned_ = false;
  bool terminal_ = false;  ///< a serial port or pty: end of file there means the device is gone
  std::string name_;
};

/// Opens a serial port raw (8N1, no flow control, no echo, no line discipline) at baud. Throws DeviceError:
/// NotFound (no such port — nothing plugged in?), PermissionDenied (with the 'dialout' group hint), Busy,
/// NotADevice (not a terminal), BadSettings (a baud rate termios has no constant for).
ByteStream open_serial_port(const std::string& path, int baud);

/// stdin, borrowed (not closed).
ByteStream standard_input();

}  // namespace vinav::live
