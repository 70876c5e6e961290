# A downstream project: proves that an installed onlinesurg works through find_package, with every
# component's third-party dependencies found by the exported config.
cmake_minimum_required(VERSION 3.25)
project(onlinesurg_downstream LANGUAGES CXX)
find_package(onlinesurg 0.1 REQUIRED COMPONENTS core io camera robot pattern sim stereo tracking gesture control experiment
             program adapters
             OPTIONAL_COMPONENTS adapters_opencv adapters_dds)
add_executable(downstream_demo main.cpp)
# The adapters and the surgical programs on them are link targets outside the umbrella target
# (issues 12, 13).
target_link_libraries(downstream_demo PRIVATE onlinesurg::onlinesurg onlinesurg::adapters
                      onlinesurg::program)
if(TARGET onlinesurg::adapters_opencv)
  target_link_libraries(downstream_demo PRIVATE onlinesurg::adapters_opencv)
  target_compile_definitions(downstream_demo PRIVATE DOWNSTREAM_WITH_VIDEO)
endif()
# The DDS transport, when the installed onlinesurg was built with it (ONLINESURG_WITH_DDS): links
# through the exported config's find_dependency(CycloneDDS).
if(TARGET onlinesurg::adapters_dds)
  add_executable(downstream_dds dds.cpp)
  target_link_libraries(downstream_dds PRIVATE onlinesurg::adapters_dds)
endif()
