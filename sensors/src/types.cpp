// Names of the PoseMeasurement statuses.
#include "vinav/sensors/types.h"


namespace vinav {

const char* to_string(PoseMeasurement::Status s) {
  switch (s) {
    case PoseMeasurement::Status::Ok: return "ok";
    case PoseMeasurement::Status::TooFewMatches: return "too_few_matches";
    case PoseMeasurement::Status::TooFewInliers: return "too_few_inliers";
    case PoseMeasurement::Status::Degenerate: return "degenerate";
    case PoseMeasurement::Status::NoDepth: return "no_depth";
    case PoseMeasurement::Status::ImageError: return "image_error";
  }
  return "unknown";
}

}  // namespace vinav
