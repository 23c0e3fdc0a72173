// libFuzzer target: a scene folder's scene.yaml. The input is written as scene.yaml into a
// scratch folder that also holds the files the seeds name: closed meshes meshes/wall.ply,
// meshes/floor.ply and meshes/panel.ply, an open one meshes/open.ply, and octree.bt (the loader
// only checks that the octree exists).
#include "fuzz_file_input.hpp"
#include "sightline/files/scene_folder.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_builders.hpp"
#include "sightline/geometry/mesh_io.hpp"

namespace {

std::filesystem::path scene_folder() {
  using Eigen::Vector3d;
  const auto dir = fuzz_folder("scene");
  std::filesystem::create_directories(dir / "meshes");
  namespace g = sightline::geometry;
  g::write_mesh(dir / "meshes" / "wall.ply",
                g::make_box(Vector3d(0.6, -0.5, 0.0), Vector3d(0.65, 0.5, 1.0)));
  g::write_mesh(dir / "meshes" / "floor.ply",
                g::make_box(Vector3d(-1, -1, -0.05), Vector3d(1, 1, 0)));
  g::write_mesh(dir / "meshes" / "panel.ply",
                g::make_box(Vector3d(0, 0, 0), Vector3d(0.3, 0.02, 0.2)));
  g::TriangleMesh open;
  open.vertices = {Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(0, 1, 0)};
  open.triangles = {{0, 1, 2}};
  g::write_mesh(dir / "meshes" / "open.ply", open);
  std::ofstream(dir / "octree.bt") << "# not read by read_scene_folder\n";
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auto dir = scene_folder();
  fuzz_write(dir / "scene.yaml", data, size);
  try {
    (void)sightline::apps::read_scene_folder(dir);
  } catch (const sightline::InputError&) {
  }
  return 0;
}
