#include "onlinesurg/adapters/dds/messages.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

#include "onlinesurg/core/enum_names.hpp"
#include "onlinesurg/core/error.hpp"
#include "wire.hpp"

namespace onlinesurg::adapters_dds {

Time Time::from_seconds(double t_s) {
  check_finite(t_s, "Time::from_seconds t_s");
  const double whole = std::floor(t_s);
  check_argument(whole >= std::numeric_limits<std::int32_t>::min() &&
                     whole <= std::numeric_limits<std::int32_t>::max(),
                 "Time::from_seconds t_s out of int32 seconds: ", t_s);
  auto sec = static_cast<std::int64_t>(whole);
  auto ns = static_cast<std::int64_t>(std::llround((t_s - whole) * 1e9));
  if (ns >= 1'000'000'000) {  // rounding up to the next second
    ns -= 1'000'000'000;
    ++sec;
  }
  check_argument(sec <= std::numeric_limits<std::int32_t>::max(),
                 "Time::from_seconds t_s out of int32 seconds: ", t_s);
  return Time{static_cast<std::int32_t>(sec), static_cast<std::uint32_t>(ns)};
}

std::string_view to_string(PixelEncoding encoding) {
  return enum_name(encoding, {"mono8", "rgb8", "bgr8"});
}

std::optional<PixelEncoding> parse_encoding(std::string_view name) {
  for (auto e : {PixelEncoding::kMono8, PixelEncoding::kRgb8, PixelEncoding::kBgr8})
    if (to_string(e) == name) return e;
  return std::nullopt;
}

std::string_view to_string(Refusal reason) {
  static constexpr std::array<std::string_view, kRefusalCount> kNames = {
      "malformed",       "too_large",           "non_finite",           "non_unit_quaternion",
      "length_mismatch", "image_size_mismatch", "unsupported_encoding", "invalid_time"};
  return kNames.at(static_cast<std::size_t>(reason));
}

bool ReceiveLimits::is_valid(std::string* why) const {
  auto fail = [why](const std::string& message) {
    if (why != nullptr) *why = message;
    return false;
  };
  if (max_sample_bytes < 64) return fail("max_sample_bytes must be >= 64");
  if (max_image_bytes < 1) return fail("max_image_bytes must be >= 1");
  if (max_string_bytes < 1) return fail("max_string_bytes must be >= 1");
  if (max_joints < 1) return fail("max_joints must be >= 1");
  if (max_point_fields < 1) return fail("max_point_fields must be >= 1");
  if (!(quaternion_norm_tolerance >= 0.0 && quaternion_norm_tolerance < 0.5))
    return fail("quaternion_norm_tolerance must be in [0, 0.5)");
  return true;
}

std::size_t size_of(PointFieldType type) {
  switch (type) {
    case PointFieldType::kInt8:
    case PointFieldType::kUint8:
      return 1;
    case PointFieldType::kInt16:
    case PointFieldType::kUint16:
      return 2;
    case PointFieldType::kInt32:
    case PointFieldType::kUint32:
    case PointFieldType::kFloat32:
      return 4;
    case PointFieldType::kFloat64:
      return 8;
  }
  throw InvalidArgument("PointFieldType out of range: " + std::to_string(static_cast<int>(type)));
}

namespace {
constexpr std::uint32_t kXyzStep = 3 * sizeof(float);
constexpr bool kHostBigEndian = std::endian::native == std::endian::big;
}  // namespace

PointCloud2 make_xyz_cloud(const Header& header, const cv::Mat& points, bool organized) {
  check_argument(!points.empty() && points.type() == CV_32FC3,
                 "make_xyz_cloud: points must be a non-empty CV_32FC3, got type ", points.type());
  PointCloud2 cloud;
  cloud.header = header;
  cloud.fields = {{"x", 0, PointFieldType::kFloat32, 1},
                  {"y", 4, PointFieldType::kFloat32, 1},
                  {"z", 8, PointFieldType::kFloat32, 1}};
  cloud.point_step = kXyzStep;
  cloud.is_bigendian = kHostBigEndian;  // the floats' bytes as the host holds them
  cloud.data.reserve(points.total() * kXyzStep);
  std::size_t kept = 0;
  for (int r = 0; r < points.rows; ++r) {
    const auto* row = points.ptr<cv::Vec3f>(r);
    for (int c = 0; c < points.cols; ++c) {
      const cv::Vec3f& p = row[c];
      if (!organized && !(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2])))
        continue;
      const auto* bytes = reinterpret_cast<const std::uint8_t*>(&p);
      cloud.data.insert(cloud.data.end(), bytes, bytes + kXyzStep);
      ++kept;
    }
  }
  cloud.height = organized ? static_cast<std::uint32_t>(points.rows) : 1u;
  cloud.width =
      organized ? static_cast<std::uint32_t>(points.cols) : static_cast<std::uint32_t>(kept);
  cloud.row_step = cloud.width * kXyzStep;
  cloud.is_dense = !organized;
  return cloud;
}

