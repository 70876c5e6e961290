#pragma once
/// The EndoWrist-like needle driver of Fig. 3.3, one geometry for every user: the hybrid tracker
/// (tracking::HybridKinematics, (3.1)-(3.5)), the RCM instrument of the servo simulations
/// (robot::make_rcm_instrument, (4.15)-(4.18)) and the robot description files.
///
/// Frames (mm, rad): M the instrument mount, origin on the shaft axis, z along the shaft towards
/// the patient; E the distal end of the shaft; W the yaw axis of the jaws.
/// Joints [roll, wrist pitch, mean jaw yaw]: roll about z_M, the shaft of length L to E, pitch
/// about x_E, a wrist link of length w along the pitched shaft direction to W, the jaws rotate
/// about y_W.
///
/// Thread safety: plain values and pure functions.

#include <string>

#include "onlinesurg/robot/serial_chain.hpp"

namespace onlinesurg::robot {

/// Geometry of an EndoWrist-like instrument. The defaults are the tracker's needle driver (Sec.
/// 3.2.2); a user whose experiment has other numbers sets them explicitly.
struct InstrumentGeometry {
  double shaft_length_mm = 300.0;  ///< default 300; mount M → distal end E along the shaft, > 0
  double shaft_radius_mm = 4.0;    ///< default 4 (8 mm instrument); > 0
  double wrist_length_mm = 5.0;    ///< default 5; pitch axis → jaw yaw axis, ≥ 0
  double jaw_length_mm = 11.0;     ///< default 11; yaw axis → jaw tip, > 0
  /// default 60; the shaft segment a vision model of the instrument uses: distance of the virtual
  /// point k3 of (3.5) from E, > 0
  double model_length_mm = 60.0;
  double min_depth_mm = 5.0;    ///< default 5; lower insertion limit through a trocar, > 0
  double max_depth_mm = 300.0;  ///< default 300; upper insertion limit, > min_depth_mm

  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// The three revolute links roll, pitch, mean jaw yaw of the needle driver in standard DH, base M;
/// DH frame 1 is E (x = pitch axis), frame 3 is W rotated by the yaw (x = jaw direction).
/// Throws InvalidArgument for an invalid geometry.
[[nodiscard]] SerialChain endowrist_chain(const InstrumentGeometry& geometry);

}  // namespace onlinesurg::robot
