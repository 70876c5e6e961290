#pragma once
/// Library-side values of the ROS 2 messages that onlinesurg::adapters_dds carries, and the checks
/// a received sample passes before it is delivered.
///
/// Each value mirrors one ROS 2 message (builtin_interfaces/Time, std_msgs/Header,
/// geometry_msgs/PoseStamped, TwistStamped, WrenchStamped, sensor_msgs/JointState, Image,
/// crtk_msgs/OperatingState) with library types: Eigen::Isometry3d for a pose, Eigen::VectorXd for
/// joint vectors, cv::Mat for an image. Quantities keep the units of the topic (ROS 2: m, rad, s,
/// N, N m); converting to the library's units is the caller's business.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

namespace onlinesurg::adapters_dds {

/// builtin_interfaces/Time: seconds and nanoseconds (0..999999999) since the epoch of the sender's
/// clock (ROS time: the system clock, or the simulated clock).
struct Time {
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
  /// Seconds as a double (nanosecond resolution lost beyond about 2^52 ns).
  [[nodiscard]] double seconds() const { return sec + 1e-9 * nanosec; }
  /// Time of `t_s` seconds (rounded to the nanosecond); t_s must be finite and in int32 range.
  [[nodiscard]] static Time from_seconds(double t_s);
  friend bool operator==(const Time&, const Time&) = default;
};

/// std_msgs/Header: stamp and the frame the data is expressed in.
struct Header {
  Time stamp;
  std::string frame_id;
  friend bool operator==(const Header&, const Header&) = default;
};

/// geometry_msgs/PoseStamped: the pose of a child frame (e.g. the tool tip) expressed in
/// `header.frame_id` (ROS convention, T_parent_child; translation in m).
struct PoseStamped {
  Header header;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};

/// geometry_msgs/TwistStamped: (linear m/s, angular rad/s) stacked as a 6-vector.
struct TwistStamped {
  Header header;
  Eigen::Matrix<double, 6, 1> twist = Eigen::Matrix<double, 6, 1>::Zero();
};

/// geometry_msgs/WrenchStamped: (force N, torque N m) stacked as a 6-vector.
struct WrenchStamped {
  Header header;
  Eigen::Matrix<double, 6, 1> wrench = Eigen::Matrix<double, 6, 1>::Zero();
};

/// sensor_msgs/JointState: names and, each either empty or as long as `name`, positions (rad or
/// m), velocities and efforts (ROS 2's rule for this message).
struct JointState {
  Header header;
  std::vector<std::string> name;
  Eigen::VectorXd position;
  Eigen::VectorXd velocity;
  Eigen::VectorXd effort;
};

/// The ROS pixel encodings this transport maps to cv::Mat (8-bit only).
enum class PixelEncoding { kMono8, kRgb8, kBgr8 };
/// "mono8", "rgb8", "bgr8" (ROS 2's sensor_msgs/image_encodings names).
[[nodiscard]] std::string_view to_string(PixelEncoding encoding);
/// The encoding named `name`, or nullopt for any other ROS encoding (not supported here).
[[nodiscard]] std::optional<PixelEncoding> parse_encoding(std::string_view name);

/// sensor_msgs/Image with an 8-bit cv::Mat: CV_8UC1 for mono8, CV_8UC3 for rgb8 and bgr8 (channel
/// order as the encoding says; no colour conversion is done).
struct Image {
  Header header;
  cv::Mat image;
  PixelEncoding encoding = PixelEncoding::kBgr8;
};

/// crtk_msgs/OperatingState: the CRTK meta-state ("DISABLED", "ENABLED", "PAUSED", "FAULT") and
/// the homed and busy flags.
struct OperatingState {
  Header header;
  std::string state;
  bool is_homed = false;
  bool is_busy = false;
  friend bool operator==(const OperatingState&, const OperatingState&) = default;
};

/// Why a received sample was refused (counted per reason, never delivered).
enum class Refusal {
  kMalformed = 0,        ///< Cyclone could not deserialize the bytes
  kTooLarge,             ///< serialized sample, string or sequence over the configured limit
  kNonFinite,            ///< NaN or infinity in a pose, twist, wrench or joint vector
  kNonUnitQuaternion,    ///< | |q| - 1 | over the tolerance
  kLengthMismatch,       ///< JointState position/velocity/effort neither empty nor as long as name
  kImageSizeMismatch,    ///< step * height != data size, or step < width * channels, or zero size
  kUnsupportedEncoding,  ///< encoding other than mono8, rgb8, bgr8
  kInvalidTime,          ///< nanosec over 999999999
};
inline constexpr std::size_t kRefusalCount = 8;
/// A stable snake_case name of `reason` ("non_unit_quaternion"), for logs and JSON.
[[nodiscard]] std::string_view to_string(Refusal reason);

/// Limits and tolerances a received sample is checked against.
struct ReceiveLimits {
  /// Serialized sample size over which it is refused before deserializing; default 64 MiB
  /// (a 4K RGB frame is 25 MB), range >= 64 bytes.
  std::size_t max_sample_bytes = std::size_t{64} << 20;
  /// Image data size limit (bytes); default 32 MiB, range >= 1.
  std::size_t max_image_bytes = std::size_t{32} << 20;
  /// Longest string (frame_id, names, state); default 4096 bytes, range >= 1.
  std::size_t max_string_bytes = 4096;
  /// Most joints in a JointState; default 256, range >= 1.
  std::size_t max_joints = 256;
  /// Accepted | |q| - 1 | of a received quaternion (it is then normalised); default 1e-3 (float
  /// rounding of senders that compute in single precision passes), range [0, 0.5).
  double quaternion_norm_tolerance = 1e-3;
  [[nodiscard]] bool is_valid(std::string* why) const;
};

}  // namespace onlinesurg::adapters_dds
