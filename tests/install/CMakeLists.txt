# A downstream project: proves that an installed onlinesurg works through find_package, with every
# component's third-party dependencies found by the exported config.
cmake_minimum_required(VERSION 3.25)
project(onlinesurg_downstream LANGUAGES CXX)
find_package(onlinesurg 0.1 REQUIRED COMPONENTS core io camera robot pattern sim stereo tracking gesture control experiment
             program
             OPTIONAL_COMPONENTS adapters_dds)
add_executable(downstream_demo main.cpp)
target_link_libraries(downstream_demo PRIVATE onlinesurg::onlinesurg)
# The DDS transport, when the installed onlinesurg was built with it (ONLINESURG_WITH_DDS): links
# through the exported config's find_dependency(CycloneDDS).
if(TARGET onlinesurg::adapters_dds)
  add_executable(downstream_dds dds.cpp)
  target_link_libraries(downstream_dds PRIVATE onlinesurg::adapters_dds)
endif()
