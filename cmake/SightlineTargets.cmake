# Compile settings for sightline's own targets only (third-party headers stay warning-free
# because they come in as SYSTEM includes through their imported targets).
function(sightline_configure_target target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
    -Wno-sign-conversion)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    # GCC 12 reports false -Wrestrict positives inside libstdc++'s string concatenation at -O3
    # (GCC bug 105651).
    target_compile_options(${target} PRIVATE -Wno-restrict)
  endif()
  if(SIGHTLINE_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(SIGHTLINE_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=${SIGHTLINE_SANITIZE} -fno-omit-frame-pointer
      -fno-sanitize-recover=all)
    target_link_options(${target} PRIVATE -fsanitize=${SIGHTLINE_SANITIZE})
  endif()
  if(SIGHTLINE_SANITIZE MATCHES "address")
    # Under ASan Eigen allocates with its own aligned malloc, while the uninstrumented PCL
    # libraries keep plain malloc: an Eigen object allocated on one side and freed on the other
    # is a bad free. Plain malloc everywhere, on every target and its consumers (PUBLIC), so that
    # no two translation units disagree.
    get_target_property(type ${target} TYPE)
    if(type STREQUAL "EXECUTABLE")
      target_compile_definitions(${target} PRIVATE EIGEN_MALLOC_ALREADY_ALIGNED=1)
    else()
      target_compile_definitions(${target} PUBLIC EIGEN_MALLOC_ALREADY_ALIGNED=1)
    endif()
  endif()
endfunction()

# A module library: sightline_<name> with the alias and export name sightline::<name>, public
# headers in the folder's include/, installed and exported.
function(sightline_add_library name)
  set(target sightline_${name})
  add_library(${target} ${ARGN})
  add_library(sightline::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  sightline_configure_target(${target})
  install(TARGETS ${target} EXPORT sightlineTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()
