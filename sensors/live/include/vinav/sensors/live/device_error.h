// Errors of live devices (serial ports, the Kinect): what went wrong, in words a user can act on.
#pragma once

#include <stdexcept>
#include <string>

namespace vinav::live {

/// A live device that cannot be opened or stops working. kind() lets callers react (e.g. a run ends with
/// "unplugged" in its note); what() is the message for the user, naming the device and what to try.
class DeviceError : public std::runtime_error {
 public:
  enum class Kind {
    NotFound,          ///< the port or device does not exist (nothing plugged in)
    PermissionDenied,  ///< exists, but the user may not open it
    Busy,              ///< held by another process
    NotADevice,        ///< the path is not a serial port / the device is not what was expected
    Unplugged,         ///< stopped delivering data mid-run (I/O error, end of stream, watchdog)
    Io,                ///< any other operating-system or driver failure
    BadSettings,       ///< unsupported baud rate, invalid options
  };
  DeviceError(Kind kind, const std::string& what) : std::runtime_error(what), kind_(kind) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

/// "not_found", "permission_denied", ... (run notes, logs).
const char* to_string(DeviceError::Kind kind);

}  // namespace vinav::live
