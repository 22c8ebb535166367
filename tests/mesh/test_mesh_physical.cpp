// [normal_map] texel_density and tile_size (MATH.md section 14): the map's repeat over a
// mesh's UVs from its surface over its UV area, so that a tile, and a pit in it, has one
// size in scene units on meshes of different UV scale; and their validation.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "bake/assets.h"
#include "mesh_writers.h"
#include "scene/scene.h"

namespace {

namespace fs = std::filesystem;

struct Dir {
  fs::path d = fs::temp_directory_path() / ("mdfbake-test-physical-" + std::to_string(::getpid()));
  Dir() { fs::create_directories(d); }
  ~Dir() { fs::remove_all(d); }
};

std::string sceneText(const std::string& mesh, const std::string& size) {
  return "[geometry]\nmesh = \"" + mesh + "\"\n[normal_map]\n" + size +
         "\n[normal_map.pits]\ncount = 20\nradius = [0.01, 0.02]\nseed = 3\nsize = 256\n";
}

// Scene units per UV unit along u, measured on the mesh's first triangle edge along x.
double sceneUnitsPerUv(const render::Mesh& m) {
  constexpr int F = render::Mesh::kFloatsPerVertex;
  const float *a = &m.vertices[size_t(m.indices[0]) * F],
              *b = &m.vertices[size_t(m.indices[1]) * F];
  return std::abs(double(b[0]) - a[0]) /
         std::abs(double(b[render::Mesh::kUv]) - a[render::Mesh::kUv]);
}

TEST(MeshPhysicalSize, TexelDensityAndTileSizeGiveOneTileSizeWhateverTheUvScale) {
  const Dir dir;
  // Two planes of side 2: UVs over [0,1]² (2 scene units per UV unit) and over [0,1/4]² (8).
  testing_mesh::Soup wide = testing_mesh::gridPlane(4, 4), narrow = wide;
  for (float& t : narrow.uv) t *= 0.25f;
  testing_mesh::writeObj(dir.d / "wide.obj", {{"w", wide}});
  testing_mesh::writeObj(dir.d / "narrow.obj", {{"n", narrow}});
  const double radius = 0.02;  // the largest pit radius, in tile units
  for (const char* mesh : {"wide.obj", "narrow.obj"}) {
    // 128 texels per scene unit, 256 texels per tile: a tile is 2 scene units, a pit of
    // radius 0.02 tile is 0.04 scene units.
    scene::Scene s = scene::parseScene(sceneText(mesh, "texel_density = 128"), "s.toml", dir.d);
    bake::SceneAssets a = bake::loadSceneAssets(s);
    const double perUv = sceneUnitsPerUv(*a.mesh);
    const double tile = perUv / a.tilingU;  // scene units per tile
    std::printf(
        "[physical] %s: %.3f scene units per UV unit, repeat %.4f, tile %.6f, pit radius %.6f\n",
        mesh, perUv, a.tilingU, tile, radius * tile);
    EXPECT_NEAR(tile, 2.0, 1e-5) << mesh;
    EXPECT_NEAR(radius * tile, 0.04, 1e-6) << mesh;
    EXPECT_EQ(a.tilingU, a.tilingV);
    // tile_size: scene units per tile directly.
    s = scene::parseScene(sceneText(mesh, "tile_size = 0.5"), "s.toml", dir.d);
    a = bake::loadSceneAssets(s);
    EXPECT_NEAR(perUv / a.tilingU, 0.5, 1e-6) << mesh;
  }
}

TEST(MeshPhysicalSize, BuiltInPlaneUsesItsSide) {
  const Dir dir;
  // A plane of side 3 spans 3 scene units per UV unit: 256 texels at 128 per unit is a
  // tile of 2, a repeat of 1.5; tile_size 0.5 repeats it 6 times.
  const std::string pits =
      "\n[normal_map.pits]\ncount = 20\nradius = [0.01, 0.02]\nseed = 3\nsize = 256\n";
  scene::Scene s = scene::parseScene(
      "[geometry]\nshape = \"plane\"\nsize = 3\n[normal_map]\ntexel_density = 128" + pits, "s.toml",
      dir.d);
  EXPECT_NEAR(bake::loadSceneAssets(s).tilingU, 1.5, 1e-12);
  s = scene::parseScene(
      "[geometry]\nshape = \"plane\"\nsize = 3\n[normal_map]\ntile_size = 0.5" + pits, "s.toml",
      dir.d);
  EXPECT_NEAR(bake::loadSceneAssets(s).tilingV, 6, 1e-12);
}

TEST(MeshPhysicalSize, BothKeysOrAValueNotAboveZeroAreSceneErrorsWithTheLine) {
  const Dir dir;
  const std::pair<std::string, std::string> cases[] = {
      {"texel_density = 128\ntile_size = 0.5",
       "s.toml:5: normal_map.tile_size and normal_map.texel_density"},
      {"tiling = 2\ntile_size = 0.5", "s.toml:5: normal_map.tile_size and normal_map.tiling"},
      {"texel_density = 0", "s.toml:4: normal_map.texel_density = 0: must be a finite number > 0"},
      {"tile_size = -1", "s.toml:4: normal_map.tile_size = -1: must be a finite number > 0"},
      {"tile_size = \"big\"", "s.toml:4: normal_map.tile_size = \"big\": expected a number"}};
  for (const auto& [keys, what] : cases) {
    try {
      scene::parseScene(sceneText("m.obj", keys), "s.toml", dir.d);
      ADD_FAILURE() << keys << " parsed";
    } catch (const scene::SceneError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  }
}

}  // namespace
