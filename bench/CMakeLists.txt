find_package(benchmark REQUIRED)
# One benchmark program per file: bench/<component>/<unit>_bench.cpp -> bench_<component>_<unit>.
# Fixtures shared with the tests (and the data folders) come from onlinesurg_testing.
# A component may add peers (optional bench-only dependencies) in bench/<component>/extra.cmake.
foreach(component IN LISTS ONLINESURG_ENABLED_COMPONENTS)
  file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/*_bench.cpp)
  foreach(source IN LISTS bench_sources)
    get_filename_component(unit ${source} NAME_WE)
    string(REGEX REPLACE "_bench$" "" unit ${unit})
    set(target bench_${component}_${unit})
    add_executable(${target} ${source})
    target_link_libraries(${target} PRIVATE onlinesurg::${component} onlinesurg_testing benchmark::benchmark
                          onlinesurg_warnings)
  endforeach()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/extra.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/${component}/extra.cmake)
  endif()
endforeach()
