find_package(nlohmann_json 3 REQUIRED)

sightline_add_library(eval
  src/evaluation.cpp
  src/evaluation_pictures.cpp
  src/evaluation_report.cpp
  src/evaluation_scans.cpp
  src/query_messages.cpp
  src/sweep.cpp
  src/statistics.cpp
)
target_link_libraries(sightline_eval PUBLIC sightline::distributed sightline::files sightline::planning
  sightline::perception nlohmann_json::nlohmann_json PRIVATE sightline::pictures sightline::viewer)
