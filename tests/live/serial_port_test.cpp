// Serial ports and IMU streams: clear errors (missing port, permission, not a tty, bad baud), and the happy path
// on a pseudo-terminal (openpty) for Xsens MTData2 and CSV lines, a pipe for stdin-like CSV, and unplugging.
#include "vinav/sensors/live/serial_port.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "vinav/sensors/errors.h"
#include "vinav/sensors/live/device_error.h"
#include "vinav/sensors/live/imu_stream.h"
#include "vinav/sensors/live/xsens_mt.h"

namespace vinav::live {
namespace {

using namespace std::chrono_literals;

template <typename F>
DeviceError::Kind device_error_kind(F&& f, std::string* message) {
  try {
    f();
  } catch (const DeviceError& e) {
    *message = e.what();
    return e.kind();
  }
  ADD_FAILURE() << "no DeviceError thrown";
  return DeviceError::Kind::Io;
}

/// A pseudo-terminal: the test writes to master, the code under test opens the slave by its name.
struct Pty {
  int master = -1, slave = -1;
  std::string slave_name;
  Pty() {
    char name[256];
    if (::openpty(&master, &slave, name, nullptr, nullptr) != 0) return;
    slave_name = name;
  }
  ~Pty() {
    if (master >= 0) ::close(master);
    if (slave >= 0) ::close(slave);
  }
  void write(const std::string& s) const { ASSERT_EQ(::write(master, s.data(), s.size()), static_cast<ssize_t>(s.size())); }
  void write(const std::vector<std::uint8_t>& b) const {
    ASSERT_EQ(::write(master, b.data(), b.size()), static_cast<ssize_t>(b.size()));
  }
};

TEST(SerialPort, MissingPortSaysSo) {
  std::string msg;
  EXPECT_EQ(device_error_kind([] { open_serial_port("/dev/ttyUSB_vinav_missing", 115200); }, &msg),
            DeviceError::Kind::NotFound);
  EXPECT_NE(msg.find("/dev/ttyUSB_vinav_missing: no such serial port"), std::string::npos) << msg;
  HostClock clock;
  EXPECT_EQ(device_error_kind([&] { open_imu_stream("xsens:/dev/ttyUSB_vinav_missing@921600", clock); }, &msg),
            DeviceError::Kind::NotFound);
}

/// Opening a mode-000 file as a non-root user fails with EACCES, as a port owned by root:dialout does.
std::pair<DeviceError::Kind, std::string> open_without_permission(const std::string& path) {
  try {
    open_serial_port(path, 115200);
  } catch (const DeviceError& e) {
    return {e.kind(), e.what()};
  }
  return {DeviceError::Kind::Io, "no DeviceError thrown"};
}

TEST(SerialPort, PermissionDeniedNamesTheGroup) {
  const std::filesystem::path p = std::filesystem::temp_directory_path() / ("vinav_noperm_" + std::to_string(::getpid()));
  std::ofstream(p) << "x";
  std::filesystem::permissions(p, std::filesystem::perms::none);
  if (::geteuid() != 0) {
    const auto [kind, msg] = open_without_permission(p.string());
    EXPECT_EQ(kind, DeviceError::Kind::PermissionDenied) << msg;
    EXPECT_NE(msg.find("permission denied"), std::string::npos) << msg;
    EXPECT_NE(msg.find("dialout"), std::string::npos) << msg;
  } else {
    // Root opens any file: check in a child that gives up root first (uid 65534, "nobody").
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      if (::setgid(65534) != 0 || ::setuid(65534) != 0) ::_exit(3);
      const auto [kind, msg] = open_without_permission(p.string());
      const bool ok = kind == DeviceError::Kind::PermissionDenied && msg.find("dialout") != std::string::npos;
      ::_exit(ok ? 0 : 1);
    }
    int status = 0;
    ::waitpid(child, &status, 0);
    ASSERT_TRUE(WIFEXITED(status));
    if (WEXITSTATUS(status) == 3) GTEST_SKIP() << "cannot drop root in this environment";
    EXPECT_EQ(WEXITSTATUS(status), 0) << "the child did not see PermissionDenied naming 'dialout'";
  }
  std::filesystem::remove(p);
}

TEST(SerialPort, RegularFileIsNotASerialPortAndBaudIsChecked) {
  const std::filesystem::path p = std::filesystem::temp_directory_path() / ("vinav_plain_" + std::to_string(::getpid()));
  std::ofstream(p) << "x";
  std::string msg;
  EXPECT_EQ(device_error_kind([&] { open_serial_port(p.string(), 115200); }, &msg), DeviceError::Kind::NotADevice);
  EXPECT_NE(msg.find("not a serial port"), std::string::npos) << msg;
  EXPECT_EQ(device_error_kind([&] { open_serial_port(p.string(), 12345); }, &msg), DeviceError::Kind::BadSettings);
  EXPECT_NE(msg.find("baud rate 12345 is not supported"), std::string::npos) << msg;
  std::filesystem::remove(p);
  HostClock clock;
  EXPECT_THROW(open_imu_stream("serial:/dev/ttyS0", clock), std::invalid_argument);
  EXPECT_THROW(open_imu_stream("xsens:/dev/ttyS0@fast", clock), std::invalid_argument);
}

TEST(SerialPort, XsensOverAPseudoTerminalThenUnplugged) {
  Pty pty;
  ASSERT_FALSE(pty.slave_name.empty()) << "openpty failed";
  HostClock clock;
  auto imu = open_imu_stream("xsens:" + pty.slave_name + "@921600", clock);
  std::vector<std::uint8_t> bytes;
  for (int k = 0; k < 20; ++k) {
    XsensMtData2 p;
    p.packet_counter = static_cast<std::uint16_t>(k);
    p.sample_time_fine = static_cast<std::uint32_t>(100 * k);
    p.rate_of_turn = Vec3(0.1 * k, 0, 0);
    p.acceleration = Vec3(0, 0, 9.81);
    const auto m = encode_xsens_message(xsens::kMidMtData2, encode_mtdata2(p));
    bytes.insert(bytes.end(), m.begin(), m.end());
    if (k == 5) bytes.insert(bytes.end(), {0xFA, 0xFF, 0x36, 0x30, 0x00});  // a torn message
  }
  pty.write(bytes);
  ImuSample s;
  for (int k = 0; k < 20; ++k) {
    ASSERT_EQ(imu->next(&s, 1000ms), ImuStream::Status::Sample) << k;
    EXPECT_NEAR(s.gyro.x(), 0.1 * k, 1e-6);
    EXPECT_NEAR(s.accel.z(), 9.81, 1e-6);
  }
  EXPECT_EQ(imu->next(&s, 20ms), ImuStream::Status::Timeout);
  EXPECT_EQ(imu->stats().samples, 20u);
  EXPECT_GE(imu->stats().framing.checksum_errors, 1u);
  ::close(pty.master);  // the USB adapter is pulled out: the slave reads EIO
  pty.master = -1;
  std::string msg;
  EXPECT_EQ(device_error_kind([&] { imu->next(&s, 1000ms); }, &msg), DeviceError::Kind::Unplugged);
  EXPECT_NE(msg.find("unplugged"), std::string::npos) << msg;
}

TEST(SerialPort, CsvLinesOverAPseudoTerminal) {
  Pty pty;
  ASSERT_FALSE(pty.slave_name.empty());
  HostClock clock;
  auto imu = open_imu_stream("csv:" + pty.slave_name, clock);
  pty.write("#timestamp [ns],wx,wy,wz,ax,ay,az\r\n1000000000,0.1,0.2,0.3,0,0,9.81\r\n10000000");
  ImuSample s;
  ASSERT_EQ(imu->next(&s, 1000ms), ImuStream::Status::Sample);
  EXPECT_EQ(s.t, 1000000000);
  EXPECT_EQ(imu->next(&s, 20ms), ImuStream::Status::Timeout);  // half a line: wait for the rest
  pty.write("10,0.1,0.2,0.3,0,0,9.8\r\nnot,a,line\r\n1020000000,1,2,3,4,5,6\r\n");
  ASSERT_EQ(imu->next(&s, 1000ms), ImuStream::Status::Sample);
  EXPECT_EQ(s.t, 1000000010);
  ASSERT_EQ(imu->next(&s, 1000ms), ImuStream::Status::Sample);
  EXPECT_EQ(s.t, 1020000000);
  EXPECT_EQ(s.accel.z(), 6.0);
  EXPECT_EQ(imu->stats().bad_records, 1u);
  EXPECT_NE(imu->stats().first_bad.find(":4: column 1"), std::string::npos) << imu->stats().first_bad;
}

TEST(SerialPort, CsvFromAPipeEndsCleanlyAndStrictModeThrows) {
  for (bool skip : {true, false}) {
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    const std::string text = "t,wx,wy,wz,ax,ay,az\n0.5,1,2,3,4,5,6\n0.4,1,2,3,4,5,6\n0.6,1,2,3,4,5,6";
    ASSERT_EQ(::write(fds[1], text.data(), text.size()), static_cast<ssize_t>(text.size()));
    ::close(fds[1]);
    HostClock clock;
    ImuStreamOptions options;
    options.skip_bad = skip;
    auto imu = make_csv_stream(ByteStream(fds[0], true, "stdin"), clock, options);
    ImuSample s;
    ASSERT_EQ(imu->next(&s, 1000ms), ImuStream::Status::Sample);
    EXPECT_EQ(s.t, 500000000);
    if (skip) {
      ASSERT_EQ(imu->next(&s, 1000ms), ImuStream::Status::Sample);  // the last line has no newline
      EXPECT_EQ(s.t, 600000000);
      EXPECT_EQ(imu->stats().bad_records, 1u);
      EXPECT_EQ(imu->next(&s, 1000ms), ImuStream::Status::End);
    } else {
      try {
        imu->next(&s, 1000ms);
        ADD_FAILURE() << "expected InputError";
      } catch (const InputError& e) {
        EXPECT_EQ(e.line(), 3);
        EXPECT_NE(std::string(e.what()).find("stdin:3: column 1: timestamp 0.4 is earlier than the stamp of line 2"),
                  std::string::npos)
            << e.what();
      }
    }
  }
}

}  // namespace
}  // namespace vinav::live
