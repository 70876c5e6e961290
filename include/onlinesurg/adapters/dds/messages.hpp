#pragma once
/// Library-side values of the ROS 2 messages that onlinesurg::adapters_dds carries, and the checks
/// a received sample passes before it is delivered.
///
/// Each value mirrors one ROS 2 message (builtin_interfaces/Time, std_msgs/Header,
/// geometry_msgs/PoseStamped, TwistStamped, WrenchStamped, sensor_msgs/JointState, Image (8-bit,
/// and 32FC1 as FloatImage), PointCloud2, crtk_msgs/OperatingState) with library types:
/// Eigen::Isometry3d for a pose, Eigen::VectorXd for joint vectors, cv::Mat for an image.
/// Quantities keep the units of the topic (ROS 2: m, rad, s, N, N m); converting to the library's
/// units is the caller's business.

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

/// sensor_msgs/Image with encoding "32FC1": one float per pixel (CV_32FC1), e.g. a disparity (px)
/// or a depth (m, REP 118), NaN where there is no value. Its own value type so that the 8-bit
/// receivers (Image) keep refusing float images: a Subscriber<FloatImage> refuses every other
/// encoding and data of the other byte order than the host's (both kUnsupportedEncoding; sent with
/// the host's, is_bigendian saying which). Same DDS type as Image (sensor_msgs::msg::dds_::Image_).
struct FloatImage {
  Header header;
  cv::Mat image;  ///< CV_32FC1
};

/// sensor_msgs/PointField datatype (the message's constants INT8 = 1 ... FLOAT64 = 8).
enum class PointFieldType : std::uint8_t {
  kInt8 = 1,
  kUint8 = 2,
  kInt16 = 3,
  kUint16 = 4,
  kInt32 = 5,
  kUint32 = 6,
  kFloat32 = 7,
  kFloat64 = 8,
};
/// Bytes of one element of `type` (1, 2, 4 or 8).
[[nodiscard]] std::size_t size_of(PointFieldType type);

/// sensor_msgs/PointField: one named field of a point, `count` elements of `datatype` at byte
/// `offset` within the point.
struct PointField {
  std::string name;
  std::uint32_t offset = 0;
  PointFieldType datatype = PointFieldType::kFloat32;
  std::uint32_t count = 1;
  friend bool operator==(const PointField&, const PointField&) = default;
};

/// sensor_msgs/PointCloud2 as it travels: `height` rows of `width` points (height 1: unordered),
/// each `point_step` bytes laid out as `fields` say, rows `row_step` bytes apart in `data`.
/// `is_dense` true: no invalid (NaN) points. A received cloud has passed the layout checks
/// (data size = row_step · height, row_step ≥ width · point_step, every field inside point_step,
/// known datatypes); its bytes are as sent (is_bigendian says their order).
struct PointCloud2 {
  Header header;
  std::uint32_t height = 1;
  std::uint32_t width = 0;
  std::vector<PointField> fields;
  bool is_bigendian = false;
  std::uint32_t point_step = 0;
  std::uint32_t row_step = 0;
  std::vector<std::uint8_t> data;
  bool is_dense = false;
  friend bool operator==(const PointCloud2&, const PointCloud2&) = default;
};

/// A cloud of fields x, y, z (FLOAT32, offsets 0, 4, 8, point_step 12, the host's byte order) from
/// `points` (CV_32FC3, one point per pixel, NaN where invalid). `organized` true: height × width
/// as the image, invalid points kept as NaN, is_dense false (what stereo_image_proc publishes);
/// false: only the finite points, height 1, is_dense true. Throws InvalidArgument unless points is
/// CV_32FC3 and non-empty.
[[nodiscard]] PointCloud2 make_xyz_cloud(const Header& header, const cv::Mat& points,
                                         bool organized = true);
/// The x, y, z fields of `cloud` as CV_32FC3 (height × width), or nullopt unless it has FLOAT32
/// fields x, y, z of count 1, the host's byte order and a consistent layout.
[[nodiscard]] std::optional<cv::Mat> xyz_points(const PointCloud2& cloud);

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
  kMalformed = 0,      ///< Cyclone could not deserialize the bytes
  kTooLarge,           ///< serialized sample, string or sequence over the configured limit
  kNonFinite,          ///< NaN or infinity in a pose, twist, wrench or joint vector
  kNonUnitQuaternion,  ///< | |q| - 1 | over the tolerance
  kLengthMismatch,     ///< JointState position/velocity/effort neither empty nor as long as name
  /// image: step * height != data size, or step < width * channels, or zero size; point cloud:
  /// data size != row_step * height, row_step < width * point_step, a field outside point_step
  kImageSizeMismatch,
  /// image: encoding other than mono8, rgb8, bgr8 (FloatImage: other than little-endian 32FC1);
  /// point cloud: a field datatype outside 1..8
  kUnsupportedEncoding,
  kInvalidTime,  ///< nanosec over 999999999
};
inline constexpr std::size_t kRefusalCount = 8;
/// A stable snake_case name of `reason` ("non_unit_quaternion"), for logs and JSON.
[[nodiscard]] std::string_view to_string(Refusal reason);

/// Limits and tolerances a received sample is checked against.
struct ReceiveLimits {
  /// Serialized sample size over which it is refused before deserializing; default 64 MiB
  /// (a 4K RGB frame is 25 MB), range >= 64 bytes.
  std::size_t max_sample_bytes = std::size_t{64} << 20;
  /// Image and point cloud data size limit (bytes); default 32 MiB, range >= 1.
  std::size_t max_image_bytes = std::size_t{32} << 20;
  /// Most fields of a PointCloud2; default 64, range >= 1.
  std::size_t max_point_fields = 64;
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
