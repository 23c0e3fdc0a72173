# libFuzzer targets for our parsers and loaders (clang only; SIGHTLINE_FUZZ=ON). Each gets a
# bounded smoke run in ctest (smoke.cmake), starting from its seed corpus in corpus/<name>/.
set(SIGHTLINE_FUZZ_RUNS 3000 CACHE STRING "Inputs per fuzz target in the ctest smoke run")
# The parsers under test live in our libraries, so those need libFuzzer's coverage
# instrumentation too (-fsanitize=fuzzer only instruments the target's own file, and without
# this the fuzzer is blind past the harness). Third-party libraries stay uninstrumented.
foreach(library sightline_geometry sightline_planning sightline_perception sightline_files sightline_pictures sightline_eval)
  target_compile_options(${library} PRIVATE -fsanitize=fuzzer-no-link)
endforeach()
# All fuzz targets, so CI can build them without the apps (cmake --build ... --target fuzz_targets).
add_custom_target(fuzz_targets)
function(sightline_add_fuzzer name)
  cmake_parse_arguments(fuzz "NO_SMOKE" "" "" ${ARGN})
  add_executable(${name} ${name}.cpp)
  add_dependencies(fuzz_targets ${name})
  target_link_libraries(${name} PRIVATE ${fuzz_UNPARSED_ARGUMENTS})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  sightline_configure_target(${name})
  if(fuzz_NO_SMOKE)
    return()
  endif()
  add_test(NAME fuzz_smoke_${name}
    COMMAND ${CMAKE_COMMAND} -DFUZZER=$<TARGET_FILE:${name}> -DRUNS=${SIGHTLINE_FUZZ_RUNS}
      -DSEEDS=${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} -DSCRATCH=${CMAKE_CURRENT_BINARY_DIR}/corpus/${name}
      -DARTIFACTS=${CMAKE_CURRENT_BINARY_DIR}/artifacts/${name} -P ${CMAKE_CURRENT_SOURCE_DIR}/smoke.cmake)
  set_tests_properties(fuzz_smoke_${name} PROPERTIES TIMEOUT 600)
endfunction()

sightline_add_fuzzer(fuzz_mesh sightline::geometry)
sightline_add_fuzzer(fuzz_points_csv sightline::files)
sightline_add_fuzzer(fuzz_mount sightline::files)
sightline_add_fuzzer(fuzz_scene sightline::files)
sightline_add_fuzzer(fuzz_experiment sightline::files)
# PCL 1.13 crashes, throws std::out_of_range / std::length_error, or allocates gigabytes on
# malformed headers; pcd_io.cpp checks the whole header and the data size first (the crashes
# are regression-* seeds).
sightline_add_fuzzer(fuzz_pcd sightline::perception)
sightline_add_fuzzer(fuzz_roadmap sightline::planning)
sightline_add_fuzzer(fuzz_weights sightline::planning)
sightline_add_fuzzer(fuzz_urdf sightline::planning)

# Writes the generated seeds of corpus/ (see corpus/README.md); built on request only.
add_executable(fuzz_make_seeds EXCLUDE_FROM_ALL make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE sightline::files)
sightline_configure_target(fuzz_make_seeds)