std::optional<cv::Mat> xyz_points(const PointCloud2& cloud) {
  constexpr auto kIntMax = static_cast<std::uint32_t>(std::numeric_limits<int>::max());
  if (cloud.is_bigendian != kHostBigEndian || cloud.width > kIntMax || cloud.height > kIntMax)
    return std::nullopt;
  std::array<std::uint32_t, 3> offset{};
  for (std::size_t k = 0; k < 3; ++k) {
    const char* name = k == 0 ? "x" : k == 1 ? "y" : "z";
    const auto it = std::find_if(cloud.fields.begin(), cloud.fields.end(),
                                 [&](const PointField& f) { return f.name == name; });
    if (it == cloud.fields.end() || it->datatype != PointFieldType::kFloat32 || it->count != 1 ||
        std::uint64_t{it->offset} + sizeof(float) > cloud.point_step)
      return std::nullopt;
    offset[k] = it->offset;
  }
  if (std::uint64_t{cloud.row_step} * cloud.height != cloud.data.size() ||
      std::uint64_t{cloud.width} * cloud.point_step > cloud.row_step)
    return std::nullopt;
  cv::Mat out(static_cast<int>(cloud.height), static_cast<int>(cloud.width), CV_32FC3);
  for (std::uint32_t r = 0; r < cloud.height; ++r)
    for (std::uint32_t c = 0; c < cloud.width; ++c) {
      const std::uint8_t* point =
          cloud.data.data() + std::size_t{r} * cloud.row_step + std::size_t{c} * cloud.point_step;
      cv::Vec3f& p = out.at<cv::Vec3f>(static_cast<int>(r), static_cast<int>(c));
      for (std::size_t k = 0; k < 3; ++k)
        std::memcpy(&p[static_cast<int>(k)], point + offset[k], 4);
    }
  return out;
}

