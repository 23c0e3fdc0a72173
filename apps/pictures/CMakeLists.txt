find_package(PNG REQUIRED)

sightline_add_library(pictures
  src/contact_sheet.cpp
  src/font.cpp
  src/image.cpp
  src/raster.cpp
  src/top_down.cpp
  src/top_down_layout.cpp
  src/view.cpp
)
target_link_libraries(sightline_pictures PUBLIC sightline::geometry PRIVATE PNG::PNG)
