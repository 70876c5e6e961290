# A downstream project: proves that an installed onlinesurg works through find_package, with every
# component's third-party dependencies found by the exported config.
cmake_minimum_required(VERSION 3.25)
project(onlinesurg_downstream LANGUAGES CXX)
find_package(onlinesurg 0.1 REQUIRED COMPONENTS core io camera robot pattern sim stereo tracking gesture control experiment)
add_executable(downstream_demo main.cpp)
target_link_libraries(downstream_demo PRIVATE onlinesurg::onlinesurg)
