sightline_add_library(geometry
  src/atomic_file.cpp
  src/frustum.cpp
  src/line_of_sight.cpp
  src/mesh.cpp
  src/mesh_builders.cpp
  src/mesh_io.cpp
  src/occlusion_boundary.cpp
  src/ray_caster.cpp
)
# Eigen is in the public headers; CGAL only in the sources.
target_link_libraries(sightline_geometry PUBLIC Eigen3::Eigen PRIVATE CGAL::CGAL)
