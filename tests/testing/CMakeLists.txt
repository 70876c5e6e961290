# onlinesurg_testing: fixtures the tests and the benchmarks share (synthetic inputs, data-folder
# lookup, real-data loaders, the Options-defaults typed test), so that both measure the same thing
# instead of keeping copies. Header-only, built when tests or benchmarks are, never installed.
add_library(onlinesurg_testing INTERFACE)
target_include_directories(onlinesurg_testing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(onlinesurg_testing INTERFACE
  ONLINESURG_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  ONLINESURG_SHARED_DATA_DIR="${ONLINESURG_SHARED_DATA_DIR}")
