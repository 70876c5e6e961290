configure_file(${PROJECT_SOURCE_DIR}/cmake/version.hpp.in
               ${PROJECT_BINARY_DIR}/include/onlinesurg/core/version.hpp @ONLY)
onlinesurg_add_component(NAME core LIBS Eigen3::Eigen)
target_include_directories(onlinesurg_core INTERFACE $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>)
install(FILES ${PROJECT_BINARY_DIR}/include/onlinesurg/core/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/onlinesurg/core)
