# sightline::viewer: the 3D viewer page (one self-contained HTML file). three.js comes from the
# npm registry (apps/viewer/web/package.json, installed by scripts/install-deps) and is read and
# inlined when a page is written; the viewer's own script and style are compiled in.
find_package(nlohmann_json 3 REQUIRED)

set(SIGHTLINE_VIEWER_WEB_DIR ${CMAKE_CURRENT_SOURCE_DIR}/web)
set(SIGHTLINE_THREE_MODULE
  ${SIGHTLINE_VIEWER_WEB_DIR}/node_modules/three/build/three.module.min.js
  CACHE FILEPATH "three.js ES module inlined into the viewer pages (npm ci in apps/viewer/web)")

# The page's script and style as string literals (raw strings; the delimiter cannot occur in
# them, checked here). Re-generated when they change.
set(viewer_assets_inputs ${SIGHTLINE_VIEWER_WEB_DIR}/viewer.js ${SIGHTLINE_VIEWER_WEB_DIR}/viewer.css
  ${SIGHTLINE_VIEWER_WEB_DIR}/viewer.html)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${viewer_assets_inputs})
file(READ ${SIGHTLINE_VIEWER_WEB_DIR}/viewer.js SIGHTLINE_VIEWER_JS)
file(READ ${SIGHTLINE_VIEWER_WEB_DIR}/viewer.css SIGHTLINE_VIEWER_CSS)
file(READ ${SIGHTLINE_VIEWER_WEB_DIR}/viewer.html SIGHTLINE_VIEWER_BODY)
foreach(text SIGHTLINE_VIEWER_JS SIGHTLINE_VIEWER_CSS SIGHTLINE_VIEWER_BODY)
  string(FIND "${${text}}" ")sightline_asset\"" at)
  if(NOT at EQUAL -1)
    message(FATAL_ERROR "apps/viewer/web: ${text} contains the raw-string delimiter")
  endif()
endforeach()
configure_file(src/viewer_assets.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cpp @ONLY)

sightline_add_library(viewer
  src/path_file.cpp
  src/viewer.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cpp
)
target_include_directories(sightline_viewer PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(sightline_viewer PUBLIC sightline::planning sightline::geometry
  PRIVATE nlohmann_json::nlohmann_json)
set_source_files_properties(${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cpp PROPERTIES COMPILE_OPTIONS -Wno-overlength-strings)
