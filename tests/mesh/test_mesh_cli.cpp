// mdfbake preview on a scene whose [geometry] mesh is a file the test writes: an OBJ and
// a glTF render (exit 0, the mesh lit in the frame), each bad mesh exits 2 naming the
// file, and nothing is written; a glTF's .bin buffer is a bake input, within the size
// limit and beside the glTF.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "../cli/cli_harness.h"
#include "mesh_writers.h"
#include "oiio/image_io.h"

namespace {

namespace fs = std::filesystem;
using testing_mesh::Soup;

void writeScene(const fs::path& scene, const std::string& mesh, const std::string& extra = "") {
  std::ofstream(scene) << fmt::format(
      "[render]\nsize = 64\ntechniques = [\"mdf\"]\n[geometry]\nmesh = \"{}\"\n{}"
      "[[light]]\ndirection = [0.2, 0.3, 1.0]\nintensity = 3\n[environment]\nprocedural = "
      "\"studio\"\n",
      mesh, extra);
}

testing_cli::Result preview(const fs::path& scene, const fs::path& sheet) {
  return testing_cli::run(
      fmt::format("preview {} --frames 0 --quiet -o {}", scene.string(), sheet.string()));
}

// The share of pixels clearly brighter than the background (sRGB 0.15).
double litShare(const fs::path& png) {
  const render::FloatImage im = render::readImage(png);
  size_t lit = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const float* p = &im.pixels[(size_t(y) * size_t(im.width) + size_t(x)) * size_t(im.channels)];
      if (std::max({p[0], p[1], p[2]}) > 0.3f) ++lit;
    }
  return double(lit) / double(im.width * im.height);
}

TEST(MeshCli, PreviewRendersAnObjAndAGltfFramedOnTheirBounds) {
  const fs::path d = testing_cli::scratchDir("mesh-preview");
  // Off the origin and small: visible only if the camera frames the mesh's bounds.
  Soup s = testing_mesh::gridPlane(8, 8, 0);
  for (size_t i = 0; i < s.p.size(); i += 3) s.p[i] = 10 + 0.1f * s.p[i], s.p[i + 1] *= 0.1f;
  testing_mesh::writeObj(d / "plane.obj", {{"plane", s}});
  testing_mesh::writeGltf(d / "plane.gltf",
                          {{"plane", s}, {"other", testing_mesh::gridPlane(1, 1)}}, false);
  writeScene(d / "obj.toml", "plane.obj");
  writeScene(d / "gltf.toml", "plane.gltf", "node = \"plane\"\n");
  for (const char* stem : {"obj", "gltf"}) {
    const testing_cli::Result r =
        preview(d / fmt::format("{}.toml", stem), d / fmt::format("{}.png", stem));
    ASSERT_EQ(r.status, 0) << r.err;
    const double share = litShare(d / fmt::format("{}_mdf.png", stem));
    std::printf("[mesh] %s: %.1f%% of the pixels lit\n", stem, 100 * share);
    EXPECT_GT(share, 0.3) << stem;
  }
  // With a [camera] the scene's camera is used: at the origin the mesh (at x = 10) is out of view.
  writeScene(d / "camera.toml", "plane.obj", "[camera]\nposition = [0, 0, 3.6]\n");
  ASSERT_EQ(preview(d / "camera.toml", d / "camera.png").status, 0);
  EXPECT_LT(litShare(d / "camera_mdf.png"), 0.01);
  fs::remove_all(d);
}

