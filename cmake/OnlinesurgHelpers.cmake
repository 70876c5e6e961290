# Helpers shared by every component's CMakeLists.txt.

# Warnings for the project's own code (not exported to users).
add_library(onlinesurg_warnings INTERFACE)
target_compile_options(onlinesurg_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                 $<$<BOOL:${ONLINESURG_WARNINGS_AS_ERRORS}>:-Werror>>
  # GCC 12 reports false -Wrestrict positives inside std::string (GCC bug 105329).
  $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-restrict>)

# onlinesurg_add_component(NAME <name> [SOURCES ...] [DEPS <components>...] [LIBS <targets>...])
# Creates onlinesurg_<name> (alias onlinesurg::<name>): a compiled library when SOURCES are given,
# an INTERFACE (header-only) target otherwise. DEPS are other components, LIBS third-party targets.
function(onlinesurg_add_component)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;DEPS;LIBS;PRIVATE_LIBS" ${ARGN})
  set(target onlinesurg_${ARG_NAME})
  set(deps "")
  foreach(dep IN LISTS ARG_DEPS)
    list(APPEND deps onlinesurg_${dep})
  endforeach()
  if(ARG_SOURCES)
    add_library(${target} ${ARG_SOURCES})
    target_include_directories(${target} PUBLIC
      $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_link_libraries(${target} PUBLIC ${deps} ${ARG_LIBS} PRIVATE ${ARG_PRIVATE_LIBS}
                          $<BUILD_INTERFACE:onlinesurg_warnings>)
    target_compile_features(${target} PUBLIC cxx_std_20)
    set_target_properties(${target} PROPERTIES EXPORT_NAME ${ARG_NAME}
                          POSITION_INDEPENDENT_CODE ON)
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE
      $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_link_libraries(${target} INTERFACE ${deps} ${ARG_LIBS})
    target_compile_features(${target} INTERFACE cxx_std_20)
    set_target_properties(${target} PROPERTIES EXPORT_NAME ${ARG_NAME})
  endif()
  add_library(onlinesurg::${ARG_NAME} ALIAS ${target})
  install(TARGETS ${target} EXPORT onlinesurgTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

# onlinesurg_export_dependency("Ceres 2.0"): a find_dependency() line for the installed config,
# for third-party packages that a component links publicly.
function(onlinesurg_export_dependency spec)
  set_property(GLOBAL APPEND PROPERTY ONLINESURG_EXPORTED_DEPENDENCIES "find_dependency(${spec})")
endfunction()
