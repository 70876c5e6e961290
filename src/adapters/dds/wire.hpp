#pragma once
/// Private: the idlc-generated C types of each message and the conversions between them and the
/// library values (checks on the receiving side). Only src/adapters/dds/*.cpp include this.

#include <optional>
#include <string>
#include <vector>

#include "crtk_msgs.h"
#include "geometry_msgs.h"
#include "onlinesurg/adapters/dds/messages.hpp"
#include "sensor_msgs.h"

namespace onlinesurg::adapters_dds::detail {

/// Wire<Message>: `C` the generated type, `descriptor` its topic descriptor, `type_name` the DDS
/// type name, `Out` a C sample that views a value's storage (valid while the value lives and is not
/// modified), `to_wire` fills it, `from_wire` checks a received sample and converts it.
template <typename Message>
struct Wire;

/// A C view of the header (frame_id points into the value's string).
void header_to_wire(const Header& header, std_msgs_msg_dds__Header_& out);
/// The header of a received sample, or the refusal.
std::optional<Refusal> header_from_wire(const std_msgs_msg_dds__Header_& in,
                                        const ReceiveLimits& limits, Header& out);

template <>
struct Wire<PoseStamped> {
  using C = geometry_msgs_msg_dds__PoseStamped_;
  static constexpr const dds_topic_descriptor_t* descriptor =
      &geometry_msgs_msg_dds__PoseStamped__desc;
  static constexpr const char* type_name = "geometry_msgs::msg::dds_::PoseStamped_";
  struct Out {
    C c{};
  };
  static void to_wire(const PoseStamped& message, Out& out);
  static std::optional<Refusal> from_wire(const C& in, const ReceiveLimits& limits,
                                          PoseStamped& out);
};

template <>
struct Wire<TwistStamped> {
  using C = geometry_msgs_msg_dds__TwistStamped_;
  static constexpr const dds_topic_descriptor_t* descriptor =
      &geometry_msgs_msg_dds__TwistStamped__desc;
  static constexpr const char* type_name = "geometry_msgs::msg::dds_::TwistStamped_";
  struct Out {
    C c{};
  };
  static void to_wire(const TwistStamped& message, Out& out);
  static std::optional<Refusal> from_wire(const C& in, const ReceiveLimits& limits,
                                          TwistStamped& out);
};

template <>
struct Wire<WrenchStamped> {
  using C = geometry_msgs_msg_dds__WrenchStamped_;
  static constexpr const dds_topic_descriptor_t* descriptor =
      &geometry_msgs_msg_dds__WrenchStamped__desc;
  static constexpr const char* type_name = "geometry_msgs::msg::dds_::WrenchStamped_";
  struct Out {
    C c{};
  };
  static void to_wire(const WrenchStamped& message, Out& out);
  static std::optional<Refusal> from_wire(const C& in, const ReceiveLimits& limits,
                                          WrenchStamped& out);
};

template <>
struct Wire<JointState> {
  using C = sensor_msgs_msg_dds__JointState_;
  static constexpr const dds_topic_descriptor_t* descriptor =
      &sensor_msgs_msg_dds__JointState__desc;
  static constexpr const char* type_name = "sensor_msgs::msg::dds_::JointState_";
  struct Out {
    C c{};
    std::vector<char*> names;  ///< views of the value's name strings
  };
  static void to_wire(const JointState& message, Out& out);
  static std::optional<Refusal> from_wire(const C& in, const ReceiveLimits& limits,
                                          JointState& out);
};

template <>
struct Wire<Image> {
  using C = sensor_msgs_msg_dds__Image_;
  static constexpr const dds_topic_descriptor_t* descriptor = &sensor_msgs_msg_dds__Image__desc;
  static constexpr const char* type_name = "sensor_msgs::msg::dds_::Image_";
  struct Out {
    C c{};
    cv::Mat continuous;  ///< the image itself, or a continuous copy of a strided view
  };
  static void to_wire(const Image& message, Out& out);
  static std::optional<Refusal> from_wire(const C& in, const ReceiveLimits& limits, Image& out);
};

template <>
struct Wire<FloatImage> {
  using C = sensor_msgs_msg_dds__Image_;
  static constexpr const dds_topic_descriptor_t* descriptor = &sensor_msgs_msg_dds__Image__desc;
  static constexpr const char* type_name = "sensor_msgs::msg::dds_::Image_";
  struct Out {
    C c{};
    cv::Mat continuous;
  };
  static void to_wire(const FloatImage& message, Out& out);
  static std::optional<Refusal> from_wire(const C& in, const ReceiveLimits& limits,
                                          FloatImage& out);
};

template <>
struct Wire<PointCloud2> {
  using C = sensor_msgs_msg_dds__PointCloud2_;
  static constexpr const dds_topic_descriptor_t* descriptor =
      &sensor_msgs_msg_dds__PointCloud2__desc;
  static constexpr const char* type_name = "sensor_msgs::msg::dds_::PointCloud2_";
  struct Out {
    C c{};
    std::vector<sensor_msgs_msg_dds__PointField_> fields;  ///< views of the value's field names
  };
  static void to_wire(const PointCloud2& message, Out& out);
  static std::optional<Refusal> from_wire(const C& in, const ReceiveLimits& limits,
                                          PointCloud2& out);
};

template <>
struct Wire<OperatingState> {
  using C = crtk_msgs_msg_dds__OperatingState_;
  static constexpr const dds_topic_descriptor_t* descriptor =
      &crtk_msgs_msg_dds__OperatingState__desc;
  static constexpr const char* type_name = "crtk_msgs::msg::dds_::OperatingState_";
  struct Out {
    C c{};
  };
  static void to_wire(const OperatingState& message, Out& out);
  static std::optional<Refusal> from_wire(const C& in, const ReceiveLimits& limits,
                                          OperatingState& out);
};

}  // namespace onlinesurg::adapters_dds::detail
