// Live IMU sources behind one interface: an Xsens MT streaming MTData2 over a serial port, or IMU CSV lines (the
// format of read_imu_csv) from a serial port, a pipe, a file or stdin.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "vinav/sensors/live/host_clock.h"
#include "vinav/sensors/live/serial_port.h"
#include "vinav/sensors/live/xsens_imu.h"
#include "vinav/sensors/types.h"

namespace vinav::live {

struct ImuStreamStats {
  std::uint64_t samples = 0;       ///< delivered
  std::uint64_t bytes = 0;         ///< read from the device
  std::uint64_t bad_records = 0;   ///< CSV lines or MTData2 packets that failed to parse (skipped)
  std::string first_bad;           ///< the first such failure, with its line or byte position
  std::uint64_t lost_packets = 0;  ///< Xsens: gaps in the packet counter
  std::uint64_t other_messages = 0;///< Xsens: messages that are not MTData2 (acknowledgements, errors)
  XsensParserStats framing;        ///< Xsens: checksum errors, resyncs
};

class ImuStream {
 public:
  enum class Status { Sample, Timeout, End };
  virtual ~ImuStream() = default;
  /// Waits up to timeout for the next sample: Sample (*out filled), Timeout, or End (the stream closed cleanly,
  /// e.g. stdin at end of file). Throws DeviceError when the device goes away, InputError for a bad CSV line when
  /// skip_bad is off.
  virtual Status next(ImuSample* out, std::chrono::milliseconds timeout) = 0;
  virtual const std::string& name() const = 0;
  virtual ImuStreamStats stats() const = 0;
};

struct ImuStreamOptions {
  int baud = 115200;            ///< serial ports, unless the spec names one ("xsens:/dev/ttyUSB0@921600")
  XsensImuOptions xsens;
  bool skip_bad = true;         ///< a corrupt line or packet is skipped and counted (false: CSV lines throw)
  /// CSV: stamp each line with its host arrival time instead of the stamp it carries (for a device that sends
  /// its own clock, which the camera does not share).
  bool csv_host_stamps = false;
};

/// "xsens:PORT[@BAUD]", "csv:-" (stdin), "csv:PORT[@BAUD]" (a serial port), "csv:FILE" (a file or named pipe).
/// Throws DeviceError (see open_serial_port) or std::invalid_argument for a malformed spec.
std::unique_ptr<ImuStream> open_imu_stream(const std::string& spec, const HostClock& clock,
                                           const ImuStreamOptions& options = {});

/// The streams on an already open byte stream (tests, pty, pipes).
std::unique_ptr<ImuStream> make_xsens_stream(ByteStream bytes, const HostClock& clock,
                                             const ImuStreamOptions& options = {});
std::unique_ptr<ImuStream> make_csv_stream(ByteStream bytes, const HostClock& clock,
                                           const ImuStreamOptions& options = {});

}  // namespace vinav::live
