find_package(CLI11 2 REQUIRED)
# PLplot (LGPL) draws the CLI's charts (tools/plot.cpp); only tools/ links it, never a library.
# pkg-config rather than plplotConfig.cmake, which imports every optional driver module.
find_package(PkgConfig REQUIRED)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
file(GLOB tool_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# `onlinesurg node ...` (processes on DDS) exists when onlinesurg::adapters_dds is built.
if(NOT TARGET onlinesurg_adapters_dds)
  list(FILTER tool_sources EXCLUDE REGEX "/node_commands\\.cpp$")
endif()
add_executable(onlinesurg_cli ${tool_sources})
set_target_properties(onlinesurg_cli PROPERTIES OUTPUT_NAME onlinesurg)
target_link_libraries(onlinesurg_cli PRIVATE onlinesurg::onlinesurg onlinesurg::program
                                             CLI11::CLI11 PkgConfig::PLPLOT
                                             onlinesurg_warnings)
if(TARGET onlinesurg_adapters_dds)
  target_link_libraries(onlinesurg_cli PRIVATE onlinesurg::adapters_dds)
  target_compile_definitions(onlinesurg_cli PRIVATE ONLINESURG_CLI_WITH_DDS)
endif()
target_compile_definitions(onlinesurg_cli PRIVATE ONLINESURG_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
install(TARGETS onlinesurg_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
