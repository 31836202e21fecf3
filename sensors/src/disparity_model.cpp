// DisparityModel's rule: the one check of the Kinect disparity coefficients.
#include "vinav/sensors/disparity_model.h"

#include "vinav/sensors/field_check.h"

namespace vinav {

bool DisparityModel::IsValid(std::string* error) const {
  return FieldCheck(error)
      .number("disparity_c0", c0, Bounds::positive(), "depth z = 1 / (c0 + c1 raw)")
      .number("disparity_c1", c1, Bounds::negative(), "depth grows with the raw value")
      .ok();
}

}  // namespace vinav
