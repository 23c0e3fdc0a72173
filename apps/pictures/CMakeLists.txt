find_package(PNG REQUIRED)

sightline_add_library(pictures src/pictures.cpp)
target_link_libraries(sightline_pictures PUBLIC sightline::geometry PRIVATE PNG::PNG)
