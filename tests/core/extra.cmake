# se3_test differentiates core's SE(3) with ceres::Jet (header only use of Ceres; control links it).
find_package(Ceres 2 REQUIRED)
target_link_libraries(${target} PRIVATE Ceres::ceres)
