// Meshes from files (render/mesh_file.h): what OBJ and glTF give, the pick by name, a
// glTF's buffers by URI, and each refusal naming the file and what is wrong.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <tuple>

#include "mesh_builders.h"
#include "mesh_writers.h"
#include "meshio/mesh_file.h"

namespace {

namespace fs = std::filesystem;
using render::Mesh;
using testing_mesh::F;
using testing_mesh::Soup;

fs::path tempDir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("mdfbake-mesh-" + std::to_string(::getpid()) + "-" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// The error loadMeshFile throws, or "" when it reads the file.
std::string errorOf(const fs::path& p, const std::string& name = "",
                    render::MeshFileLimits limits = {}) {
  try {
    render::loadMeshFile(p, name, limits);
  } catch (const render::MeshFileError& e) {
    return e.what();
  }
  return "";
}

void expectError(const fs::path& p, const std::string& part, const std::string& name = "",
                 render::MeshFileLimits limits = {}) {
  const std::string e = errorOf(p, name, limits);
  EXPECT_NE(e.find(p.string()), std::string::npos) << "names the file: " << e;
  EXPECT_NE(e.find(part), std::string::npos) << "expected '" << part << "' in: " << e;
}

TEST(MeshFile, ObjGivesPositionsUvsNormalsAndMikkTangents) {
  const fs::path d = tempDir("obj");
  Soup s = testing_mesh::gridPlane(4, 3);
  // Normals tilted towards +x, so that using them (not recomputing) shows.
  for (size_t i = 0; i < s.n.size(); i += 3) s.n[i] = 0.6f, s.n[i + 2] = 0.8f;
  testing_mesh::writeObj(d / "plane.obj", {{"plane", s}});
  const render::LoadedMesh m = render::loadMeshFile(d / "plane.obj");
  EXPECT_EQ(m.name, "plane");
  EXPECT_TRUE(m.hadNormals);
  EXPECT_FALSE(m.hadTangents);
  EXPECT_EQ(m.mesh.vertexCount(), 20u);
  EXPECT_EQ(m.mesh.indices.size(), 24u * 3);
  for (size_t i = 0; i < m.mesh.vertexCount(); ++i) {
    const float* v = &m.mesh.vertices[i * F];
    EXPECT_NEAR(v[Mesh::kNormal], 0.6, 1e-6);
    EXPECT_NEAR(v[Mesh::kNormal + 2], 0.8, 1e-6);
    // dP/du = +x made orthogonal to n = (0.6, 0, 0.8): (0.8, 0, -0.6).
    EXPECT_NEAR(v[Mesh::kTangent], 0.8, 1e-5);
    EXPECT_NEAR(v[Mesh::kTangent + 2], -0.6, 1e-5);
    EXPECT_EQ(v[Mesh::kSign], 1.0f);
    EXPECT_NEAR(v[Mesh::kUv], (v[0] + 1) / 2, 1e-6);  // u along +x, v along +y
    EXPECT_NEAR(v[Mesh::kUv + 1], (v[1] + 1) / 2, 1e-6);
  }
  fs::remove_all(d);
}

TEST(MeshFile, ObjWithoutNormalsGetsFaceNormals) {
  const fs::path d = tempDir("objnonormals");
  Soup s = testing_mesh::gridPlane(2, 2);
  s.n.clear();
  testing_mesh::writeObj(d / "plane.obj", {{"plane", s}});
  const render::LoadedMesh m = render::loadMeshFile(d / "plane.obj");
  EXPECT_FALSE(m.hadNormals);
  for (size_t i = 0; i < m.mesh.vertexCount(); ++i)
    EXPECT_NEAR(m.mesh.vertices[i * F + Mesh::kNormal + 2], 1.0, 1e-6);
  fs::remove_all(d);
}

TEST(MeshFile, GltfKeepsItsTangentsAndTheirSign) {
  for (const bool binary : {false, true}) {
    const fs::path d = tempDir(binary ? "glb" : "gltf");
    Soup s = testing_mesh::gridPlane(3, 3);
    for (size_t i = 3; i < s.t.size(); i += 4) s.t[i] = -1;  // a mirrored bitangent
    const fs::path p = d / (binary ? "plane.glb" : "plane.gltf");
    testing_mesh::writeGltf(p, {{"plane", s}}, binary);
    const render::LoadedMesh m = render::loadMeshFile(p);
    EXPECT_TRUE(m.hadTangents);
    EXPECT_EQ(m.mesh.vertexCount(), 16u);
    for (size_t i = 0; i < m.mesh.vertexCount(); ++i) {
      const float* v = &m.mesh.vertices[i * F];
      EXPECT_EQ(v[Mesh::kSign], -1.0f);
      EXPECT_NEAR(v[Mesh::kTangent], 1.0, 1e-6);
      EXPECT_NEAR(v[Mesh::kUv + 1], (v[1] + 1) / 2, 1e-6) << "glTF's t = 1 - v";
    }
    fs::remove_all(d);
  }
}

TEST(MeshFile, GltfWithoutTangentsGetsMikkTSpace) {
  const fs::path d = tempDir("gltfnotan");
  Soup s = testing_mesh::gridPlane(3, 3);
  s.t.clear();
  testing_mesh::writeGltf(d / "plane.gltf", {{"plane", s}}, false);
  const render::LoadedMesh m = render::loadMeshFile(d / "plane.gltf");
  EXPECT_FALSE(m.hadTangents);
  for (size_t i = 0; i < m.mesh.vertexCount(); ++i) {
    EXPECT_NEAR(m.mesh.vertices[i * F + Mesh::kTangent], 1.0, 1e-6);
    EXPECT_EQ(m.mesh.vertices[i * F + Mesh::kSign], 1.0f);
  }
  fs::remove_all(d);
}

TEST(MeshFile, ANamePicksOneOfSeveral) {
  const fs::path d = tempDir("pick");
  const Soup a = testing_mesh::gridPlane(2, 2, 0), b = testing_mesh::gridPlane(3, 1, 5);
  testing_mesh::writeGltf(d / "two.glb", {{"left", a}, {"right", b}}, true);
  testing_mesh::writeObj(d / "two.obj", {{"left", a}, {"right", b}});
  for (const char* file : {"two.glb", "two.obj"}) {
    expectError(d / file, "\"left\", \"right\"");  // several and no name: the names listed
    expectError(d / file, "no ", "middle");
    const render::LoadedMesh m = render::loadMeshFile(d / file, "right");
    EXPECT_EQ(m.mesh.vertexCount(), 8u) << file;
    EXPECT_FLOAT_EQ(m.mesh.vertices[2], 5.0f) << file;
  }
  // glTF: the mesh's name picks it too.
  EXPECT_EQ(render::loadMeshFile(d / "two.glb", "left-mesh").mesh.vertexCount(), 9u);
  fs::remove_all(d);
}

TEST(MeshFile, BadMeshesAreRefusedNamingTheFileAndTheFault) {
  const fs::path d = tempDir("bad");
  const Soup good = testing_mesh::gridPlane(2, 2);

  Soup none = good;
  none.idx.clear();
  testing_mesh::writeGltf(d / "nofaces.gltf", {{"empty", none}}, false);
  expectError(d / "nofaces.gltf", "no faces");
  { std::ofstream(d / "nofaces.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\n"; }
  expectError(d / "nofaces.obj", "no faces");

  Soup nan = good;
  nan.p[4] = std::numeric_limits<float>::quiet_NaN();
  testing_mesh::writeGltf(d / "nan.glb", {{"nan", nan}}, true);
  expectError(d / "nan.glb", "non-finite position");

  Soup degenerate = good;
  degenerate.idx.insert(degenerate.idx.end(), {0, 1, 2});  // three collinear vertices of row 0
  testing_mesh::writeObj(d / "degenerate.obj", {{"d", degenerate}});
  expectError(d / "degenerate.obj",
              "1 degenerate (zero-area) triangle(s), the first is triangle 8");

  Soup fin = good;  // a fin: a third triangle on the edge between vertices 0 and 1
  fin.p.insert(fin.p.end(), {-0.5f, -1, 1});
  fin.uv.insert(fin.uv.end(), {0.2f, 0.5f});
  fin.n.insert(fin.n.end(), {0, 1, 0});
  fin.t.insert(fin.t.end(), {1, 0, 0, 1});
  fin.idx.insert(fin.idx.end(), {0, 1, 9, 1, 0, 9});  // with the plane's: 3 on edge 0-1
  testing_mesh::writeGltf(d / "fin.gltf", {{"fin", fin}}, false);
  expectError(d / "fin.gltf", "not manifold: 1 edge(s) shared by more than two triangles");

  Soup noUv = good;
  noUv.uv.clear();
  testing_mesh::writeObj(d / "nouv.obj", {{"n", noUv}});
  testing_mesh::writeGltf(d / "nouv.glb", {{"n", noUv}}, true);
  expectError(d / "nouv.obj", "no texture coordinates");
  expectError(d / "nouv.glb", "no texture coordinates");

  // Contents that are not what the extension says.
  testing_mesh::writeObj(d / "obj-as.glb", {{"p", good}});
  expectError(d / "obj-as.glb", "not a glTF binary file");
  testing_mesh::writeObj(d / "obj-as.gltf", {{"p", good}});
  expectError(d / "obj-as.gltf", "not a glTF file");
  testing_mesh::writeGltf(d / "glb-as.obj", {{"p", good}}, true);
  expectError(d / "glb-as.obj", "not an OBJ file");
  { std::ofstream(d / "text.obj") << "this is a note, not a mesh\n"; }
  expectError(d / "text.obj", "not an OBJ file");
  { std::ofstream(d / "broken.gltf") << "{\"asset\": {\"version\": \"2.0\"}, \"meshes\": ["; }
  expectError(d / "broken.gltf", "not a readable glTF file");
  { std::ofstream(d / "pastend.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 9/1\n"; }
  expectError(d / "pastend.obj", "past the file's 3 v");
  expectError(d / "mesh.fbx", "unknown mesh format '.fbx'");
  expectError(d / "missing.obj", "no such file");

  // Over the size limit: refused from its size, before it is read.
  testing_mesh::writeObj(d / "big.obj", {{"p", good}});
  render::MeshFileLimits small;
  small.maxBytes = 64;
  expectError(d / "big.obj", "over the limit of 64 (MDFBAKE_MAX_MESH_BYTES", "", small);
  EXPECT_EQ(errorOf(d / "big.obj"), "");  // and read under the default limit
  fs::remove_all(d);
}

// An OBJ's numbers are read strictly, each refusal naming the file and the line:
// tinyobjloader alone reads "nan", "inf", an overflowed number or any text as a value,
// and a face index past 64 bits as a wrapped one.
TEST(MeshFile, ObjNumbersAreReadStrictlyAndRefusedByTheirLine) {
  const fs::path d = tempDir("objnumbers");
  const std::vector<std::string> good = {"v 0 0 0", "v 1 0 0", "v 0 1 0",  "vt 0 0",
                                         "vt 1 0",  "vt 0 1",  "vn 0 0 1", "f 1/1/1 2/2/1 3/3/1"};
  // The file with line `line` (1-based) replaced by `text`, lines ending in `eol`.
  const auto write = [&](size_t line, const std::string& text, const std::string& eol = "\n") {
    std::ofstream f(d / "m.obj", std::ios::binary);
    for (size_t i = 0; i < good.size(); ++i) f << (i + 1 == line ? text : good[i]) << eol;
    return d / "m.obj";
  };
  const std::tuple<size_t, std::string, std::string> refused[] = {
      {2, "v nan 0 0", "line 2: v \"nan\" is not a finite number"},
      {2, "v 1 inf 0", "line 2: v \"inf\" is not a finite number"},
      {2, "v 1 0 -infinity", "line 2: v \"-infinity\" is not a finite number"},
      {2, "v 1e39 0 0", "line 2: v \"1e39\" overflows a 32-bit float"},
      {2, "v 1e999 0 0", "line 2: v \"1e999\" overflows a 32-bit float"},
      {2, "v 1x 0 0", "line 2: v \"1x\" is not a number"},
      {2, "v 0x10 0 0", "line 2: v \"0x10\" is not a number"},
      {2, "v 1 0", "line 2: 2 numbers; v takes x y z"},
      {5, "vt nan 0", "line 5: vt \"nan\" is not a finite number"},
      {7, "vn 0 0 1e40", "line 7: vn \"1e40\" overflows a 32-bit float"},
      {8, "f 1/1/1 2/2/1 9223372036854775808/3/1",
       "line 8: f \"9223372036854775808/3/1\": v index \"9223372036854775808\" overflows a "
       "64-bit integer"},
      {8, "f 1/1/1 2/2/1 3/-18446744073709551617/1",
       "vt index \"-18446744073709551617\" overflows"},
      {8, "f 1/1/1 2/2/1 9223372036854775807/3/1",
       "line 8: f refers to v 9223372036854775807, past the file's 3 v"},
      {8, "f 1/1/1 2/2/1 3/3/2", "line 8: f refers to vn 2, past the file's 1 vn"},
      {8, "f 1/1/1 2/2/1 0/3/1", "line 8: f \"0/3/1\": v index 0"},
      {8, "f 1/1/1 2/2/1 -4/3/1", "line 8: f \"-4/3/1\": v -4 counts back past the 3 v"},
      {8, "f 1/1/1 2/2/1 3/x/1", "line 8: f \"3/x/1\": vt index \"x\" is not an integer"},
      {8, "f 1/1/1 2/2/1 3/", "line 8: f \"3/\" is not a corner"},
      {8, "f 1/1/1 2/2/1 3/3/1/1", "more than v/vt/vn"},
      {8, "f 1/1/1 2/2/1", "line 8: f has 2 corner(s)"},
  };
  for (const auto& [line, text, what] : refused) {
    expectError(write(line, text), what);
    expectError(write(line, text, "\r\n"), what);  // the same line with CRLF endings
  }
  // Read as they are written: a '+', an underflow to 0, a trailing comment, CR endings,
  // indices counting back.
  for (const auto& [line, text] : std::vector<std::pair<size_t, std::string>>{
           {1, "v +0 1e-60 -0"}, {2, "v 1.0 0 0 # right"}, {8, "f -3/-3/-1 -2/-2/-1 -1/-1/-1"}}) {
    EXPECT_EQ(errorOf(write(line, text)), "") << text;
    EXPECT_EQ(errorOf(write(line, text, "\r")), "") << text;
  }
  EXPECT_FLOAT_EQ(render::loadMeshFile(write(2, "v 0.5e1 0 0")).mesh.vertices[F], 5.0f);

  // Past the reader's first chunk (64 KiB) and many more: a 9-byte comment, then 8-byte vt
  // lines put the "\r\n" of vt line 8191 across byte 65536; the bad line is named exactly.
  {
    std::ofstream f(d / "long.obj", std::ios::binary);
    f << "# abcde\r\n";
    for (int i = 0; i < 160000; ++i) f << "vt 0 0\r\n";
    for (const std::string& line : good) f << (line == "v 1 0 0" ? "v 1 nan 0" : line) << "\r\n";
  }
  expectError(d / "long.obj", "long.obj: line 160003: v \"nan\" is not a finite number");
  fs::remove_all(d);
}

// A .gltf's JSON rewritten by `edit`.
void editGltf(const fs::path& p, const std::function<void(nlohmann::json&)>& edit) {
  std::ifstream in(p);
  nlohmann::json j = nlohmann::json::parse(in);
  edit(j);
  std::ofstream(p) << j.dump();
}

TEST(MeshFile, GltfBuffersByUriAreReadBesideTheFileWithinTheLimit) {
  const fs::path d = tempDir("uri");
  const Soup s = testing_mesh::gridPlane(4, 4);
  testing_mesh::writeGltf(d / "plane.gltf", {{"plane", s}}, false, "plane data.bin");
  const fs::path bin = d / "plane data.bin";
  const uint64_t binBytes = fs::file_size(bin);
  const render::LoadedMesh m = render::loadMeshFile(d / "plane.gltf");
  EXPECT_EQ(m.mesh.vertexCount(), 25u);
  EXPECT_EQ(m.buffers, std::vector<fs::path>{bin});
  EXPECT_EQ(render::meshFileBuffers(d / "plane.gltf"), std::vector<fs::path>{bin});
  // Percent-encoded as tinygltf decodes it; an image URI out of the directory is not read.
  editGltf(d / "plane.gltf", [](nlohmann::json& j) {
    j["buffers"][0]["uri"] = "plane%20data.bin";
    j["images"] = {{{"uri", "../../../etc/passwd"}}};
  });
  EXPECT_EQ(render::loadMeshFile(d / "plane.gltf").buffers, std::vector<fs::path>{bin});

  // The limit: the .bin alone over it, then the .gltf and the .bin together.
  render::MeshFileLimits limits;
  limits.maxBytes = binBytes - 1;
  ASSERT_GT(limits.maxBytes, fs::file_size(d / "plane.gltf"));
  expectError(d / "plane.gltf",
              bin.string() + ": " + std::to_string(binBytes) + " bytes, over the limit of " +
                  std::to_string(binBytes - 1) + " (MDFBAKE_MAX_MESH_BYTES",
              "", limits);
  limits.maxBytes = binBytes + 10;
  ASSERT_LT(limits.maxBytes, fs::file_size(d / "plane.gltf") + binBytes);
  expectError(d / "plane.gltf", "pass the limit of " + std::to_string(binBytes + 10), "", limits);
  EXPECT_THROW(render::meshFileBuffers(d / "plane.gltf", limits), render::MeshFileError);
  limits.maxBytes = fs::file_size(d / "plane.gltf") + binBytes;
  EXPECT_EQ(errorOf(d / "plane.gltf", "", limits), "");

  // URIs that leave the directory, absolute, remote or missing: refused, saying why.
  const std::pair<std::string, std::string> refused[] = {
      {"../plane data.bin", "leaves the glTF's directory"},
      {"sub/../../x.bin", "leaves the glTF's directory"},
      {"%2E%2E/x.bin", "leaves the glTF's directory"},
      {bin.string(), "an absolute path is not read"},
      {"https://example.com/plane.bin", "https: URIs are not read"},
      {"file://" + bin.string(), "file: URIs are not read"},
      {"gone.bin", "no such file"}};
  for (const auto& [uri, what] : refused) {
    editGltf(d / "plane.gltf", [&](nlohmann::json& j) { j["buffers"][0]["uri"] = uri; });
    expectError(d / "plane.gltf", "buffer 0 \"" + uri + "\": " + what);
    try {
      render::meshFileBuffers(d / "plane.gltf");
      ADD_FAILURE() << uri << ": listed";
    } catch (const render::MeshFileError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  }
  // Embedded buffers, a .glb's binary chunk and OBJ: no files beside.
  testing_mesh::writeGltf(d / "embedded.gltf", {{"plane", s}}, false);
  testing_mesh::writeGltf(d / "plane.glb", {{"plane", s}}, true);
  testing_mesh::writeObj(d / "plane.obj", {{"plane", s}});
  for (const char* f : {"embedded.gltf", "plane.glb", "plane.obj"}) {
    EXPECT_TRUE(render::meshFileBuffers(d / f).empty()) << f;
    EXPECT_TRUE(render::loadMeshFile(d / f).buffers.empty()) << f;
  }
  fs::remove_all(d);
}

// The buffer URIs are found as nlohmann-json (tinygltf's parser) reads the JSON, without
// building it: escapes in keys and URIs decoded, strings that hold JSON-like text and
// end in escaped backslashes skipped whole, the last of a repeated key counted.
TEST(MeshFile, GltfBufferUrisAreFoundAsTinygltfReadsThem) {
  const fs::path d = tempDir("scan");
  testing_mesh::writeGltf(d / "plane.gltf", {{"plane", testing_mesh::gridPlane(2, 2)}}, false,
                          "p.bin");
  editGltf(d / "plane.gltf", [](nlohmann::json&) {});  // compact: {"accessors":...
  std::string text;
  {
    std::ifstream in(d / "plane.gltf");
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::string uri = "\"uri\":\"p.bin\"";
  ASSERT_NE(text.find(uri), std::string::npos);
  const auto with = [&](const std::string& front, const std::string& uriText) {
    std::string t = text;
    t.replace(t.find(uri), uri.size(), uriText);
    t.insert(1, front);
    std::ofstream(d / "plane.gltf") << t;
  };
  with(R"("extras":{"a":"\"buffers\":[{\"uri\":\"../x.bin\"}] ends \\","b":[1,{"c":"\\\""}]},)",
       uri);
  EXPECT_EQ(render::meshFileBuffers(d / "plane.gltf"), std::vector<fs::path>{d / "p.bin"});
  EXPECT_EQ(errorOf(d / "plane.gltf"), "");
  with("", R"("\u0075ri":"\u002E\u002E/p.bin")");
  expectError(d / "plane.gltf", "leaves the glTF's directory");
  with(R"("buffers":[{"uri":"../x.bin","byteLength":1}],)", uri);  // the later "buffers" counts
  EXPECT_EQ(render::meshFileBuffers(d / "plane.gltf"), std::vector<fs::path>{d / "p.bin"});
  with("", R"("uri":"../x.bin","uri":"p.bin")");
  EXPECT_EQ(render::meshFileBuffers(d / "plane.gltf"), std::vector<fs::path>{d / "p.bin"});
  std::ofstream(d / "plane.gltf") << text.substr(0, text.find(uri) + 8);
  expectError(d / "plane.gltf", "not a readable glTF file");
  std::ofstream(d / "plane.gltf") << "{\"a\":" + std::string(600, '[');
  expectError(d / "plane.gltf", "nested deeper than 512");
  fs::remove_all(d);
}

// Buffer views within their buffers and accessors within their views, by the lengths
// and counts the file states (counts near 2^64 included); a primitive list repeating one
// accessor is refused by the byte limit (its vertices or indices) before it takes memory.
TEST(MeshFile, GltfViewsAndAccessorsPastTheirBuffersAreRefused) {
  const fs::path d = tempDir("views");
  const fs::path p = d / "plane.gltf";
  const auto fresh = [&] {
    testing_mesh::writeGltf(p, {{"plane", testing_mesh::gridPlane(2, 2)}}, false);
  };
  fresh();
  nlohmann::json j;
  editGltf(p, [&](nlohmann::json& doc) { j = doc; });
  const uint64_t bufferBytes = j["buffers"][0]["byteLength"].get<uint64_t>();
  ASSERT_EQ(errorOf(p), "");
  const std::pair<std::function<void(nlohmann::json&)>, std::string> refused[] = {
      {[&](nlohmann::json& g) { g["bufferViews"][0]["byteLength"] = bufferBytes + 4; },
       "buffer view 0: " + std::to_string(bufferBytes + 4) + " bytes from byte 0 reach past the " +
           std::to_string(bufferBytes) + " bytes of buffer 0"},
      {[](nlohmann::json& g) { g["bufferViews"][1]["byteOffset"] = uint64_t(1) << 63; },
       "buffer view 1: "},
      {[](nlohmann::json& g) { g["bufferViews"][0]["buffer"] = 3; },
       "buffer view 0: buffer 3 is not one of the file's 1"},
      // 12 x 2^62 wraps to 0 in 64 bits.
      {[](nlohmann::json& g) { g["accessors"][0]["count"] = uint64_t(1) << 62; },
       "accessor 0: 4611686018427387904 elements of 12 bytes"},
      {[](nlohmann::json& g) { g["accessors"][1]["byteOffset"] = 1 << 20; }, "accessor 1: "},
      {[](nlohmann::json& g) { g["accessors"][2]["bufferView"] = 40; },
       "accessor 2: buffer view 40 is not one of the file's"},
  };
  for (const auto& [edit, what] : refused) {
    fresh();
    editGltf(p, edit);
    expectError(p, what);
  }
  // One primitive of 441 vertices 200 times over: more than a limit of the file's size
  // allows.
  testing_mesh::writeGltf(p, {{"plane", testing_mesh::gridPlane(20, 20)}}, false);
  editGltf(p, [](nlohmann::json& g) {
    const nlohmann::json prim = g["meshes"][0]["primitives"][0];
    for (int i = 0; i < 199; ++i) g["meshes"][0]["primitives"].push_back(prim);
  });
  render::MeshFileLimits limits;
  limits.maxBytes = fs::file_size(p) + 10;
  ASSERT_LT(limits.maxBytes, 441 * 200 * 3);
  expectError(p, "with the primitives before it, more than the", "", limits);
  fs::remove_all(d);
}

// Nodes form trees: a node that is its own child, a longer cycle, a child of two nodes or
// a child past the nodes refuses the file, naming the nodes.
TEST(MeshFile, GltfNodeGraphsThatAreNotTreesAreRefused) {
  const fs::path d = tempDir("nodes");
  const fs::path p = d / "three.gltf";
  const auto plane = testing_mesh::gridPlane(1, 1);
  const std::pair<std::vector<std::vector<int>>, std::string> refused[] = {
      {{{0}, {}, {}}, "node 0 (\"a\") is its own child"},
      {{{1}, {0}, {}},
       "node 0 (\"a\") is its own ancestor: node 0 (\"a\") -> node 1 (\"b\") -> "
       "node 0 (\"a\")"},
      {{{1}, {2}, {0}}, "is its own ancestor"},
      {{{1}, {}, {1}}, "node 1 (\"b\") is a child of both node 0 (\"a\") and node 2 (\"c\")"},
      {{{}, {7}, {}}, "node 1 (\"b\"): child 7 is not one of the file's 3 nodes"},
      {{{}, {-1}, {}}, "child -1 is not one of"},
  };
  for (const auto& [children, what] : refused) {
    testing_mesh::writeGltf(p, {{"a", plane}, {"b", plane}, {"c", plane}}, false);
    editGltf(p, [&](nlohmann::json& g) {
      for (size_t i = 0; i < 3; ++i)
        if (!children[i].empty()) g["nodes"][i]["children"] = children[i];
    });
    expectError(p, what, "a");
  }
  // A tree: the child's world transform is its parent's times its own.
  testing_mesh::writeGltf(p, {{"a", plane}, {"b", plane}, {"c", plane}}, false);
  editGltf(p, [](nlohmann::json& g) {
    g["nodes"][0]["children"] = {1};
    g["nodes"][1]["children"] = {2};
    g["nodes"][0]["translation"] = {0, 0, 1};
    g["nodes"][1]["translation"] = {0, 0, 2};
  });
  EXPECT_FLOAT_EQ(render::loadMeshFile(p, "c").mesh.vertices[2], 3.0f);
  fs::remove_all(d);
}

}  // namespace
