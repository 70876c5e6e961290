# libFuzzer harnesses, one per reader (issue 14). Configure with the `fuzz` preset; only the
# harnesses and the libraries they link are built (`cmake --build --preset fuzz`), and
# tests/fuzz/run.sh runs them on their corpora.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "ONLINESURG_BUILD_FUZZERS needs clang (libFuzzer), got "
                      "${CMAKE_CXX_COMPILER_ID}; configure with `cmake --preset fuzz`")
endif()

add_custom_target(onlinesurg_fuzzers)

# onlinesurg_add_fuzzer(<reader> <components>...): <reader>_fuzz from <reader>_fuzz.cpp.
function(onlinesurg_add_fuzzer reader)
  set(target ${reader}_fuzz)
  add_executable(${target} ${reader}_fuzz.cpp)
  foreach(component IN LISTS ARGN)
    target_link_libraries(${target} PRIVATE onlinesurg::${component})
  endforeach()
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${target} PRIVATE ONLINESURG_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzzers)
  add_dependencies(onlinesurg_fuzzers ${target})
endfunction()

onlinesurg_add_fuzzer(calibration camera)
onlinesurg_add_fuzzer(storage io)
onlinesurg_add_fuzzer(scene sim)
onlinesurg_add_fuzzer(mesh sim)
onlinesurg_add_fuzzer(robot tracking)
onlinesurg_add_fuzzer(endovis_pose tracking)
onlinesurg_add_fuzzer(gesture_model gesture)
onlinesurg_add_fuzzer(pattern pattern)
onlinesurg_add_fuzzer(image io)
onlinesurg_add_fuzzer(trajectory gesture)
onlinesurg_add_fuzzer(jigsaws gesture)
onlinesurg_add_fuzzer(pfm io)
onlinesurg_add_fuzzer(csv io)
onlinesurg_add_fuzzer(handeye control)
# DDS samples (the optional adapters_dds component, when built): bytes as Cyclone receives them.
if(TARGET onlinesurg::adapters_dds)
  onlinesurg_add_fuzzer(dds_sample adapters_dds)
  target_include_directories(dds_sample_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/src/adapters/dds
                             ${PROJECT_BINARY_DIR}/src/adapters/dds
                             ${PROJECT_SOURCE_DIR}/tests/adapters_dds)
  target_link_libraries(dds_sample_fuzz PRIVATE CycloneDDS::ddsc)
  add_dependencies(dds_sample_fuzz onlinesurg_adapters_dds_idl_generate)
endif()
onlinesurg_add_fuzzer(replay adapters)
onlinesurg_add_fuzzer(program_file program)
onlinesurg_add_fuzzer(shard_summary io)
