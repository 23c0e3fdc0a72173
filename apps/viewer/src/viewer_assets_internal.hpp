#pragma once
// Internal: the page's own script, style and body (apps/viewer/web, compiled in by CMake) and the
// three.js file configured at build time.

namespace sightline::viewer::internal {

extern const char* const kViewerJs;
extern const char* const kViewerCss;
extern const char* const kViewerBody;
extern const char* const kThreeModule;

}  // namespace sightline::viewer::internal