namespace detail {
namespace {

bool all_finite(std::initializer_list<double> values) {
  for (double v : values)
    if (!std::isfinite(v)) return false;
  return true;
}

/// strnlen bounded by the limit: a string at or over the limit is refused.
bool string_within(const char* s, const ReceiveLimits& limits) {
  return s == nullptr || ::strnlen(s, limits.max_string_bytes + 1) <= limits.max_string_bytes;
}

void vector3_to_wire(const Eigen::Vector3d& v, geometry_msgs_msg_dds__Vector3_& out) {
  out.x = v.x();
  out.y = v.y();
  out.z = v.z();
}

std::optional<Refusal> sixvector_from_wire(const geometry_msgs_msg_dds__Vector3_& a,
                                           const geometry_msgs_msg_dds__Vector3_& b,
                                           Eigen::Matrix<double, 6, 1>& out) {
  if (!all_finite({a.x, a.y, a.z, b.x, b.y, b.z})) return Refusal::kNonFinite;
  out << a.x, a.y, a.z, b.x, b.y, b.z;
  return std::nullopt;
}

/// A view of `v` as a DDS sequence (no copy; _release false so Cyclone never frees it).
dds_sequence_double sequence_view(const Eigen::VectorXd& v) {
  check_argument(v.size() <= std::numeric_limits<std::uint32_t>::max(),
                 "JointState vector longer than 2^32: ", v.size());
  const auto n = static_cast<std::uint32_t>(v.size());
  return dds_sequence_double{n, n, const_cast<double*>(v.data()), false};
}

std::optional<Refusal> joint_vector_from_wire(const dds_sequence_double& in, std::uint32_t names,
                                              Eigen::VectorXd& out) {
  if (in._length != 0 && in._length != names) return Refusal::kLengthMismatch;
  out = Eigen::Map<const Eigen::VectorXd>(in._buffer, in._length);
  if (!out.allFinite()) return Refusal::kNonFinite;
  return std::nullopt;
}

}  // namespace

constexpr const char* kFloatEncoding = "32FC1";

void header_to_wire(const Header& header, std_msgs_msg_dds__Header_& out) {
  out.stamp.sec = header.stamp.sec;
  out.stamp.nanosec = header.stamp.nanosec;
  out.frame_id = const_cast<char*>(header.frame_id.c_str());
}

std::optional<Refusal> header_from_wire(const std_msgs_msg_dds__Header_& in,
                                        const ReceiveLimits& limits, Header& out) {
  if (in.stamp.nanosec > 999'999'999u) return Refusal::kInvalidTime;
  if (!string_within(in.frame_id, limits)) return Refusal::kTooLarge;
  out.stamp = Time{in.stamp.sec, in.stamp.nanosec};
  out.frame_id = in.frame_id != nullptr ? in.frame_id : "";
  return std::nullopt;
}

void Wire<PoseStamped>::to_wire(const PoseStamped& message, Out& out) {
  header_to_wire(message.header, out.c.header);
  const Eigen::Vector3d t = message.pose.translation();
  const Eigen::Quaterniond q(message.pose.rotation());
  out.c.pose.position = {t.x(), t.y(), t.z()};
  out.c.pose.orientation = {q.x(), q.y(), q.z(), q.w()};
}

std::optional<Refusal> Wire<PoseStamped>::from_wire(const C& in, const ReceiveLimits& limits,
                                                    PoseStamped& out) {
  if (auto refusal = header_from_wire(in.header, limits, out.header)) return refusal;
  const auto& p = in.pose.position;
  const auto& o = in.pose.orientation;
  if (!all_finite({p.x, p.y, p.z, o.x, o.y, o.z, o.w})) return Refusal::kNonFinite;
  Eigen::Quaterniond q(o.w, o.x, o.y, o.z);
  if (std::abs(q.norm() - 1.0) > limits.quaternion_norm_tolerance)
    return Refusal::kNonUnitQuaternion;
  q.normalize();
  out.pose.setIdentity();
  out.pose.linear() = q.toRotationMatrix();
  out.pose.translation() = Eigen::Vector3d(p.x, p.y, p.z);
  return std::nullopt;
}

void Wire<TwistStamped>::to_wire(const TwistStamped& message, Out& out) {
  header_to_wire(message.header, out.c.header);
  vector3_to_wire(message.twist.head<3>(), out.c.twist.linear);
  vector3_to_wire(message.twist.tail<3>(), out.c.twist.angular);
}

std::optional<Refusal> Wire<TwistStamped>::from_wire(const C& in, const ReceiveLimits& limits,
                                                     TwistStamped& out) {
  if (auto refusal = header_from_wire(in.header, limits, out.header)) return refusal;
  return sixvector_from_wire(in.twist.linear, in.twist.angular, out.twist);
}

void Wire<WrenchStamped>::to_wire(const WrenchStamped& message, Out& out) {
  header_to_wire(message.header, out.c.header);
  vector3_to_wire(message.wrench.head<3>(), out.c.wrench.force);
  vector3_to_wire(message.wrench.tail<3>(), out.c.wrench.torque);
}

std::optional<Refusal> Wire<WrenchStamped>::from_wire(const C& in, const ReceiveLimits& limits,
                                                      WrenchStamped& out) {
  if (auto refusal = header_from_wire(in.header, limits, out.header)) return refusal;
  return sixvector_from_wire(in.wrench.force, in.wrench.torque, out.wrench);
}

void Wire<JointState>::to_wire(const JointState& message, Out& out) {
  header_to_wire(message.header, out.c.header);
  check_argument(message.name.size() <= std::numeric_limits<std::uint32_t>::max(),
                 "JointState name longer than 2^32: ", message.name.size());
  out.names.clear();
  for (const auto& n : message.name) out.names.push_back(const_cast<char*>(n.c_str()));
  const auto n = static_cast<std::uint32_t>(out.names.size());
  out.c.name = dds_sequence_string{n, n, out.names.data(), false};
  out.c.position = sequence_view(message.position);
  out.c.velocity = sequence_view(message.velocity);
  out.c.effort = sequence_view(message.effort);
}

std::optional<Refusal> Wire<JointState>::from_wire(const C& in, const ReceiveLimits& limits,
                                                   JointState& out) {
  if (auto refusal = header_from_wire(in.header, limits, out.header)) return refusal;
  const std::uint32_t n = in.name._length;
  if (n > limits.max_joints) return Refusal::kTooLarge;
  for (std::uint32_t i = 0; i < n; ++i)
    if (!string_within(in.name._buffer[i], limits)) return Refusal::kTooLarge;
  if (auto r = joint_vector_from_wire(in.position, n, out.position)) return r;
  if (auto r = joint_vector_from_wire(in.velocity, n, out.velocity)) return r;
  if (auto r = joint_vector_from_wire(in.effort, n, out.effort)) return r;
  out.name.assign(in.name._buffer, in.name._buffer + n);
  return std::nullopt;
}

void Wire<Image>::to_wire(const Image& message, Out& out) {
  const cv::Mat& m = message.image;
  const int channels = message.encoding == PixelEncoding::kMono8 ? 1 : 3;
  check_argument(m.depth() == CV_8U && m.channels() == channels, "Image: encoding ",
                 to_string(message.encoding), " needs CV_8UC", channels, ", got type ", m.type());
  header_to_wire(message.header, out.c.header);
  out.continuous = m.isContinuous() ? m : m.clone();
  const auto bytes = static_cast<std::uint32_t>(out.continuous.total() * out.continuous.elemSize());
  out.c.height = static_cast<std::uint32_t>(m.rows);
  out.c.width = static_cast<std::uint32_t>(m.cols);
  out.c.encoding = const_cast<char*>(to_string(message.encoding).data());
  out.c.is_bigendian = 0;
  out.c.step = static_cast<std::uint32_t>(m.cols * channels);
  out.c.data = dds_sequence_octet{bytes, bytes, out.continuous.data, false};
}

std::optional<Refusal> Wire<Image>::from_wire(const C& in, const ReceiveLimits& limits,
                                              Image& out) {
  if (auto refusal = header_from_wire(in.header, limits, out.header)) return refusal;
  if (!string_within(in.encoding, limits)) return Refusal::kTooLarge;
  const auto encoding = parse_encoding(in.encoding != nullptr ? in.encoding : "");
  if (!encoding) return Refusal::kUnsupportedEncoding;
  if (in.data._length > limits.max_image_bytes) return Refusal::kTooLarge;
  const std::uint64_t channels = *encoding == PixelEncoding::kMono8 ? 1 : 3;
  const std::uint64_t row_bytes = std::uint64_t{in.width} * channels;
  if (in.width == 0 || in.height == 0 || in.step < row_bytes ||
      std::uint64_t{in.step} * in.height != in.data._length ||
      in.width > static_cast<std::uint32_t>(std::numeric_limits<int>::max()) ||
      in.height > static_cast<std::uint32_t>(std::numeric_limits<int>::max()))
    return Refusal::kImageSizeMismatch;
  const cv::Mat view(static_cast<int>(in.height), static_cast<int>(in.width),
                     CV_8UC(static_cast<int>(channels)), in.data._buffer, in.step);
  out.image = view.clone();  // the sample's buffer is Cyclone's; the value owns its pixels
  out.encoding = *encoding;
  return std::nullopt;
}

void Wire<FloatImage>::to_wire(const FloatImage& message, Out& out) {
  const cv::Mat& m = message.image;
  check_argument(m.type() == CV_32FC1, "FloatImage: needs CV_32FC1, got type ", m.type());
  header_to_wire(message.header, out.c.header);
  out.continuous = m.isContinuous() ? m : m.clone();
  const auto bytes = static_cast<std::uint32_t>(out.continuous.total() * out.continuous.elemSize());
  out.c.height = static_cast<std::uint32_t>(m.rows);
  out.c.width = static_cast<std::uint32_t>(m.cols);
  out.c.encoding = const_cast<char*>(kFloatEncoding);
  out.c.is_bigendian = std::endian::native == std::endian::big ? 1 : 0;  // the host's floats
  out.c.step = static_cast<std::uint32_t>(m.cols * sizeof(float));
  out.c.data = dds_sequence_octet{bytes, bytes, out.continuous.data, false};
}

std::optional<Refusal> Wire<FloatImage>::from_wire(const C& in, const ReceiveLimits& limits,
                                                   FloatImage& out) {
  if (auto refusal = header_from_wire(in.header, limits, out.header)) return refusal;
  if (!string_within(in.encoding, limits)) return Refusal::kTooLarge;
  if (in.encoding == nullptr || std::strcmp(in.encoding, kFloatEncoding) != 0 ||
      (in.is_bigendian != 0) != (std::endian::native == std::endian::big))
    return Refusal::kUnsupportedEncoding;
  if (in.data._length > limits.max_image_bytes) return Refusal::kTooLarge;
  const std::uint64_t row_bytes = std::uint64_t{in.width} * sizeof(float);
  if (in.width == 0 || in.height == 0 || in.step < row_bytes || in.step % sizeof(float) != 0 ||
      std::uint64_t{in.step} * in.height != in.data._length ||
      in.width > static_cast<std::uint32_t>(std::numeric_limits<int>::max()) ||
      in.height > static_cast<std::uint32_t>(std::numeric_limits<int>::max()))
    return Refusal::kImageSizeMismatch;
  const cv::Mat view(static_cast<int>(in.height), static_cast<int>(in.width), CV_32FC1,
                     in.data._buffer, in.step);
  out.image = view.clone();
  return std::nullopt;
}

void Wire<PointCloud2>::to_wire(const PointCloud2& message, Out& out) {
  check_argument(message.fields.size() <= std::numeric_limits<std::uint32_t>::max() &&
                     message.data.size() <= std::numeric_limits<std::uint32_t>::max(),
                 "PointCloud2: fields or data longer than 2^32");
  header_to_wire(message.header, out.c.header);
  out.fields.clear();
  for (const PointField& f : message.fields)
    out.fields.push_back({const_cast<char*>(f.name.c_str()), f.offset,
                          static_cast<std::uint8_t>(f.datatype), f.count});
  const auto n = static_cast<std::uint32_t>(out.fields.size());
  out.c.height = message.height;
  out.c.width = message.width;
  out.c.fields = {n, n, out.fields.data(), false};
  out.c.is_bigendian = message.is_bigendian;
  out.c.point_step = message.point_step;
  out.c.row_step = message.row_step;
  const auto bytes = static_cast<std::uint32_t>(message.data.size());
  out.c.data = {bytes, bytes, const_cast<std::uint8_t*>(message.data.data()), false};
  out.c.is_dense = message.is_dense;
}

namespace {

/// The fields of a received cloud, or the refusal (names, datatypes, each inside point_step).
std::optional<Refusal> fields_from_wire(const sensor_msgs_msg_dds__PointCloud2_& in,
                                        const ReceiveLimits& limits, std::vector<PointField>& out) {
  if (in.fields._length > limits.max_point_fields) return Refusal::kTooLarge;
  out.resize(in.fields._length);
  for (std::uint32_t i = 0; i < in.fields._length; ++i) {
    const sensor_msgs_msg_dds__PointField_& f = in.fields._buffer[i];
    if (!string_within(f.name, limits)) return Refusal::kTooLarge;
    if (f.datatype < 1 || f.datatype > 8) return Refusal::kUnsupportedEncoding;
    const auto type = static_cast<PointFieldType>(f.datatype);
    if (std::uint64_t{f.offset} + std::uint64_t{f.count} * size_of(type) > in.point_step)
      return Refusal::kImageSizeMismatch;
    out[i] = {f.name != nullptr ? f.name : "", f.offset, type, f.count};
  }
  return std::nullopt;
}

}  // namespace

std::optional<Refusal> Wire<PointCloud2>::from_wire(const C& in, const ReceiveLimits& limits,
                                                    PointCloud2& out) {
  if (auto refusal = header_from_wire(in.header, limits, out.header)) return refusal;
  if (in.data._length > limits.max_image_bytes) return Refusal::kTooLarge;
  if (std::uint64_t{in.row_step} * in.height != in.data._length ||
      std::uint64_t{in.width} * in.point_step > in.row_step)
    return Refusal::kImageSizeMismatch;
  if (auto refusal = fields_from_wire(in, limits, out.fields)) return refusal;
  out.height = in.height;
  out.width = in.width;
  out.is_bigendian = in.is_bigendian;
  out.point_step = in.point_step;
  out.row_step = in.row_step;
  out.data.assign(in.data._buffer, in.data._buffer + in.data._length);
  out.is_dense = in.is_dense;
  return std::nullopt;
}

void Wire<OperatingState>::to_wire(const OperatingState& message, Out& out) {
  header_to_wire(message.header, out.c.header);
  out.c.state = const_cast<char*>(message.state.c_str());
  out.c.is_homed = message.is_homed;
  out.c.is_busy = message.is_busy;
}

std::optional<Refusal> Wire<OperatingState>::from_wire(const C& in, const ReceiveLimits& limits,
                                                       OperatingState& out) {
  if (auto refusal = header_from_wire(in.header, limits, out.header)) return refusal;
  if (!string_within(in.state, limits)) return Refusal::kTooLarge;
  out.state = in.state != nullptr ? in.state : "";
  out.is_homed = in.is_homed;
  out.is_busy = in.is_busy;
  return std::nullopt;
}

}  // namespace detail
}  // namespace onlinesurg::adapters_dds
