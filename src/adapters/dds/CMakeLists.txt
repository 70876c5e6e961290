# onlinesurg::adapters_dds: a DDS transport on Eclipse Cyclone DDS that speaks ROS 2's wire format
# (types, topic name mangling and QoS of ROS 2), so an onlinesurg process talks to dVRK ROS 2 nodes
# without a ROS installation. The top CMakeLists.txt adds this folder when CycloneDDS is found
# (ONLINESURG_WITH_DDS). The IDL types are compiled by Cyclone's idlc (cyclonedds-tools) into C,
# which only src/adapters/dds/*.cpp sees: the public headers expose library value types only.
enable_language(C)

# Final extensibility (idlc's current default, said explicitly): ROS 2's types carry no XTypes
# headers, so XCDR1 with plain alignment is what goes on the wire. NO_TYPE_INFO: readers and writers
# match on the type name alone, as rmw_cyclonedds' endpoints (which send no type information) do.
idlc_generate(TARGET onlinesurg_adapters_dds_idl
  FILES idl/builtin_interfaces.idl idl/std_msgs.idl idl/geometry_msgs.idl idl/sensor_msgs.idl
        idl/crtk_msgs.idl
  INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/idl
  DEFAULT_EXTENSIBILITY final
  NO_TYPE_INFO)

# The generated C is idlc's, not ours: compiled on its own, without the project's C++ warning set.
get_target_property(onlinesurg_dds_idl_sources onlinesurg_adapters_dds_idl INTERFACE_SOURCES)
add_library(onlinesurg_adapters_dds_idl_objects OBJECT ${onlinesurg_dds_idl_sources})
target_link_libraries(onlinesurg_adapters_dds_idl_objects PRIVATE CycloneDDS::ddsc)
set_target_properties(onlinesurg_adapters_dds_idl_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_dependencies(onlinesurg_adapters_dds_idl_objects onlinesurg_adapters_dds_idl_generate)

onlinesurg_add_component(NAME adapters_dds
  SOURCES messages.cpp transport.cpp arm_proxy.cpp units.cpp device_server.cpp dds_arm.cpp haptic.cpp
          guidance.cpp laparoscope.cpp tracking.cpp stereo_node.cpp
          $<TARGET_OBJECTS:onlinesurg_adapters_dds_idl_objects>
  # adapters: DeviceServer serves and DdsArm implements adapters::ArmInterface (the top
  # CMakeLists.txt adds src/adapters before this folder).
  # control: the guidance node runs control::HapticGuide. sim, tracking: the robot server renders
  # the laparoscope (sim::LaparoscopeSequence), the tracking node runs tracking::InstrumentTracker,
  # the stereo node stereo::compute_disparity.
  DEPS adapters control sim tracking stereo camera core
  LIBS Eigen3::Eigen opencv_core
  PRIVATE_LIBS CycloneDDS::ddsc)
# The generated headers (crtk_msgs.h, ...) are private to src/adapters/dds and to the tests.
target_include_directories(onlinesurg_adapters_dds PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
add_dependencies(onlinesurg_adapters_dds onlinesurg_adapters_dds_idl_generate)
onlinesurg_export_dependency("CycloneDDS")