// The default scene on an OBJ of the built-in sphere's vertices (render::makeSphere(1,
// 96), its zero-area pole triangles left out) with no tangents: MikkTSpace's tangents
// under the built-in sphere's camera give the built-in sphere's image but for the tessellation's
// pixels at the silhouette and the u seam.
TEST(MeshCli, ObjSphereWithMikkTangentsLooksLikeTheBuiltInSphere) {
  const fs::path d = testing_cli::scratchDir("mesh-sphere");
  {
    std::ofstream f(d / "sphere.obj");
    const int rows = 96, cols = 192;
    for (int r = 0; r <= rows; ++r)
      for (int c = 0; c <= cols; ++c) {
        const double u = double(c) / cols, v = double(r) / rows, th = M_PI * (1 - v),
                     ph = 2 * M_PI * u;
        const double x = std::sin(th) * std::cos(ph), y = std::cos(th),
                     z = -std::sin(th) * std::sin(ph);
        f << fmt::format("v {} {} {}\nvn {} {} {}\nvt {} {}\n", x, y, z, x, y, z, u, v);
      }
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) {
        const int a = r * (cols + 1) + c + 1, b = a + 1, dd = a + cols + 1, e = dd + 1;
        if (r != 0) f << fmt::format("f {0}/{0}/{0} {1}/{1}/{1} {2}/{2}/{2}\n", a, b, e);
        if (r != rows - 1) f << fmt::format("f {0}/{0}/{0} {1}/{1}/{1} {2}/{2}/{2}\n", a, e, dd);
      }
  }
  testing_cli::Result r = testing_cli::run("preview --scene default --print-scene");
  ASSERT_EQ(r.status, 0) << r.err;
  std::string text = r.out;
  const size_t at = text.find("shape = \"sphere\"");
  ASSERT_NE(at, std::string::npos) << text;
  ASSERT_EQ(text.find("[camera]"), std::string::npos)
      << "the default scene frames by its default camera";
  text.replace(at, std::string("shape = \"sphere\"").size(), "mesh = \"sphere.obj\"");
  // The built-in sphere's camera, given: a mesh without [camera] is seen at three-quarters.
  text += "\n[camera]\nposition = [0, 0, 3.6]\ntarget = [0, 0, 0]\n";
  std::ofstream(d / "mesh.toml") << text;
  const std::string common = " --size 128 --frames 0 --quiet --techniques mdf -o ";
  ASSERT_EQ(
      testing_cli::run("preview " + (d / "mesh.toml").string() + common + (d / "mesh.png").string())
          .status,
      0);
  ASSERT_EQ(
      testing_cli::run("preview --scene default" + common + (d / "builtin.png").string()).status,
      0);
  const render::FloatImage a = render::readImage(d / "mesh_mdf.png"),
                           b = render::readImage(d / "builtin_mdf.png");
  ASSERT_EQ(a.pixels.size(), b.pixels.size());
  double sum = 0;
  size_t far = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    const double e = std::abs(double(a.pixels[i]) - double(b.pixels[i]));
    sum += e;
    if (e > 0.1) ++far;
  }
  const double mean = sum / double(a.pixels.size()),
               farShare = double(far) / double(a.pixels.size());
  std::printf("[mesh] sphere.obj against the built-in sphere: mean |diff| %.4f, %.2f%% over 0.1\n",
              mean, 100 * farShare);
  EXPECT_LT(mean, 0.01);
  EXPECT_LT(farShare, 0.02);
  fs::remove_all(d);
}

