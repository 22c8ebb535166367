// glTF 2.0 writing through tinygltf (gltf_writer.h).
#include "meshio/gltf_writer.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace render {

namespace {

template <class T>
int addView(tinygltf::Model& m, const std::vector<T>& data, int target) {
  tinygltf::Buffer& b = m.buffers[0];
  tinygltf::BufferView v;
  v.buffer = 0;
  v.byteOffset = b.data.size();
  v.byteLength = data.size() * sizeof(T);
  v.target = target;
  const auto* bytes = reinterpret_cast<const unsigned char*>(data.data());
  b.data.insert(b.data.end(), bytes, bytes + v.byteLength);
  m.bufferViews.push_back(v);
  return int(m.bufferViews.size() - 1);
}

int addAccessor(tinygltf::Model& m, int view, int componentType, int type, size_t count,
                std::vector<double> min = {}, std::vector<double> max = {}) {
  tinygltf::Accessor a;
  a.bufferView = view;
  a.componentType = componentType;
  a.type = type;
  a.count = count;
  a.minValues = std::move(min);
  a.maxValues = std::move(max);
  m.accessors.push_back(a);
  return int(m.accessors.size() - 1);
}

// Positions, normals, tangents with the bitangent sign in w (MATH.md section 12), UVs
// tiled and flipped (glTF's t runs down the image).
tinygltf::Primitive addGeometry(tinygltf::Model& m, const GltfDocument& doc) {
  const Mesh& mesh = *doc.mesh;
  const size_t n = mesh.vertexCount();
  std::vector<float> pos(3 * n), nrm(3 * n), tan(4 * n), uv(2 * n);
  std::vector<double> lo(3, 1e300), hi(3, -1e300);
  for (size_t i = 0; i < n; ++i) {
    const float* v = &mesh.vertices[i * Mesh::kFloatsPerVertex];
    for (int c = 0; c < 3; ++c) {
      pos[3 * i + size_t(c)] = v[c];
      nrm[3 * i + size_t(c)] = v[3 + c];
      tan[4 * i + size_t(c)] = v[6 + c];
      lo[size_t(c)] = std::min(lo[size_t(c)], double(v[c]));
      hi[size_t(c)] = std::max(hi[size_t(c)], double(v[c]));
    }
    // glTF's TANGENT is unit; a node's scale leaves a file's own tangents longer or
    // shorter in the mesh. Unit ones are written as they are, bit for bit.
    const double len = std::sqrt(double(v[6]) * v[6] + double(v[7]) * v[7] + double(v[8]) * v[8]);
    if (std::abs(len - 1) > 1e-6 && len > 0)
      for (int c = 0; c < 3; ++c) tan[4 * i + size_t(c)] = float(v[6 + c] / len);
    tan[4 * i + 3] = v[Mesh::kSign];
    uv[2 * i] = float(double(v[Mesh::kUv]) * doc.tilingU);
    uv[2 * i + 1] = float(1 - double(v[Mesh::kUv + 1]) * doc.tilingV);
  }
  constexpr int kArray = TINYGLTF_TARGET_ARRAY_BUFFER, kFloat = TINYGLTF_COMPONENT_TYPE_FLOAT;
  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.attributes["POSITION"] =
      addAccessor(m, addView(m, pos, kArray), kFloat, TINYGLTF_TYPE_VEC3, n, lo, hi);
  prim.attributes["NORMAL"] =
      addAccessor(m, addView(m, nrm, kArray), kFloat, TINYGLTF_TYPE_VEC3, n);
  prim.attributes["TANGENT"] =
      addAccessor(m, addView(m, tan, kArray), kFloat, TINYGLTF_TYPE_VEC4, n);
  prim.attributes["TEXCOORD_0"] =
      addAccessor(m, addView(m, uv, kArray), kFloat, TINYGLTF_TYPE_VEC2, n);
  prim.indices =
      addAccessor(m, addView(m, mesh.indices, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                  TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, mesh.indices.size());
  prim.material = 0;
  return prim;
}

// The textures, repeated (the tile is periodic) and trilinear; a .glb's in its binary
// chunk.
void addTextures(tinygltf::Model& m, const GltfDocument& doc) {
  tinygltf::Sampler sampler;
  sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
  sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
  sampler.wrapS = sampler.wrapT = TINYGLTF_TEXTURE_WRAP_REPEAT;
  m.samplers.push_back(sampler);
  const size_t count = doc.anisotropy ? 3 : 2;
  for (size_t k = 0; k < count; ++k) {
    tinygltf::Image img;
    img.mimeType = "image/png";
    if (doc.embeddedTextures.empty()) {
      img.uri = doc.textureUris.at(k);
    } else {
      // A view of the binary chunk without a target; the buffer is padded back to 4
      // bytes for whatever follows (glTF 2.0 section 3.6.2.4, data alignment).
      img.bufferView = addView(m, doc.embeddedTextures.at(k), 0);
      tinygltf::Buffer& b = m.buffers[0];
      b.data.resize((b.data.size() + 3) & ~size_t(3), 0);
    }
    m.images.push_back(img);
    tinygltf::Texture t;
    t.source = int(m.images.size() - 1);
    t.sampler = 0;
    m.textures.push_back(t);
  }
}

tinygltf::Material material(const GltfDocument& doc) {
  tinygltf::Material mat;
  mat.name = doc.materialName;
  mat.pbrMetallicRoughness.baseColorFactor = {doc.baseColor[0], doc.baseColor[1], doc.baseColor[2],
                                              1.0};
  mat.pbrMetallicRoughness.metallicFactor = 1;
  mat.pbrMetallicRoughness.roughnessFactor = 1;
  mat.pbrMetallicRoughness.metallicRoughnessTexture.index = 1;
  mat.normalTexture.index = 0;
  if (doc.occlusion) mat.occlusionTexture.index = 1;  // ORM: R occlusion (glTF 2.0 section 3.9.3)
  if (doc.anisotropy) {
    tinygltf::Value::Object texture;
    texture["index"] = tinygltf::Value(2);
    tinygltf::Value::Object aniso;
    aniso["anisotropyStrength"] = tinygltf::Value(1.0);
    aniso["anisotropyRotation"] = tinygltf::Value(doc.anisotropyRotation);
    aniso["anisotropyTexture"] = tinygltf::Value(texture);
    mat.extensions["KHR_materials_anisotropy"] = tinygltf::Value(aniso);
  }
  return mat;
}

}  // namespace

std::string gltfBytes(const GltfDocument& doc, bool binary) {
  if (!doc.mesh) throw std::invalid_argument("gltfBytes: a document without a mesh");
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = doc.generator;
  m.buffers.emplace_back();

  tinygltf::Mesh gmesh;
  gmesh.name = doc.meshName;
  gmesh.primitives.push_back(addGeometry(m, doc));
  m.meshes.push_back(gmesh);
  addTextures(m, doc);
  m.materials.push_back(material(doc));
  if (doc.anisotropy) m.extensionsUsed.push_back("KHR_materials_anisotropy");

  tinygltf::Node shape;
  shape.name = doc.meshName;
  shape.mesh = 0;
  if (doc.rotation)
    shape.rotation = {(*doc.rotation)[0], (*doc.rotation)[1], (*doc.rotation)[2],
                      (*doc.rotation)[3]};
  m.nodes.push_back(shape);

  tinygltf::Camera cam;
  cam.type = "perspective";
  cam.perspective.yfov = doc.yfov;
  cam.perspective.aspectRatio = 1;
  cam.perspective.znear = 0.01;
  cam.perspective.zfar = 1000;
  m.cameras.push_back(cam);
  tinygltf::Node camera;
  camera.name = "camera";
  camera.camera = 0;
  camera.translation = {doc.cameraTranslation.begin(), doc.cameraTranslation.end()};
  camera.rotation = {doc.cameraRotation.begin(), doc.cameraRotation.end()};
  m.nodes.push_back(camera);

  tinygltf::Scene sc;
  sc.name = doc.sceneName;
  sc.nodes = {0, 1};
  m.scenes.push_back(sc);
  m.defaultScene = 0;

  tinygltf::TinyGLTF writer;
  // The images are written by the caller: tinygltf only names them.
  writer.SetImageWriter([](const std::string*, const std::string*, const tinygltf::Image*, bool,
                           std::string*, void*) { return false; },
                        nullptr);
  std::ostringstream out;
  if (!writer.WriteGltfSceneToStream(&m, out, !binary, binary))
    throw std::runtime_error("tinygltf cannot serialise the document");
  return out.str();
}

}  // namespace render
