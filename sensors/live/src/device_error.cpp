// Names of DeviceError kinds, as written to run notes.
#include "vinav/sensors/live/device_error.h"

namespace vinav::live {

const char* to_string(DeviceError::Kind kind) {
  switch (kind) {
    case DeviceError::Kind::NotFound: return "not_found";
    case DeviceError::Kind::PermissionDenied: return "permission_denied";
    case DeviceError::Kind::Busy: return "busy";
    case DeviceError::Kind::NotADevice: return "not_a_device";
    case DeviceError::Kind::Unplugged: return "unplugged";
    case DeviceError::Kind::Io: return "io_error";
    case DeviceError::Kind::BadSettings: return "bad_settings";
  }
  return "unknown";
}

}  // namespace vinav::live
