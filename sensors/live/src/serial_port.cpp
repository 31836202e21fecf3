// ByteStream (poll + read with device-loss detection) and open_serial_port (termios raw mode, baud table).
#include "vinav/sensors/live/serial_port.h"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "vinav/sensors/live/device_error.h"

namespace vinav::live {

namespace {

std::string os_error(int err) { return std::string(std::strerror(err)); }

bool baud_constant(int baud, speed_t* out) {
  switch (baud) {
    case 9600: *out = B9600; return true;
    case 19200: *out = B19200; return true;
    case 38400: *out = B38400; return true;
    case 57600: *out = B57600; return true;
    case 115200: *out = B115200; return true;
    case 230400: *out = B230400; return true;
    case 460800: *out = B460800; return true;
    case 921600: *out = B921600; return true;
    case 1000000: *out = B1000000; return true;
    case 2000000: *out = B2000000; return true;
    case 4000000: *out = B4000000; return true;
    default: return false;
  }
}

}  // namespace

ByteStream::ByteStream(int fd, bool owned, std::string name)
    : fd_(fd), owned_(owned), terminal_(fd >= 0 && ::isatty(fd)), name_(std::move(name)) {}

ByteStream::~ByteStream() {
  if (owned_ && fd_ >= 0) ::close(fd_);
}

ByteStream::ByteStream(ByteStream&& other) noexcept
    : fd_(other.fd_), owned_(other.owned_), terminal_(other.terminal_), name_(std::move(other.name_)) {
  other.fd_ = -1;
  other.owned_ = false;
}

ByteStream& ByteStream::operator=(ByteStream&& other) noexcept {
  if (this != &other) {
    if (owned_ && fd_ >= 0) ::close(fd_);
    fd_ = other.fd_;
    owned_ = other.owned_;
    terminal_ = other.terminal_;
    name_ = std::move(other.name_);
    other.fd_ = -1;
    other.owned_ = false;
  }
  return *this;
}

ByteStream::Read ByteStream::read_some(std::uint8_t* buffer, std::size_t capacity, std::size_t* n,
                                       std::chrono::milliseconds timeout) {
  *n = 0;
  pollfd p{fd_, POLLIN, 0};
  int r;
  do {
    r = ::poll(&p, 1, static_cast<int>(timeout.count()));
  } while (r < 0 && errno == EINTR);
  if (r < 0) throw DeviceError(DeviceError::Kind::Io, name_ + ": poll failed: " + os_error(errno));
  if (r == 0) return Read::Timeout;
  ssize_t got;
  do {
    got = ::read(fd_, buffer, capacity);
  } while (got < 0 && errno == EINTR);
  if (got > 0) {
    *n = static_cast<std::size_t>(got);
    return Read::Data;
  }
  if (got == 0) {
    // End of file on a pipe or file is a clean end; a terminal that hangs up has lost its device.
    if (!terminal_) return Read::End;
    throw DeviceError(DeviceError::Kind::Unplugged, name_ + ": the port hung up: unplugged?");
  }
  const int err = errno;
  if (err == EAGAIN || err == EWOULDBLOCK) return Read::Timeout;
  if (err == EIO || err == ENXIO || err == ENODEV)
    throw DeviceError(DeviceError::Kind::Unplugged,
                      name_ + ": the device stopped responding (" + os_error(err) + "): unplugged?");
  throw DeviceError(DeviceError::Kind::Io, name_ + ": read failed: " + os_error(err));
}

void ByteStream::write_all(const std::uint8_t* bytes, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd_, bytes, n);
    if (w < 0 && errno == EINTR) continue;
    if (w < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      pollfd p{fd_, POLLOUT, 0};
      ::poll(&p, 1, 100);
      continue;
    }
    if (w < 0) throw DeviceError(DeviceError::Kind::Io, name_ + ": write failed: " + os_error(errno));
    bytes += w;
    n -= static_cast<std::size_t>(w);
  }
}

ByteStream open_serial_port(const std::string& path, int baud) {
  speed_t speed;
  if (!baud_constant(baud, &speed))
    throw DeviceError(DeviceError::Kind::BadSettings,
                      path + ": baud rate " + std::to_string(baud) +
                          " is not supported (9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600, 1000000, "
                          "2000000, 4000000)");
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    if (err == ENOENT || err == ENXIO || err == ENODEV)
      throw DeviceError(DeviceError::Kind::NotFound,
                        path + ": no such serial port (is the IMU plugged in? `ls /dev/ttyUSB* /dev/ttyACM*`)");
    if (err == EACCES || err == EPERM)
      throw DeviceError(DeviceError::Kind::PermissionDenied,
                        path + ": permission denied (add the user to the group owning the port, usually 'dialout': "
                               "`sudo usermod -aG dialout $USER`, then log in again)");
    if (err == EBUSY)
      throw DeviceError(DeviceError::Kind::Busy, path + ": busy (another program holds the port)");
    throw DeviceError(DeviceError::Kind::Io, path + ": cannot open: " + os_error(err));
  }
  ByteStream stream(fd, true, path);
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0)
    throw DeviceError(DeviceError::Kind::NotADevice,
                      path + ": not a serial port (" + os_error(errno) + "); for a file or pipe use csv:-");
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~(CSTOPB | PARENB | CRTSCTS);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  if (::cfsetispeed(&tio, speed) != 0 || ::cfsetospeed(&tio, speed) != 0 || ::tcsetattr(fd, TCSANOW, &tio) != 0)
    throw DeviceError(DeviceError::Kind::BadSettings,
                      path + ": cannot set " + std::to_string(baud) + " baud raw mode: " + os_error(errno));
  ::tcflush(fd, TCIFLUSH);  // drop bytes that arrived before we were listening
  return stream;
}

ByteStream standard_input() { return ByteStream(STDIN_FILENO, false, "stdin"); }

}  // namespace vinav::live