TEST(MeshCli, BadMeshesExitTwoNamingTheFileAndWriteNothing) {
  const fs::path d = testing_cli::scratchDir("mesh-bad");
  const Soup good = testing_mesh::gridPlane(2, 2);
  Soup degenerate = good, noUv = good, nan = good, flatUv = good;
  degenerate.idx.insert(degenerate.idx.end(), {0, 1, 2});
  noUv.uv.clear();
  for (size_t i = 1; i < flatUv.uv.size(); i += 2) flatUv.uv[i] = 0.5f;  // every v equal
  testing_mesh::writeObj(d / "flatuv.obj", {{"f", flatUv}});
  nan.p[0] = std::numeric_limits<float>::quiet_NaN();
  testing_mesh::writeObj(d / "degenerate.obj", {{"d", degenerate}});
  testing_mesh::writeObj(d / "nouv.obj", {{"n", noUv}});
  testing_mesh::writeGltf(d / "nan.glb", {{"n", nan}}, true);
  testing_mesh::writeObj(d / "text.glb", {{"p", good}});
  testing_mesh::writeGltf(d / "two.glb", {{"a", good}, {"b", good}}, true);
  std::ofstream(d / "nofaces.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  Soup fin = good;
  fin.p.insert(fin.p.end(), {-0.5f, -1, 1});
  fin.uv.insert(fin.uv.end(), {0.2f, 0.5f});
  fin.n.insert(fin.n.end(), {0, 1, 0});
  fin.idx.insert(fin.idx.end(), {0, 1, 9, 1, 0, 9});
  testing_mesh::writeObj(d / "fin.obj", {{"f", fin}});
  const std::pair<const char*, const char*> cases[] = {
      {"degenerate.obj", "degenerate"},  {"flatuv.obj", "zero UV area"},
      {"nan.glb", "non-finite"},         {"text.glb", "not a glTF binary file"},
      {"two.glb", "give geometry.node"}, {"nofaces.obj", "no faces"},
      {"fin.obj", "not manifold"},       {"absent.obj", "no such file"}};
  for (const auto& [file, what] : cases) {
    writeScene(d / "s.toml", file);
    const testing_cli::Result r = preview(d / "s.toml", d / "sheet.png");
    EXPECT_EQ(r.status, 2) << file << ": " << r.err;
    EXPECT_NE(r.err.find("s.toml:5: geometry.mesh"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find((d / file).string()), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(d / "sheet.png")) << file;
    EXPECT_FALSE(fs::exists(d / "sheet_mdf.png")) << file;
  }
  // texel_density and tile_size together: exit 2 naming the scene's line, nothing written.
  writeScene(d / "s.toml", "nouv.obj",
             "[normal_map]\ntexel_density = 512\ntile_size = 0.1\n[normal_map.pits]\ncount = 5\n");
  testing_cli::Result both = preview(d / "s.toml", d / "sheet.png");
  EXPECT_EQ(both.status, 2) << both.err;
  EXPECT_NE(both.err.find("s.toml:8: normal_map.tile_size and normal_map.texel_density"),
            std::string::npos)
      << both.err;
  EXPECT_FALSE(fs::exists(d / "sheet.png"));
  // A shape and a mesh at once, and a node without a mesh: scene errors with their line.
  writeScene(d / "s.toml", "nouv.obj", "shape = \"plane\"\n");
  testing_cli::Result r = preview(d / "s.toml", d / "sheet.png");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("s.toml:6: geometry: give shape or mesh, not both"), std::string::npos)
      << r.err;
  std::ofstream(d / "n.toml") << "[geometry]\nnode = \"a\"\n";
  r = preview(d / "n.toml", d / "sheet.png");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("n.toml:2: geometry.node"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "sheet.png"));
  // --shape replaces the scene's mesh: the bad mesh is then not read at all.
  writeScene(d / "s.toml", "nouv.obj");
  r = testing_cli::run(fmt::format("preview {} --shape plane --frames 0 --quiet -o {}",
                                   (d / "s.toml").string(), (d / "sheet.png").string()));
  EXPECT_EQ(r.status, 0) << r.err;
  // The reference traces the built-in shapes: a mesh scene is refused by its line, nothing
  // written.
  const std::array<std::string, 3> refused[] = {
      {"reference {} -o {}", "ref.exr", "the reference traces planes, spheres and tori"}};
  for (const auto& [command, file, what] : refused) {
    const fs::path out = d / file;
    r = testing_cli::run(fmt::format(fmt::runtime(command), (d / "s.toml").string(), out.string()));
    EXPECT_EQ(r.status, 2) << command << ": " << r.err;
    EXPECT_NE(r.err.find("s.toml:5: geometry.mesh = \"nouv.obj\": " + what), std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(out)) << command;
  }
  fs::remove_all(d);
}

// mdfbake bake: the mesh file is an input of the preview, which reruns when it changes.
TEST(MeshCli, BakeRerunsThePreviewWhenTheMeshChanges) {
  const fs::path d = testing_cli::scratchDir("mesh-bake");
  testing_mesh::writeObj(d / "plane.obj", {{"plane", testing_mesh::gridPlane(2, 2)}});
  writeScene(d / "s.toml", "plane.obj");
  std::ofstream(d / "s.toml", std::ios::app)
      << "[outputs]\ndir = \"out\"\npreview = \"sheet.png\"\n";
  testing_cli::Result r = testing_cli::run("bake " + (d / "s.toml").string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(d / "out" / "sheet.png"));
  r = testing_cli::run("bake --dry-run " + (d / "s.toml").string());
  EXPECT_EQ(r.out.find("preview would run"), std::string::npos) << r.out;
  testing_mesh::writeObj(d / "plane.obj", {{"plane", testing_mesh::gridPlane(3, 2)}});
  r = testing_cli::run("bake --dry-run " + (d / "s.toml").string());
  EXPECT_NE(r.out.find("preview would run"), std::string::npos) << r.out;
  fs::remove_all(d);
}

