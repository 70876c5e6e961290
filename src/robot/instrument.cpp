#include "onlinesurg/robot/instrument.hpp"

#include <cmath>
#include <numbers>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::robot {

bool InstrumentGeometry::is_valid(std::string* why) const {
  if (!(shaft_length_mm > 0.0 && std::isfinite(shaft_length_mm)))
    return invalid(why, "shaft_length_mm must be > 0");
  if (!(shaft_radius_mm > 0.0 && std::isfinite(shaft_radius_mm)))
    return invalid(why, "shaft_radius_mm must be > 0");
  if (!(wrist_length_mm >= 0.0 && std::isfinite(wrist_length_mm)))
    return invalid(why, "wrist_length_mm must be >= 0");
  if (!(jaw_length_mm > 0.0 && std::isfinite(jaw_length_mm)))
    return invalid(why, "jaw_length_mm must be > 0");
  if (!(model_length_mm > 0.0 && std::isfinite(model_length_mm)))
    return invalid(why, "model_length_mm must be > 0");
  if (!(min_depth_mm > 0.0)) return invalid(why, "min_depth_mm must be > 0");
  if (!(max_depth_mm > min_depth_mm && std::isfinite(max_depth_mm)))
    return invalid(why, "max_depth_mm must be > min_depth_mm");
  return true;
}

SerialChain endowrist_chain(const InstrumentGeometry& g) {
  check_options(g, "InstrumentGeometry");
  constexpr double kHalfPi = std::numbers::pi / 2.0;
  // Roll about z_M with the shaft length as d; the θ/α offsets put z_1 on the pitch axis x_E,
  // x_2 along the pitched wrist link and z_2 on the yaw axis y_W (see the header).
  const DhJoint joints[] = {
      {.type = JointType::kRevolute, .alpha = -kHalfPi, .d = g.shaft_length_mm, .theta = -kHalfPi},
      {.type = JointType::kRevolute, .a = g.wrist_length_mm, .alpha = kHalfPi, .theta = -kHalfPi},
      {.type = JointType::kRevolute},
  };
  return SerialChain(std::span<const DhJoint>(joints, 3));
}

}  // namespace onlinesurg::robot
