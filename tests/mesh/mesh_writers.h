// Small OBJ and glTF files written by the tests: a w x h grid plane (side 2, u along +x,
// v along +y, facing +z) and the bad cases made from it.
#pragma once

#include <tiny_gltf.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace testing_mesh {

struct Soup {
  std::vector<float> p, n, t, uv;  // 3, 3, 4, 2 per vertex; n, t, uv may be empty
  std::vector<uint32_t> idx;
};

inline Soup gridPlane(int w, int h, float z = 0) {
  Soup s;
  for (int r = 0; r <= h; ++r)
    for (int c = 0; c <= w; ++c) {
      const float u = float(c) / float(w), v = float(r) / float(h);
      s.p.insert(s.p.end(), {2 * u - 1, 2 * v - 1, z});
      s.n.insert(s.n.end(), {0, 0, 1});
      s.t.insert(s.t.end(), {1, 0, 0, 1});
      s.uv.insert(s.uv.end(), {u, v});
    }
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      const uint32_t a = uint32_t(r * (w + 1) + c), b = a + 1, d = a + uint32_t(w + 1), e = d + 1;
      s.idx.insert(s.idx.end(), {a, b, e, a, e, d});
    }
  return s;
}

// OBJ: one 'o' per soup, 1-based indices into shared v / vt / vn lists.
inline void writeObj(const std::filesystem::path& path,
                     const std::vector<std::pair<std::string, Soup>>& objects) {
  std::ofstream f(path);
  size_t base = 1;
  for (const auto& [name, s] : objects) {
    f << "o " << name << "\n";
    const size_t n = s.p.size() / 3;
    for (size_t i = 0; i < n; ++i)
      f << "v " << s.p[3 * i] << " " << s.p[3 * i + 1] << " " << s.p[3 * i + 2] << "\n";
    for (size_t i = 0; i < s.uv.size() / 2; ++i)
      f << "vt " << s.uv[2 * i] << " " << s.uv[2 * i + 1] << "\n";
    for (size_t i = 0; i < s.n.size() / 3; ++i)
      f << "vn " << s.n[3 * i] << " " << s.n[3 * i + 1] << " " << s.n[3 * i + 2] << "\n";
    for (size_t k = 0; k < s.idx.size(); k += 3) {
      f << "f";
      for (int j = 0; j < 3; ++j) {
        const size_t i = s.idx[k + size_t(j)] + base;
        f << " " << i;
        if (!s.uv.empty()) f << "/" << i;
        if (!s.n.empty()) f << (s.uv.empty() ? "//" : "/") << i;
      }
      f << "\n";
    }
    base += n;
  }
}

// glTF: one node and mesh per soup (TEXCOORD_0 with glTF's t = 1 - v), .gltf with the
// buffer embedded or .glb; with binUri, the buffer is the file binUri names (relative to
// the glTF, written there; the URI as given).
inline void writeGltf(const std::filesystem::path& path,
                      const std::vector<std::pair<std::string, Soup>>& objects, bool binary,
                      const std::string& binUri = "") {
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.buffers.resize(1);
  auto view = [&](const void* data, size_t bytes, int target) {
    std::vector<unsigned char>& b = m.buffers[0].data;
    while (b.size() % 4) b.push_back(0);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = b.size();
    v.byteLength = bytes;
    v.target = target;
    b.insert(b.end(), static_cast<const unsigned char*>(data),
             static_cast<const unsigned char*>(data) + bytes);
    m.bufferViews.push_back(v);
    return int(m.bufferViews.size() - 1);
  };
  auto accessor = [&](int viewIndex, int component, int type, size_t count) {
    tinygltf::Accessor a;
    a.bufferView = viewIndex;
    a.componentType = component;
    a.type = type;
    a.count = count;
    m.accessors.push_back(a);
    return int(m.accessors.size() - 1);
  };
  tinygltf::Scene scene;
  for (const auto& [name, s] : objects) {
    const size_t n = s.p.size() / 3;
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    tinygltf::Accessor pa;
    prim.attributes["POSITION"] =
        accessor(view(s.p.data(), s.p.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                 TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n);
    std::vector<double> lo(3, 1e30), hi(3, -1e30);
    for (size_t i = 0; i < n; ++i)
      for (int c = 0; c < 3; ++c) {
        lo[size_t(c)] = std::min(lo[size_t(c)], double(s.p[3 * i + size_t(c)]));
        hi[size_t(c)] = std::max(hi[size_t(c)], double(s.p[3 * i + size_t(c)]));
      }
    m.accessors.back().minValues = lo;
    m.accessors.back().maxValues = hi;
    if (!s.n.empty())
      prim.attributes["NORMAL"] =
          accessor(view(s.n.data(), s.n.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                   TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n);
    if (!s.t.empty())
      prim.attributes["TANGENT"] =
          accessor(view(s.t.data(), s.t.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                   TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, n);
    if (!s.uv.empty()) {
      std::vector<float> st(s.uv);
      for (size_t i = 1; i < st.size(); i += 2) st[i] = 1 - st[i];
      prim.attributes["TEXCOORD_0"] =
          accessor(view(st.data(), st.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                   TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, n);
    }
    prim.indices =
        accessor(view(s.idx.data(), s.idx.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                 TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, s.idx.size());
    tinygltf::Mesh mesh;
    mesh.name = name + "-mesh";
    mesh.primitives.push_back(prim);
    m.meshes.push_back(mesh);
    tinygltf::Node node;
    node.name = name;
    node.mesh = int(m.meshes.size() - 1);
    m.nodes.push_back(node);
    scene.nodes.push_back(int(m.nodes.size() - 1));
  }
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  m.buffers[0].uri = binUri;
  tinygltf::TinyGLTF writer;
  writer.WriteGltfSceneToFile(&m, path.string(), true, binUri.empty(), true, binary);
}

}  // namespace testing_mesh