// A mesh without UVs previews (UVs made by LSCM), and the stretch of a mesh's UVs is
// stated; anisotropic UVs (v squeezed 4 times) warn, and the bake's manifest holds the
// figures (MATH.md section 14).
TEST(MeshCli, MeshUvsAreMadeWhereMissingAndTheirStretchIsStated) {
  const fs::path d = testing_cli::scratchDir("mesh-uv");
  Soup noUv = testing_mesh::gridPlane(4, 4), squeezed = noUv;
  noUv.uv.clear();
  for (size_t i = 1; i < squeezed.uv.size(); i += 2) squeezed.uv[i] *= 0.25f;
  testing_mesh::writeObj(d / "nouv.obj", {{"n", noUv}});
  testing_mesh::writeObj(d / "squeezed.obj", {{"s", squeezed}});
  writeScene(d / "a.toml", "nouv.obj");
  testing_cli::Result r = testing_cli::run(
      fmt::format("preview {} --frames 0 -o {}", (d / "a.toml").string(), (d / "a.png").string()));
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string a = r.out + r.err;
  EXPECT_NE(a.find("nouv.obj: UVs made in 1 LSCM chart(s)"), std::string::npos) << a;
  EXPECT_EQ(a.find("warning:"), std::string::npos) << a;
  EXPECT_GT(litShare(d / "a_mdf.png"), 0.15);  // the plane seen at three-quarters

  writeScene(d / "b.toml", "squeezed.obj");
  std::ofstream(d / "b.toml", std::ios::app)
      << "[outputs]\ndir = \"out\"\npreview = \"sheet.png\"\n";
  r = testing_cli::run("bake " + (d / "b.toml").string());
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string b = r.out + r.err;
  EXPECT_NE(b.find("warning: squeezed.obj: 32 triangle(s), 100 % of the surface"),
            std::string::npos)
      << b;
  EXPECT_NE(b.find("by more than 1.25"), std::string::npos) << b;
  const nlohmann::json m =
      nlohmann::json::parse(testing_cli::readFile(d / "out" / "manifest.json"));
  ASSERT_TRUE(m.contains("uv_stretch")) << m.dump();
  EXPECT_NEAR(m["uv_stretch"]["anisotropy_max"].get<double>(), 4, 1e-3);
  EXPECT_EQ(m["uv_stretch"]["warning_threshold"].get<double>(), 1.25);
}

// A scene of `mesh` (a .gltf beside its .bin) whose bake writes the preview and the
// export's glTF, the two stages that read the mesh.
void writeBakeScene(const fs::path& scene, const std::string& mesh) {
  writeScene(scene, mesh);
  std::ofstream(scene, std::ios::app)
      << "[normal_map.pits]\ncount = 20\nsize = 32\n"
         "[outputs]\ndir = \"out\"\npreview = \"sheet.png\"\ngltf = \"m.gltf\"\n";
}

