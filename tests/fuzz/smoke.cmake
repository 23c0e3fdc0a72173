# ctest driver of one smoke run: -DFUZZER=... -DRUNS=... -DSEEDS=... -DSCRATCH=... -DARTIFACTS=...
# New inputs go to a scratch corpus that is emptied first, so every run is the same run (a
# corpus kept from the last run would make the result depend on the build folder's history);
# crash inputs are kept in ARTIFACTS.
file(REMOVE_RECURSE "${SCRATCH}")
file(MAKE_DIRECTORY "${SCRATCH}" "${ARTIFACTS}")
execute_process(
  COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=0
    "${FUZZER}" -runs=${RUNS} -max_len=4096 -seed=1 "-artifact_prefix=${ARTIFACTS}/" "${SCRATCH}" "${SEEDS}"
  RESULT_VARIABLE result)
file(REMOVE_RECURSE "${SCRATCH}")
if(NOT result EQUAL 0)
  message(FATAL_ERROR "${FUZZER} failed (${result}); the input is in ${ARTIFACTS}")
endif()
