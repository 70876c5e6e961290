// Links onlinesurg::adapters_dds from an install tree: ROS 2's topic name mangling and type names.
#include <cstdio>
#include <onlinesurg/adapters/dds/transport.hpp>

int main() {
  namespace dds = onlinesurg::adapters_dds;
  const std::string topic = dds::dds_topic_name("/PSM1/measured_cp");
  const std::string_view type = dds::dds_type_name<dds::PoseStamped>();
  std::printf("onlinesurg adapters_dds: %s as %s\n", topic.c_str(), std::string(type).c_str());
  return topic == "rt/PSM1/measured_cp" && type == "geometry_msgs::msg::dds_::PoseStamped_" ? 0 : 1;
}