// mdfbake bake: the .bin of a .gltf is an input of the stages that read the mesh; a new
// time on the same bytes reruns nothing (the plan keys contents), new bytes rerun both.
TEST(MeshCli, BakeRerunsTheMeshStagesWhenTheGltfBinChanges) {
  const fs::path d = testing_cli::scratchDir("mesh-bin-bake");
  testing_mesh::writeGltf(d / "plane.gltf", {{"plane", testing_mesh::gridPlane(4, 4)}}, false,
                          "plane.bin");
  ASSERT_TRUE(fs::exists(d / "plane.bin"));
  writeBakeScene(d / "s.toml", "plane.gltf");
  testing_cli::Result r = testing_cli::run("bake " + (d / "s.toml").string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(d / "out" / "sheet.png"));
  EXPECT_TRUE(fs::exists(d / "out" / "m.gltf"));
  EXPECT_NE(testing_cli::readFile(d / "out" / ".mdfbake/state.json").find("../plane.bin"),
            std::string::npos);
  r = testing_cli::run("bake --dry-run " + (d / "s.toml").string());
  EXPECT_EQ(r.out.find("would run"), std::string::npos) << r.out;
  fs::last_write_time(d / "plane.bin",
                      fs::last_write_time(d / "plane.bin") + std::chrono::hours(1));
  r = testing_cli::run("bake --dry-run " + (d / "s.toml").string());
  EXPECT_EQ(r.out.find("would run"), std::string::npos) << r.out;
  // The centre vertex (12 of the 5 x 5) lifted: positions are the buffer's first view.
  std::string bin = testing_cli::readFile(d / "plane.bin");
  float z;
  std::memcpy(&z, bin.data() + 4 * (3 * 12 + 2), 4);
  z += 0.25f;
  std::memcpy(bin.data() + 4 * (3 * 12 + 2), &z, 4);
  std::ofstream(d / "plane.bin", std::ios::binary) << bin;
  r = testing_cli::run("bake --dry-run " + (d / "s.toml").string());
  EXPECT_NE(r.out.find("preview would run"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("export would run"), std::string::npos) << r.out;
  fs::remove_all(d);
}

// A .bin over MDFBAKE_MAX_MESH_BYTES (the .gltf alone within it) and a .bin URI that
// climbs out of the glTF's directory: exit 2 naming the file, from the bake before any
// stage runs and from the commands, nothing written.
TEST(MeshCli, GltfBuffersObeyTheSizeLimitAndStayBesideTheGltf) {
  const fs::path d = testing_cli::scratchDir("mesh-bin-bad");
  testing_mesh::writeGltf(d / "big.gltf", {{"big", testing_mesh::gridPlane(16, 16)}}, false,
                          "big.bin");
  ASSERT_LT(fs::file_size(d / "big.gltf"), 8000u);
  ASSERT_GT(fs::file_size(d / "big.bin"), 8000u);
  fs::create_directories(d / "models");
  testing_mesh::writeGltf(d / "models" / "up.gltf", {{"up", testing_mesh::gridPlane(2, 2)}}, false,
                          "../up.bin");
  ASSERT_TRUE(fs::exists(d / "up.bin"));
  writeBakeScene(d / "big.toml", "big.gltf");
  writeBakeScene(d / "up.toml", "models/up.gltf");
  struct Case {
    std::string scene, what;
  };
  const Case cases[] = {
      {"big.toml", (d / "big.bin").string() + ": " + std::to_string(fs::file_size(d / "big.bin")) +
                       " bytes, over the limit of 8000 (MDFBAKE_MAX_MESH_BYTES"},
      {"up.toml", "buffer 0 \"../up.bin\": leaves the glTF's directory"}};
  ::setenv("MDFBAKE_MAX_MESH_BYTES", "8000", 1);
  for (const Case& c : cases)
    for (const std::string command : {"bake {}", "preview {} --frames 0 --quiet -o {}/sheet.png",
                                      "export {} --gltf {}/e.gltf"}) {
      const testing_cli::Result r =
          testing_cli::run(fmt::format(fmt::runtime(command), (d / c.scene).string(), d.string()));
      EXPECT_EQ(r.status, 2) << c.scene << ", " << command << ": " << r.err;
      EXPECT_NE(r.err.find(c.scene + ":5: geometry.mesh"), std::string::npos) << r.err;
      EXPECT_NE(r.err.find(c.what), std::string::npos) << r.err;
    }
  ::unsetenv("MDFBAKE_MAX_MESH_BYTES");
  for (const char* f :
       {"out/sheet.png", "out/m.gltf", "out/m_normal.png", "sheet.png", "e.gltf", "e_normal.png"})
    EXPECT_FALSE(fs::exists(d / f)) << f;
  fs::remove_all(d);
}

// A vertex at nan or inf, in an OBJ's text or a .glb's floats, is refused by every command
// that reads the mesh, with exit 2 naming the scene's line, the file (and the OBJ's line),
// and the stage that reads it writes nothing.
TEST(MeshCli, ANonFiniteVertexIsRefusedByEveryCommand) {
  const fs::path d = testing_cli::scratchDir("mesh-nonfinite");
  Soup nan = testing_mesh::gridPlane(2, 2);
  nan.p[3] = std::numeric_limits<float>::infinity();
  testing_mesh::writeGltf(d / "inf.glb", {{"inf", nan}}, true);
  const Soup good = testing_mesh::gridPlane(2, 2);
  testing_mesh::writeObj(d / "good.obj", {{"p", good}});
  const std::string text = testing_cli::readFile(d / "good.obj");
  // The second line, the first vertex: z read as 0 (where it is) by tinyobjloader alone.
  const size_t v2 = text.find("\nv ") + 1;
  for (const char* value : {"nan", "inf"}) {
    std::string t = text;
    t.replace(v2, t.find('\n', v2) - v2, fmt::format("v -1 -1 {}", value));
    std::ofstream(d / fmt::format("{}.obj", value)) << t;
  }
  const std::pair<std::string, std::string> meshes[] = {
      {"nan.obj", "nan.obj: line 2: v \"nan\" is not a finite number"},
      {"inf.obj", "inf.obj: line 2: v \"inf\" is not a finite number"},
      {"inf.glb", "inf.glb: vertex 1 has a non-finite position (inf"}};
  for (const auto& [mesh, what] : meshes) {
    writeBakeScene(d / "s.toml", mesh);
    for (const std::string command : {"bake {}", "preview {} --frames 0 --quiet -o {}/sheet.png",
                                      "export {} --gltf {}/e.gltf"}) {
      const testing_cli::Result r =
          testing_cli::run(fmt::format(fmt::runtime(command), (d / "s.toml").string(), d.string()));
      EXPECT_EQ(r.status, 2) << mesh << ", " << command << ": " << r.err;
      EXPECT_NE(r.err.find("s.toml:5: geometry.mesh"), std::string::npos) << r.err;
      EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
    }
    for (const char* f : {"out/sheet.png", "out/m.gltf", "sheet.png", "e.gltf", "e_normal.png"})
      EXPECT_FALSE(fs::exists(d / f)) << mesh << ": " << f;
  }
  fs::remove_all(d);
}

}  // namespace
