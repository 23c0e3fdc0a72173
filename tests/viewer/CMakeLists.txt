# sightline::viewer: the page's data (unit tests), `sightline view` (run as the executable), and
# the page in headless Chromium (apps/viewer/tests/browser_test.mjs, puppeteer-core from
# apps/viewer/web; skipped, exit code 77, when node, Chromium or the npm packages are absent).
sightline_add_library_tests(viewer_tests sightline::viewer viewer_test.cpp view_command_test.cpp)
target_link_libraries(viewer_tests PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(viewer_tests PRIVATE SIGHTLINE_CLI="$<TARGET_FILE:sightline>")
add_dependencies(viewer_tests sightline)

find_program(SIGHTLINE_NODE node)
if(SIGHTLINE_NODE)
  add_test(NAME viewer_browser
    COMMAND ${SIGHTLINE_NODE} ${PROJECT_SOURCE_DIR}/apps/viewer/tests/browser_test.mjs
      --sightline $<TARGET_FILE:sightline> --source ${PROJECT_SOURCE_DIR}
      --work ${CMAKE_CURRENT_BINARY_DIR}/browser)
else()
  add_test(NAME viewer_browser COMMAND sh -c "echo 'viewer_browser: node not found, skipped'; exit 77")
endif()
set_tests_properties(viewer_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
