// Meshes from files (mesh_file.h): OBJ through tinyobjloader, glTF 2.0 through tinygltf,
// both into one RawMesh that is checked, completed (normals, tangents) and packed.
#include "meshio/mesh_file.h"

#include "geom/mesh_tangents.h"

#include <fmt/format.h>
#include <tiny_gltf.h>
#include <tiny_obj_loader.h>
#include <nlohmann/json.hpp>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <array>
#include <cctype>
#include <cfloat>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace render {

namespace {

// What a file gives, before the checks: per vertex position, normal (optional), tangent
// with bitangent sign (optional) and uv in MATH.md section 1's (u, v).
struct RawMesh {
  std::vector<glm::vec3> p, n;
  std::vector<glm::vec4> t;
  std::vector<glm::vec2> uv;
  std::vector<uint32_t> idx;
  bool hasNormals = true, hasTangents = true, hasUvs = true;
  std::string name;
  std::vector<std::filesystem::path> buffers;  // glTF buffers read by URI
};

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what) {
  throw MeshFileError(fmt::format("{}: {}", path.string(), what));
}

std::string nameList(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "\"" : ", \"") + n + "\"";
  return s;
}

// The first bytes of the file, to tell its format before a parser sees it.
std::string head(const std::filesystem::path& path, size_t n) {
  std::ifstream in(path, std::ios::binary);
  std::string s(n, '\0');
  in.read(s.data(), std::streamsize(n));
  s.resize(size_t(in.gcount()));
  return s;
}

// ---- OBJ ----

// A token of the file for a message: quoted, cut to 40 bytes, control bytes as '?'.
std::string quoted(std::string_view token) {
  std::string s = "\"";
  for (const char c : token.substr(0, 40)) s += static_cast<unsigned char>(c) < 0x20 ? '?' : c;
  return s + (token.size() > 40 ? "...\"" : "\"");
}

// The numbers and face references of an OBJ's v, vt, vn and f lines checked as
// tinyobjloader will read them, each refusal naming its line: tinyobjloader reads "nan",
// "inf", a number past a float's range or any text as a value (0, inf, nan) and a face
// index past a 64-bit integer as a wrapped one, without a word. Lines end as there ('\n',
// "\r\n" or '\r'); a '#' starts a comment; lines of other kinds are left to it.
class ObjTextCheck {
 public:
  explicit ObjTextCheck(const std::filesystem::path& path) : path_(path) {}

  // The next lines of the file: whole lines, the last one ended (but at the file's end),
  // a "\r\n" never split between two calls.
  void lines(std::string_view text) {
    size_t at = 0;
    while (at < text.size()) {
      size_t end = at;
      while (end < text.size() && text[end] != '\n' && text[end] != '\r') ++end;
      ++line_;
      checkLine(text.substr(at, end - at));
      at = end + (end + 1 < text.size() && text[end] == '\r' && text[end + 1] == '\n' ? 2 : 1);
    }
  }

  // After the last line: positive indices may point forward (tinyobjloader allows it).
  void finish() const {
    for (const Kind& k : kinds_)
      if (k.maxIndex > k.count)
        bad(k.maxLine, fmt::format("f refers to {} {}, past the file's {} {}", k.name, k.maxIndex,
                                   k.count, k.name));
  }

 private:
  struct Kind {
    const char* name;
    int64_t count = 0, maxIndex = 0;
    size_t maxLine = 0;
  };

  [[noreturn]] void bad(size_t line, const std::string& what) const {
    fail(path_, fmt::format("line {}: {}", line, what));
  }

  // The line's words into words_: separated by spaces and tabs, up to a '#'.
  void split(std::string_view line) {
    words_.clear();
    const char* p = line.data();
    const char* const end = p + line.size();
    for (;;) {
      while (p < end && (*p == ' ' || *p == '\t')) ++p;
      if (p == end || *p == '#') return;
      const char* const word = p;
      while (p < end && *p != ' ' && *p != '\t' && *p != '#') ++p;
      words_.emplace_back(word, size_t(p - word));
    }
  }

  void checkLine(std::string_view line) {
    split(line);
    const std::vector<std::string_view>& w = words_;
    if (w.empty()) return;
    if (w[0] == "v") {
      numbers(w, 3, 7, "v takes x y z, then w or r g b");
      ++kinds_[0].count;
    } else if (w[0] == "vt") {
      numbers(w, 1, 3, "vt takes u, then v and w");
      ++kinds_[1].count;
    } else if (w[0] == "vn") {
      numbers(w, 3, 3, "vn takes x y z");
      ++kinds_[2].count;
    } else if (w[0] == "f") {
      if (w.size() < 4)
        bad(line_, fmt::format("f has {} corner(s); a face has at least 3", w.size() - 1));
      for (size_t i = 1; i < w.size(); ++i) corner(w[i]);
    }
  }

  // Words 1.. of `w`, from `least` to `most` of them, each a finite 32-bit float.
  void numbers(const std::vector<std::string_view>& w, size_t least, size_t most,
               const char* usage) const {
    const size_t n = w.size() - 1;
    if (n < least || n > most) bad(line_, fmt::format("{} numbers; {}", n, usage));
    for (size_t i = 1; i < w.size(); ++i) {
      std::string_view t = w[i];
      if (t.size() > 1 && t[0] == '+' && t[1] != '-') t.remove_prefix(1);
      double v = 0;
      const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
      if (end != t.data() + t.size() || (ec != std::errc() && ec != std::errc::result_out_of_range))
        bad(line_, fmt::format("{} {} is not a number", w[0], quoted(w[i])));
      // Out of range: an overflow, or an underflow that reads as 0 as tinyobjloader reads it.
      const bool overflow = ec == std::errc::result_out_of_range
                                ? std::abs(std::strtod(std::string(t).c_str(), nullptr)) > 1
                                : std::isfinite(v) && std::abs(v) > FLT_MAX;
      if (overflow) bad(line_, fmt::format("{} {} overflows a 32-bit float", w[0], quoted(w[i])));
      if (ec == std::errc() && !std::isfinite(v))
        bad(line_, fmt::format("{} {} is not a finite number", w[0], quoted(w[i])));
    }
  }

  // One corner of a face: v, v/vt, v//vn or v/vt/vn, each a 1-based index or a negative
  // one counting back from the last of its kind read so far.
  void corner(std::string_view word) {
    std::array<std::string_view, 3> part{};
    size_t parts = 0;
    for (size_t at = 0;; ++parts) {
      const size_t slash = word.find('/', at);
      if (parts == 3) bad(line_, fmt::format("f {}: more than v/vt/vn", quoted(word)));
      part[parts] = word.substr(at, slash == std::string_view::npos ? slash : slash - at);
      if (slash == std::string_view::npos) break;
      at = slash + 1;
    }
    ++parts;
    const bool shape = !part[0].empty() && (parts < 2 || !part[1].empty() || parts == 3) &&
                       (parts < 3 || !part[2].empty());
    if (!shape)
      bad(line_, fmt::format("f {} is not a corner (v, v/vt, v//vn or v/vt/vn)", quoted(word)));
    for (size_t i = 0; i < parts; ++i)
      if (!part[i].empty()) index(word, part[i], kinds_[i]);
  }

  void index(std::string_view word, std::string_view t, Kind& kind) {
    if (t.size() > 1 && t[0] == '+' && t[1] != '-') t.remove_prefix(1);
    int64_t i = 0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), i);
    if (ec == std::errc::result_out_of_range)
      bad(line_, fmt::format("f {}: {} index {} overflows a 64-bit integer", quoted(word),
                             kind.name, quoted(t)));
    if (ec != std::errc() || end != t.data() + t.size())
      bad(line_,
          fmt::format("f {}: {} index {} is not an integer", quoted(word), kind.name, quoted(t)));
    if (i == 0)
      bad(line_, fmt::format("f {}: {} index 0 (OBJ counts from 1, or back from -1)", quoted(word),
                             kind.name));
    if (i < 0 && -i > kind.count)
      bad(line_, fmt::format("f {}: {} {} counts back past the {} {} before it", quoted(word),
                             kind.name, i, kind.count, kind.name));
    if (i > kind.maxIndex) {
      kind.maxIndex = i;
      kind.maxLine = line_;
    }
  }

  std::filesystem::path path_;
  size_t line_ = 0;
  std::vector<std::string_view> words_;
  std::array<Kind, 3> kinds_{{{"v"}, {"vt"}, {"vn"}}};
};

// An OBJ file for tinyobjloader, read in chunks whose whole lines are checked
// (ObjTextCheck) before it sees them: the text checked is the text parsed, one read of
// the file, and a refusal (MeshFileError, from underflow) stops the parse at its line.
class CheckedObjFile : public std::streambuf {
 public:
  CheckedObjFile(const std::filesystem::path& path, uint64_t bytes)
      : path_(path), bytes_(bytes), in_(path, std::ios::binary), check_(path), buf_(1 << 16) {}
  const ObjTextCheck& check() const { return check_; }

 protected:
  int_type underflow() override {
    if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
    // What was handed out is dropped; a line not yet ended goes to the front.
    std::memmove(buf_.data(), buf_.data() + given_, have_ - given_);
    have_ -= given_;
    given_ = 0;
    for (;;) {
      if (have_ == buf_.size()) buf_.resize(2 * buf_.size());  // a line longer than a chunk
      in_.read(buf_.data() + have_, std::streamsize(buf_.size() - have_));
      const size_t got = size_t(in_.gcount());
      const std::string_view fresh(buf_.data() + have_, got);
      if (read_ == 0 && (fresh.rfind("glTF", 0) == 0))
        fail(path_, "not an OBJ file (binary data; an OBJ is text of v, vt, vn and f lines)");
      if (fresh.find('\0') != std::string_view::npos)
        fail(path_, "not an OBJ file (binary data; an OBJ is text of v, vt, vn and f lines)");
      read_ += got;
      have_ += got;
      if (read_ > bytes_) fail(path_, "changed size while it was read");
      const bool end = got == 0;
      // Up to the last line end, a '\r' at the very end held back (a "\r\n" may follow).
      size_t whole = have_;
      if (!end) {
        while (whole > 0 && buf_[whole - 1] != '\n' && !(buf_[whole - 1] == '\r' && whole < have_))
          --whole;
        if (whole == 0) continue;
      }
      check_.lines(std::string_view(buf_.data(), whole));
      given_ = whole;
      setg(buf_.data(), buf_.data(), buf_.data() + whole);
      return whole == 0 ? traits_type::eof() : traits_type::to_int_type(buf_[0]);
    }
  }

 private:
  std::filesystem::path path_;
  uint64_t bytes_, read_ = 0;
  std::ifstream in_;
  ObjTextCheck check_;
  std::vector<char> buf_;
  size_t have_ = 0, given_ = 0;
};

RawMesh readObj(const std::filesystem::path& path, const std::string& name, uint64_t bytes) {
  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> materials;
  std::string warn, err;
  // Materials are not read (the scene gives the material): no material reader. A check's
  // refusal from the stream's buffer is passed on by the stream (badbit), not swallowed.
  CheckedObjFile file(path, bytes);
  std::istream in(&file);
  in.exceptions(std::ios::badbit);
  if (!tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, &in, nullptr, true))
    fail(path, "not a readable OBJ file: " + err);
  file.check().finish();
  if (attrib.vertices.empty()) fail(path, "not an OBJ file (no vertex 'v' lines)");
  std::vector<std::string> names;
  for (const tinyobj::shape_t& s : shapes)
    if (!s.mesh.indices.empty()) names.push_back(s.name);
  const tinyobj::shape_t* pick = nullptr;
  for (const tinyobj::shape_t& s : shapes)
    if (!s.mesh.indices.empty() && (name.empty() || s.name == name)) {
      if (pick)
        fail(path, name.empty() ? fmt::format("holds several objects ({}): give geometry.node",
                                              nameList(names))
                                : fmt::format("several objects are named \"{}\"", name));
      pick = &s;
    }
  if (!pick) {
    if (names.empty()) fail(path, "no faces ('f' lines)");
    fail(path,
         fmt::format("no object or group named \"{}\" (there are: {})", name, nameList(names)));
  }
  RawMesh r;
  r.name = pick->name;
  struct Key {
    int v, n, t;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    size_t operator()(const Key& k) const {
      return std::hash<uint64_t>()((uint64_t(uint32_t(k.v)) << 32) ^
                                   (uint64_t(uint32_t(k.n)) << 16) ^ uint64_t(uint32_t(k.t)));
    }
  };
  std::unordered_map<Key, uint32_t, KeyHash> vertexOf;
  vertexOf.reserve(pick->mesh.indices.size());
  r.hasTangents = false;
  const size_t nv = attrib.vertices.size() / 3, nn = attrib.normals.size() / 3,
               nt = attrib.texcoords.size() / 2;
  for (const tinyobj::index_t& i : pick->mesh.indices) {
    if (i.vertex_index < 0 || size_t(i.vertex_index) >= nv ||
        (i.normal_index >= 0 && size_t(i.normal_index) >= nn) ||
        (i.texcoord_index >= 0 && size_t(i.texcoord_index) >= nt))
      fail(path, fmt::format("a face of \"{}\" refers to v/vt/vn {}/{}/{} (1-based) past the "
                             "file's {} v, {} vt, {} vn",
                             pick->name, i.vertex_index + 1, i.texcoord_index + 1,
                             i.normal_index + 1, nv, nt, nn));
    if (i.texcoord_index < 0) r.hasUvs = false;
    if (i.normal_index < 0) r.hasNormals = false;
    const Key k{i.vertex_index, i.normal_index, i.texcoord_index};
    auto [it, added] = vertexOf.try_emplace(k, uint32_t(r.p.size()));
    if (added) {
      const float* p = &attrib.vertices[3 * size_t(i.vertex_index)];
      r.p.emplace_back(p[0], p[1], p[2]);
      if (i.normal_index >= 0) {
        const float* n = &attrib.normals[3 * size_t(i.normal_index)];
        r.n.emplace_back(n[0], n[1], n[2]);
      } else {
        r.n.emplace_back(0.0f);
      }
      if (i.texcoord_index >= 0) {
        const float* t = &attrib.texcoords[2 * size_t(i.texcoord_index)];
        r.uv.emplace_back(t[0], t[1]);  // OBJ's vt is (u, v) with v up
      } else {
        r.uv.emplace_back(0.0f);
      }
    }
    r.idx.push_back(it->second);
  }
  r.t.assign(r.p.size(), glm::vec4(0.0f));
  return r;
}

// ---- glTF ----

// Whether `count` elements of `elem` bytes, `stride` apart from byte `offset`, lie within
// `length` bytes, in 64 bits without overflow (the counts are the file's).
bool fits(uint64_t offset, uint64_t stride, uint64_t count, uint64_t elem, uint64_t length) {
  if (offset > length) return false;
  if (count == 0) return true;
  if (elem > length - offset) return false;
  return stride > 0 && count - 1 <= (length - offset - elem) / stride;
}

// The bytes of one element of accessor `a`, 0 for an unknown component type or type.
uint64_t elementBytes(const tinygltf::Accessor& a) {
  const int size = tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType)),
            comps = tinygltf::GetNumComponentsInType(uint32_t(a.type));
  return size > 0 && comps > 0 ? uint64_t(size) * uint64_t(comps) : 0;
}

// Every buffer view within its buffer and every accessor within its view, by the
// offsets, lengths, strides and counts the file states (glTF 2.0 sections 3.6.2 and
// 3.6.2.4): tinygltf checks a stride (4 to 252, a multiple of 4) but loads these
// unchecked, and a view or accessor past the bytes read would have the mesh read memory
// that is not the file's.
void checkGltfViews(const std::filesystem::path& path, const tinygltf::Model& m) {
  for (size_t i = 0; i < m.bufferViews.size(); ++i) {
    const tinygltf::BufferView& v = m.bufferViews[i];
    if (v.buffer < 0 || size_t(v.buffer) >= m.buffers.size())
      fail(path, fmt::format("buffer view {}: buffer {} is not one of the file's {}", i, v.buffer,
                             m.buffers.size()));
    const uint64_t have = m.buffers[size_t(v.buffer)].data.size();
    if (!fits(v.byteOffset, 1, v.byteLength, 1, have))
      fail(path, fmt::format("buffer view {}: {} bytes from byte {} reach past the {} bytes of "
                             "buffer {}",
                             i, v.byteLength, v.byteOffset, have, v.buffer));
  }
  for (size_t i = 0; i < m.accessors.size(); ++i) {
    const tinygltf::Accessor& a = m.accessors[i];
    if (a.bufferView < 0) continue;  // zeros, or sparse: refused where a mesh reads it
    if (size_t(a.bufferView) >= m.bufferViews.size())
      fail(path, fmt::format("accessor {}: buffer view {} is not one of the file's {}", i,
                             a.bufferView, m.bufferViews.size()));
    const tinygltf::BufferView& v = m.bufferViews[size_t(a.bufferView)];
    const uint64_t elem = elementBytes(a);
    if (elem == 0)
      fail(path, fmt::format("accessor {}: component type {} or type {} is not glTF's", i,
                             a.componentType, a.type));
    if (!fits(a.byteOffset, v.byteStride ? v.byteStride : elem, a.count, elem, v.byteLength))
      fail(path, fmt::format("accessor {}: {} elements of {} bytes, {} apart from byte {}, reach "
                             "past the {} bytes of buffer view {}",
                             i, a.count, elem, v.byteStride ? v.byteStride : elem, a.byteOffset,
                             v.byteLength, a.bufferView));
  }
}

// The parent of each node, checked: glTF's nodes form disjoint trees (glTF 2.0 section
// 3.5.3), and a child index past the nodes, a node that is the child of two, or a cycle
// (a node its own child or ancestor) refuses the file, whose world transforms walk up
// the parents.
std::vector<int> gltfParents(const std::filesystem::path& path, const tinygltf::Model& m) {
  const auto label = [&](size_t i) {
    return m.nodes[i].name.empty() ? fmt::format("node {}", i)
                                   : fmt::format("node {} (\"{}\")", i, m.nodes[i].name);
  };
  std::vector<int> parent(m.nodes.size(), -1);
  for (size_t i = 0; i < m.nodes.size(); ++i)
    for (const int c : m.nodes[i].children) {
      if (c < 0 || size_t(c) >= m.nodes.size())
        fail(path, fmt::format("{}: child {} is not one of the file's {} nodes", label(i), c,
                               m.nodes.size()));
      if (size_t(c) == i) fail(path, fmt::format("{} is its own child", label(i)));
      if (parent[size_t(c)] >= 0)
        fail(path, fmt::format("{} is a child of both {} and {} (glTF's nodes form trees)",
                               label(size_t(c)), label(size_t(parent[size_t(c)])), label(i)));
      parent[size_t(c)] = int(i);
    }
  // One parent each: a cycle is a walk up the parents that comes back. 0 unseen, 1 on
  // the walk from the node that started it, 2 leads to a root.
  std::vector<uint8_t> state(m.nodes.size(), 0);
  for (size_t start = 0; start < m.nodes.size(); ++start) {
    int n = int(start);
    while (n >= 0 && state[size_t(n)] == 0) {
      state[size_t(n)] = 1;
      n = parent[size_t(n)];
    }
    if (n >= 0 && state[size_t(n)] == 1) {
      std::string cycle = label(size_t(n));
      for (int k = parent[size_t(n)]; k != n; k = parent[size_t(k)])
        cycle += " -> " + label(size_t(k));
      fail(path, fmt::format("{} is its own ancestor: {} -> {} (each a child of the next; "
                             "glTF's nodes form trees)",
                             label(size_t(n)), cycle, label(size_t(n))));
    }
    for (int k = int(start); k >= 0 && state[size_t(k)] == 1; k = parent[size_t(k)])
      state[size_t(k)] = 2;
  }
  return parent;
}

// Element `i` of accessor `a` as floats (float, or normalised unsigned byte / short);
// the accessor is within its view, and the view within its buffer (checkGltfViews).
class AccessorReader {
 public:
  AccessorReader(const tinygltf::Model& m, int index, int type, const std::filesystem::path& path,
                 const char* what)
      : path_(path), what_(what) {
    if (index < 0 || size_t(index) >= m.accessors.size())
      fail(path, fmt::format("{}: no such accessor", what));
    const tinygltf::Accessor& a = m.accessors[size_t(index)];
    if (a.sparse.isSparse) fail(path, fmt::format("{}: sparse accessors are not supported", what));
    if (a.type != type) fail(path, fmt::format("{}: accessor of the wrong type", what));
    if (a.bufferView < 0 || size_t(a.bufferView) >= m.bufferViews.size())
      fail(path, fmt::format("{}: accessor without a buffer view", what));
    const tinygltf::BufferView& v = m.bufferViews[size_t(a.bufferView)];
    const std::vector<unsigned char>& b = m.buffers[size_t(v.buffer)].data;
    component_ = a.componentType;
    const uint64_t elem = elementBytes(a);
    stride_ = v.byteStride ? v.byteStride : elem;
    count_ = a.count;
    if (!fits(v.byteOffset + a.byteOffset, stride_, count_, elem, b.size()))
      fail(path, fmt::format("{}: accessor reaches past its buffer", what));
    data_ = b.data() + v.byteOffset + a.byteOffset;
  }
  size_t count() const { return count_; }
  float get(size_t i, int c) const {
    const unsigned char* e = data_ + i * stride_;
    switch (component_) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT: {
        float f;
        std::memcpy(&f, e + 4 * size_t(c), 4);
        return f;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        return float(e[c]) / 255.0f;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        uint16_t s;
        std::memcpy(&s, e + 2 * size_t(c), 2);
        return float(s) / 65535.0f;
      }
      default:
        fail(path_, fmt::format("{}: component type {} is not float or normalised unsigned", what_,
                                component_));
    }
  }
  uint32_t index(size_t i) const {
    const unsigned char* e = data_ + i * stride_;
    switch (component_) {
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        return e[0];
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        uint16_t s;
        std::memcpy(&s, e, 2);
        return s;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
        uint32_t u;
        std::memcpy(&u, e, 4);
        return u;
      }
      default:
        fail(path_, fmt::format("{}: indices must be unsigned integers", what_));
    }
  }

 private:
  std::filesystem::path path_;
  const char* what_;
  const unsigned char* data_ = nullptr;
  size_t stride_ = 0, count_ = 0;
  int component_ = 0;
};

glm::mat4 localMatrix(const tinygltf::Node& n) {
  if (n.matrix.size() == 16) {
    glm::mat4 m;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) m[c][r] = float(n.matrix[size_t(4 * c + r)]);  // column-major
    return m;
  }
  glm::mat4 m(1.0f);
  if (n.translation.size() == 3)
    m = glm::translate(
        m, glm::vec3(float(n.translation[0]), float(n.translation[1]), float(n.translation[2])));
  if (n.rotation.size() == 4)
    m *= glm::mat4_cast(glm::quat(float(n.rotation[3]), float(n.rotation[0]), float(n.rotation[1]),
                                  float(n.rotation[2])));
  if (n.scale.size() == 3)
    m = glm::scale(m, glm::vec3(float(n.scale[0]), float(n.scale[1]), float(n.scale[2])));
  return m;
}

bool noImages(tinygltf::Image*, const int, std::string*, std::string*, int, int,
              const unsigned char*, int, void*) {
  return true;  // textures are not needed: the scene gives the material
}

// ---- glTF buffers by URI ----

void checkGltfHead(const std::filesystem::path& path, bool binary) {
  const std::string start = head(path, 64);
  if (binary && start.rfind("glTF", 0) != 0)
    fail(path, "not a glTF binary file (.glb files start with \"glTF\")");
  if (!binary) {
    const size_t first = start.find_first_not_of(" \t\r\n\xEF\xBB\xBF");
    if (first == std::string::npos || start[first] != '{')
      fail(path, "not a glTF file (.gltf files are JSON, starting with '{')");
  }
}

// A URI percent-decoded as tinygltf decodes it (dlib::urldecode, '+' a space), so that the
// path checked is the path it opens.
std::string decodeUri(const std::string& uri) {
  const auto hex = [](char c) {
    return c >= '0' && c <= '9'   ? c - '0'
           : c >= 'a' && c <= 'f' ? c - 'a' + 10
           : c >= 'A' && c <= 'F' ? c - 'A' + 10
                                  : 0;
  };
  std::string out;
  for (size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '+') {
      out += ' ';
    } else if (uri[i] == '%' && i + 2 < uri.size()) {
      out += char((hex(uri[i + 1]) << 4) | hex(uri[i + 2]));
      i += 2;
    } else {
      out += uri[i];
    }
  }
  return out;
}

// The glTF's JSON text: a .gltf whole (its size already checked), a .glb's first chunk.
std::string gltfJson(const std::filesystem::path& path, bool binary, uint64_t bytes) {
  std::ifstream in(path, std::ios::binary);
  std::string text;
  if (binary) {
    unsigned char h[20] = {};
    in.read(reinterpret_cast<char*>(h), 20);
    const auto u32 = [&](int at) {
      return uint32_t(h[at]) | uint32_t(h[at + 1]) << 8 | uint32_t(h[at + 2]) << 16 |
             uint32_t(h[at + 3]) << 24;
    };
    if (in.gcount() != 20 || u32(16) != 0x4E4F534Au)
      fail(path, "not a readable glTF binary file: no JSON chunk after its 12-byte header");
    if (uint64_t(u32(12)) > bytes - 20)
      fail(path, fmt::format("not a readable glTF binary file: its JSON chunk of {} bytes "
                             "reaches past the file's {} bytes",
                             u32(12), bytes));
    text.resize(u32(12));
  } else {
    text.resize(size_t(bytes));
  }
  in.read(text.data(), std::streamsize(text.size()));
  if (size_t(in.gcount()) != text.size())
    fail(path, "not a readable glTF file: shorter than its size");
  return text;
}

// The "uri" of each element of the top-level "buffers" array of a glTF's JSON (nullopt
// where there is none), parsed by nlohmann-json, the parser tinygltf uses, so that the
// URIs checked are the URIs it reads: escapes decoded, a repeated key counting its last
// value. Only "buffers" and its elements' "uri" are kept; a data: URI is kept as "data:".
// Nesting deeper than 512 is refused (tinygltf walks "extras" recursively).
std::vector<std::optional<std::string>> bufferUris(const std::filesystem::path& path,
                                                   const std::string& text) {
  using Json = nlohmann::json;
  constexpr int kMaxDepth = 512;
  struct TooDeep {};
  const Json::parser_callback_t keep = [](int depth, Json::parse_event_t event, Json& parsed) {
    if (depth > kMaxDepth) throw TooDeep{};
    if (event == Json::parse_event_t::key)  // depth 1: the document's keys; 3: a buffer's
      return depth == 1 ? parsed == "buffers" : depth != 3 || parsed == "uri";
    if (event == Json::parse_event_t::value && depth == 3 && parsed.is_string() &&
        parsed.get_ref<const std::string&>().rfind("data:", 0) == 0)
      parsed = "data:";
    return true;
  };
  Json doc;
  try {
    doc = Json::parse(text, keep);
  } catch (const TooDeep&) {
    fail(path, fmt::format("not a readable glTF file: nested deeper than {}", kMaxDepth));
  } catch (const Json::exception& e) {
    fail(path, std::string("not a readable glTF file: ") + e.what());
  }
  if (!doc.is_object()) fail(path, "not a readable glTF file: its JSON is not an object");
  std::vector<std::optional<std::string>> out;
  const auto buffers = doc.find("buffers");
  if (buffers == doc.end() || !buffers->is_array()) return out;
  for (const Json& b : *buffers) {
    const auto uri = b.is_object() ? b.find("uri") : b.end();
    out.push_back(b.is_object() && uri != b.end() && uri->is_string()
                      ? std::optional<std::string>(uri->get<std::string>())
                      : std::nullopt);
  }
  return out;
}

struct BufferFile {
  std::filesystem::path path;
  uint64_t bytes;
};

// The buffers of the glTF at `path` (of `bytes` bytes) that are files, checked: each URI
// relative and inside the glTF's directory, each file there, and the bytes read, the glTF's
// and every buffer's, within limits.maxBytes.
std::vector<BufferFile> bufferFiles(const std::filesystem::path& path, bool binary, uint64_t bytes,
                                    const MeshFileLimits& limits) {
  const std::string text = gltfJson(path, binary, bytes);
  const std::vector<std::optional<std::string>> uris = bufferUris(path, text);
  std::vector<BufferFile> out;
  uint64_t total = bytes;
  for (size_t i = 0; i < uris.size(); ++i) {
    if (!uris[i]) continue;  // a .glb's BIN chunk
    const std::string& uri = *uris[i];
    const auto bad = [&](const std::string& why) {
      fail(path, fmt::format("buffer {} \"{}\": {}", i, uri, why));
    };
    // RFC 3986: a scheme is a letter, then letters, digits, '+', '-' or '.', then ':'.
    const size_t colon = uri.find(':');
    const bool scheme =
        colon != std::string::npos && colon > 0 &&
        std::isalpha(static_cast<unsigned char>(uri[0])) &&
        std::all_of(uri.begin(), uri.begin() + long(colon), [](char c) {
          return std::isalnum(static_cast<unsigned char>(c)) || c == '+' || c == '-' || c == '.';
        });
    if (scheme) {
      std::string name = uri.substr(0, colon);
      std::transform(name.begin(), name.end(), name.begin(),
                     [](unsigned char c) { return char(std::tolower(c)); });
      if (name == "data") continue;  // inside the file, bounded by its size
      bad(
          fmt::format("{}: URIs are not read (a mesh reads only data: URIs and files beside "
                      "the glTF by relative paths, nothing from the network or from elsewhere "
                      "on disk)",
                      name));
    }
    const std::string decoded = decodeUri(uri);
    if (decoded.empty()) bad("an empty URI names no file");
    if (decoded.find('\0') != std::string::npos) bad("a NUL byte (%00) in a file name");
    const std::filesystem::path rel(decoded);
    if (rel.is_absolute() || decoded[0] == '/' || decoded[0] == '\\')
      bad("an absolute path is not read (glTF names its files relative to itself; an "
          "absolute one could read any file of the user's)");
    const std::filesystem::path normal = rel.lexically_normal();
    if (normal.empty() || *normal.begin() == "..")
      bad(
          fmt::format("leaves the glTF's directory {} ('..' is not read: glTF names its "
                      "files relative to itself, and one that climbs out of its directory "
                      "could read any file of the user's)",
                      path.parent_path().string()));
    const std::filesystem::path file = (path.parent_path() / normal).lexically_normal();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file, ec))
      bad(fmt::format("no such file {}", file.string()));
    const uint64_t size = std::filesystem::file_size(file, ec);
    if (ec) bad(fmt::format("{}: cannot read its size: {}", file.string(), ec.message()));
    if (size > limits.maxBytes)
      bad(fmt::format("{}: {} bytes, over the limit of {} (MDFBAKE_MAX_MESH_BYTES raises it)",
                      file.string(), size, limits.maxBytes));
    if (size > limits.maxBytes - total)
      bad(
          fmt::format("{}: {} bytes, which with the {} bytes of the glTF and its buffers "
                      "before it pass the limit of {} (MDFBAKE_MAX_MESH_BYTES, the bytes read "
                      "for a mesh, raises it)",
                      file.string(), size, total, limits.maxBytes));
    total += size;
    if (std::none_of(out.begin(), out.end(), [&](const BufferFile& f) { return f.path == file; }))
      out.push_back({file, size});
  }
  return out;
}

// tinygltf's file access for one load: only the files listed, each at most the size it had
// when checked; nothing expanded, nothing written.
struct AllowedFiles {
  std::map<std::string, uint64_t> bytes;  // absolute, lexically normal path -> its checked size
  static std::string key(const std::string& p) {
    return std::filesystem::absolute(p).lexically_normal().string();
  }
};
bool allowedExists(const std::string& p, void* user) {
  return static_cast<const AllowedFiles*>(user)->bytes.count(AllowedFiles::key(p)) > 0;
}
std::string noExpansion(const std::string& p, void*) {
  return p;
}
bool readAllowed(std::vector<unsigned char>* out, std::string* err, const std::string& p,
                 void* user) {
  const auto& allowed = static_cast<const AllowedFiles*>(user)->bytes;
  const auto it = allowed.find(AllowedFiles::key(p));
  if (it == allowed.end()) {
    if (err) *err += "not read (not a checked buffer of the glTF)";
    return false;
  }
  std::ifstream in(p, std::ios::binary);
  out->resize(size_t(it->second));
  in.read(reinterpret_cast<char*>(out->data()), std::streamsize(out->size()));
  if (!in || size_t(in.gcount()) != out->size() || in.peek() != std::ifstream::traits_type::eof()) {
    if (err) *err += "changed size while it was read";
    return false;
  }
  return true;
}
bool noWrite(std::string*, const std::string&, const std::vector<unsigned char>&, void*) {
  return false;
}

// ---- glTF: the mesh ----

RawMesh readGltf(const std::filesystem::path& path, const std::string& name, bool binary,
                 uint64_t bytes, const MeshFileLimits& limits) {
  checkGltfHead(path, binary);
  const std::vector<BufferFile> buffers = bufferFiles(path, binary, bytes, limits);
  AllowedFiles allowed;
  allowed.bytes[AllowedFiles::key(path.string())] = bytes;
  for (const BufferFile& b : buffers) allowed.bytes[AllowedFiles::key(b.path.string())] = b.bytes;
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(noImages, nullptr);
  loader.SetFsCallbacks({allowedExists, noExpansion, readAllowed, noWrite, &allowed});
  std::string err, warn;
  const bool ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, path.string())
                         : loader.LoadASCIIFromFile(&model, &err, &warn, path.string());
  if (!ok) fail(path, "not a readable glTF file: " + (err.empty() ? warn : err));

  // The candidates: every node with a mesh (its world transform), or the meshes themselves
  // where no node instances them.
  struct Candidate {
    int mesh;
    glm::mat4 world;
    std::string label, nodeName;
  };
  checkGltfViews(path, model);
  std::vector<Candidate> candidates;
  const std::vector<int> parent = gltfParents(path, model);
  for (size_t i = 0; i < model.nodes.size(); ++i) {
    const tinygltf::Node& n = model.nodes[i];
    if (n.mesh < 0 || size_t(n.mesh) >= model.meshes.size()) continue;
    glm::mat4 world = localMatrix(n);
    for (int p = parent[i]; p >= 0; p = parent[size_t(p)])
      world = localMatrix(model.nodes[size_t(p)]) * world;
    candidates.push_back(
        {n.mesh, world, n.name.empty() ? fmt::format("node {}", i) : n.name, n.name});
  }
  if (candidates.empty())
    for (size_t i = 0; i < model.meshes.size(); ++i)
      candidates.push_back(
          {int(i), glm::mat4(1.0f),
           model.meshes[i].name.empty() ? fmt::format("mesh {}", i) : model.meshes[i].name, ""});
  if (candidates.empty()) fail(path, "no meshes, so no faces");
  std::vector<std::string> labels;
  for (const Candidate& c : candidates) labels.push_back(c.label);
  const Candidate* pick = nullptr;
  for (const Candidate& c : candidates)
    if (name.empty() || c.nodeName == name || model.meshes[size_t(c.mesh)].name == name) {
      if (pick)
        fail(path, name.empty() ? fmt::format("holds several meshes ({}): give geometry.node",
                                              nameList(labels))
                                : fmt::format("several nodes match \"{}\" (there are: {})", name,
                                              nameList(labels)));
      pick = &c;
    }
  if (!pick)
    fail(path, fmt::format("no node or mesh named \"{}\" (there are: {})", name, nameList(labels)));

  RawMesh r;
  r.name = pick->label;
  for (const BufferFile& b : buffers) r.buffers.push_back(b.path);
  const glm::mat3 m3(pick->world), nm = glm::transpose(glm::inverse(m3));
  const bool mirror = glm::determinant(m3) < 0;
  const tinygltf::Mesh& mesh = model.meshes[size_t(pick->mesh)];
  for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
    const tinygltf::Primitive& prim = mesh.primitives[pi];
    if (prim.mode != -1 && prim.mode != TINYGLTF_MODE_TRIANGLES)
      fail(path, fmt::format("mesh \"{}\" primitive {}: mode {}; only triangles are read",
                             mesh.name, pi, prim.mode));
    auto attr = [&](const char* key) {
      auto it = prim.attributes.find(key);
      return it == prim.attributes.end() ? -1 : it->second;
    };
    if (attr("POSITION") < 0)
      fail(path, fmt::format("mesh \"{}\" primitive {}: no POSITION", mesh.name, pi));
    const AccessorReader pos(model, attr("POSITION"), TINYGLTF_TYPE_VEC3, path, "POSITION");
    const size_t base = r.p.size(), n = pos.count();
    // A vertex read takes at least 3 bytes of a buffer (a normalised byte vec3), an index
    // 1: a file within the byte limit is within these unless its primitives repeat an
    // accessor, whose copies are refused before they take memory.
    const uint64_t most = std::min<uint64_t>(limits.maxBytes / 3, UINT32_MAX);
    if (n > most - std::min<uint64_t>(base, most))
      fail(path, fmt::format("mesh \"{}\" primitive {}: {} vertices with the primitives before "
                             "it, more than the {} that the limit of {} bytes allows "
                             "(MDFBAKE_MAX_MESH_BYTES raises it)",
                             mesh.name, pi, base + n, most, limits.maxBytes));
    const bool hasN = attr("NORMAL") >= 0, hasT = hasN && attr("TANGENT") >= 0,
               hasUv = attr("TEXCOORD_0") >= 0;
    r.hasNormals &= hasN;
    r.hasTangents &= hasT;
    r.hasUvs &= hasUv;
    for (size_t i = 0; i < n; ++i)
      r.p.push_back(
          glm::vec3(pick->world * glm::vec4(pos.get(i, 0), pos.get(i, 1), pos.get(i, 2), 1.0f)));
    r.n.resize(base + n, glm::vec3(0.0f));
    r.t.resize(base + n, glm::vec4(0.0f));
    r.uv.resize(base + n, glm::vec2(0.0f));
    if (hasN) {
      const AccessorReader a(model, attr("NORMAL"), TINYGLTF_TYPE_VEC3, path, "NORMAL");
      if (a.count() != n) fail(path, "NORMAL and POSITION differ in count");
      for (size_t i = 0; i < n; ++i)
        r.n[base + i] = nm * glm::vec3(a.get(i, 0), a.get(i, 1), a.get(i, 2));
    }
    if (hasT) {
      const AccessorReader a(model, attr("TANGENT"), TINYGLTF_TYPE_VEC4, path, "TANGENT");
      if (a.count() != n) fail(path, "TANGENT and POSITION differ in count");
      // glTF's bitangent is w (n × t) towards +v (its image rows run down, t = 1 - v):
      // the sign of MATH.md section 12; a mirroring transform turns it.
      for (size_t i = 0; i < n; ++i)
        r.t[base + i] = glm::vec4(m3 * glm::vec3(a.get(i, 0), a.get(i, 1), a.get(i, 2)),
                                  (a.get(i, 3) < 0 ? -1.0f : 1.0f) * (mirror ? -1.0f : 1.0f));
    }
    if (hasUv) {
      const AccessorReader a(model, attr("TEXCOORD_0"), TINYGLTF_TYPE_VEC2, path, "TEXCOORD_0");
      if (a.count() != n) fail(path, "TEXCOORD_0 and POSITION differ in count");
      for (size_t i = 0; i < n; ++i) r.uv[base + i] = glm::vec2(a.get(i, 0), 1.0f - a.get(i, 1));
    }
    const size_t first = r.idx.size();
    if (prim.indices >= 0) {
      const AccessorReader a(model, prim.indices, TINYGLTF_TYPE_SCALAR, path, "indices");
      if (a.count() > limits.maxBytes - std::min<uint64_t>(first, limits.maxBytes))
        fail(path, fmt::format("mesh \"{}\" primitive {}: {} indices with the primitives before "
                               "it, more than the limit of {} bytes allows "
                               "(MDFBAKE_MAX_MESH_BYTES raises it)",
                               mesh.name, pi, first + a.count(), limits.maxBytes));
      if (a.count() % 3 != 0)
        fail(path, fmt::format("mesh \"{}\" primitive {}: {} indices, not triangles", mesh.name, pi,
                               a.count()));
      for (size_t i = 0; i < a.count(); ++i) {
        const uint32_t k = a.index(i);
        if (k >= n)
          fail(path, fmt::format("mesh \"{}\" primitive {}: index {} past its {} vertices",
                                 mesh.name, pi, k, n));
        r.idx.push_back(uint32_t(base) + k);
      }
    } else {
      if (n % 3 != 0)
        fail(path,
             fmt::format("mesh \"{}\" primitive {}: {} vertices, not triangles", mesh.name, pi, n));
      for (size_t i = 0; i < n; ++i) r.idx.push_back(uint32_t(base + i));
    }
    if (mirror)
      for (size_t f = first; f < r.idx.size(); f += 3) std::swap(r.idx[f + 1], r.idx[f + 2]);
  }
  return r;
}

// ---- checks and packing ----

// Vertex ids welded by exact position: the edges of the mesh as a surface.
std::vector<uint32_t> weldPositions(const std::vector<glm::vec3>& p) {
  struct Hash {
    size_t operator()(const std::array<uint32_t, 3>& k) const {
      return size_t(k[0]) * 0x9E3779B97F4A7C15ull ^ size_t(k[1]) * 0xC2B2AE3D27D4EB4Full ^
             size_t(k[2]);
    }
  };
  std::unordered_map<std::array<uint32_t, 3>, uint32_t, Hash> id;
  id.reserve(p.size());
  std::vector<uint32_t> out(p.size());
  for (size_t i = 0; i < p.size(); ++i) {
    std::array<uint32_t, 3> k;
    std::memcpy(k.data(), &p[i], 12);
    for (uint32_t& c : k)
      if (c == 0x80000000u) c = 0;  // -0 is 0
    out[i] = id.try_emplace(k, uint32_t(id.size())).first->second;
  }
  return out;
}

// UV charts of zero area (MATH.md section 14): faces joined across edges whose two ends
// have the same position and UV; a chart whose UV area per surface area is at most
// `ratio` times the mesh's (or whose UV area is 0) maps its faces to a point or a line.
void checkUvCharts(const std::filesystem::path& path, const RawMesh& r, double ratio) {
  const size_t nf = r.idx.size() / 3;
  // A chart's ratio is an area-weighted mean of its faces' ratios: where no face is at or
  // below the limit no chart is, and the charts need not be found (a pass, not three hash
  // tables, for the usual mesh).
  {
    std::vector<std::array<double, 2>> faces(nf);  // surface area, UV area
    double area = 0, uvArea = 0;
    for (size_t f = 0; f < nf; ++f) {
      const glm::dvec3 a(r.p[r.idx[3 * f]]), b(r.p[r.idx[3 * f + 1]]), c(r.p[r.idx[3 * f + 2]]);
      const glm::dvec2 ta(r.uv[r.idx[3 * f]]), tb(r.uv[r.idx[3 * f + 1]]),
          tc(r.uv[r.idx[3 * f + 2]]);
      faces[f] = {0.5 * glm::length(glm::cross(b - a, c - a)),
                  0.5 * std::abs((tb.x - ta.x) * (tc.y - ta.y) - (tc.x - ta.x) * (tb.y - ta.y))};
      area += faces[f][0];
      uvArea += faces[f][1];
    }
    const double limit = ratio * (area > 0 ? uvArea / area : 0);
    bool any = false;
    for (const auto& [a3, auv] : faces) any |= !(auv > 0) || !(auv > limit * a3);
    if (!any) return;
  }
  // Corners welded by position and UV: faces sharing such an edge are in one chart.
  struct Hash {
    size_t operator()(const std::array<uint32_t, 5>& k) const {
      size_t h = 0;
      for (uint32_t c : k) h = h * 0x9E3779B97F4A7C15ull ^ c;
      return h;
    }
  };
  std::unordered_map<std::array<uint32_t, 5>, uint32_t, Hash> id;
  id.reserve(r.p.size());
  std::vector<uint32_t> w(r.p.size());
  for (size_t i = 0; i < r.p.size(); ++i) {
    std::array<uint32_t, 5> k;
    std::memcpy(k.data(), &r.p[i], 12);
    std::memcpy(k.data() + 3, &r.uv[i], 8);
    for (uint32_t& c : k)
      if (c == 0x80000000u) c = 0;
    w[i] = id.try_emplace(k, uint32_t(id.size())).first->second;
  }
  // Union-find over faces by shared welded edges.
  std::vector<uint32_t> parent(nf);
  for (size_t f = 0; f < nf; ++f) parent[f] = uint32_t(f);
  auto root = [&](uint32_t f) {
    while (parent[f] != f) f = parent[f] = parent[parent[f]];
    return f;
  };
  std::unordered_map<uint64_t, uint32_t> edgeFace;
  edgeFace.reserve(3 * nf);
  for (size_t f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = w[r.idx[3 * f + size_t(k)]], b = w[r.idx[3 * f + size_t(k + 1) % 3]];
      const auto [it, added] =
          edgeFace.try_emplace((uint64_t(std::min(a, b)) << 32) | std::max(a, b), uint32_t(f));
      if (!added) parent[root(uint32_t(f))] = root(it->second);
    }
  std::unordered_map<uint32_t, std::array<double, 3>>
      chart;  // root -> surface area, UV area, faces
  double area = 0, uvArea = 0;
  for (size_t f = 0; f < nf; ++f) {
    const glm::dvec3 a(r.p[r.idx[3 * f]]), b(r.p[r.idx[3 * f + 1]]), c(r.p[r.idx[3 * f + 2]]);
    const glm::dvec2 ta(r.uv[r.idx[3 * f]]), tb(r.uv[r.idx[3 * f + 1]]), tc(r.uv[r.idx[3 * f + 2]]);
    const double a3 = 0.5 * glm::length(glm::cross(b - a, c - a));
    const double auv =
        0.5 * std::abs((tb.x - ta.x) * (tc.y - ta.y) - (tc.x - ta.x) * (tb.y - ta.y));
    std::array<double, 3>& e =
        chart.try_emplace(root(uint32_t(f)), std::array<double, 3>{0, 0, 0}).first->second;
    e[0] += a3;
    e[1] += auv;
    e[2] += 1;
    area += a3;
    uvArea += auv;
  }
  const double meanRatio = area > 0 ? uvArea / area : 0;
  size_t bad = 0, badFaces = 0;
  for (const auto& [key, e] : chart)
    if (!(e[1] > 0) || !(e[1] > ratio * meanRatio * e[0])) {
      ++bad;
      badFaces += size_t(e[2]);
    }
  if (bad)
    fail(path, fmt::format(
                   "{} of its {} UV chart(s) have zero UV area ({} triangle(s) whose texture "
                   "coordinates collapse to a point or a line, UV area per surface area at most "
                   "{:g} x the mesh's): unwrap the mesh again, or remove its UVs to have them made",
                   bad, chart.size(), badFaces, ratio));
}

void check(const std::filesystem::path& path, const RawMesh& r, const MeshFileLimits& limits,
           bool makeUvs) {
  const size_t nf = r.idx.size() / 3;
  if (nf == 0) fail(path, fmt::format("\"{}\" has no faces", r.name));
  for (size_t i = 0; i < r.p.size(); ++i)
    if (!std::isfinite(r.p[i].x) || !std::isfinite(r.p[i].y) || !std::isfinite(r.p[i].z))
      fail(path, fmt::format("vertex {} has a non-finite position ({}, {}, {})", i, r.p[i].x,
                             r.p[i].y, r.p[i].z));
  if (!r.hasUvs && !makeUvs)
    fail(path,
         fmt::format("\"{}\" has no texture coordinates (glTF TEXCOORD_0, OBJ vt on every face)",
                     r.name));
  for (size_t i = 0; i < r.uv.size(); ++i)
    if (!std::isfinite(r.uv[i].x) || !std::isfinite(r.uv[i].y))
      fail(path, fmt::format("vertex {} has non-finite texture coordinates", i));
  glm::dvec3 lo(1e300), hi(-1e300);
  for (const glm::vec3& p : r.p) {
    lo = glm::min(lo, glm::dvec3(p));
    hi = glm::max(hi, glm::dvec3(p));
  }
  const double diag2 = glm::dot(hi - lo, hi - lo), minArea = limits.degenerateArea * diag2;
  size_t degenerate = 0, firstDegenerate = 0;
  for (size_t f = 0; f < nf; ++f) {
    const glm::dvec3 a(r.p[r.idx[3 * f]]), b(r.p[r.idx[3 * f + 1]]), c(r.p[r.idx[3 * f + 2]]);
    const double area = 0.5 * glm::length(glm::cross(b - a, c - a));
    if (!(area > minArea) && degenerate++ == 0) firstDegenerate = f;
  }
  if (degenerate)
    fail(path, fmt::format(
                   "{} degenerate (zero-area) triangle(s), the first is triangle {} (a triangle is "
                   "degenerate when its area is at most {:g} x the bounding-box diagonal squared)",
                   degenerate, firstDegenerate, limits.degenerateArea));
  const std::vector<uint32_t> w = weldPositions(r.p);
  std::vector<uint64_t> edges;
  edges.reserve(3 * nf);
  for (size_t f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = w[r.idx[3 * f + size_t(k)]], b = w[r.idx[3 * f + size_t(k + 1) % 3]];
      edges.push_back((uint64_t(std::min(a, b)) << 32) | std::max(a, b));
    }
  std::sort(edges.begin(), edges.end());
  size_t bad = 0;
  uint64_t firstBad = 0;
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    if (j - i > 2 && bad++ == 0) firstBad = edges[i];
    i = j;
  }
  if (bad) {
    // Positions of the first such edge, by its welded ids.
    glm::vec3 pa(0.0f), pb(0.0f);
    for (size_t i = 0; i < w.size(); ++i) {
      if (w[i] == uint32_t(firstBad >> 32)) pa = r.p[i];
      if (w[i] == uint32_t(firstBad)) pb = r.p[i];
    }
    fail(path,
         fmt::format("not manifold: {} edge(s) shared by more than two triangles, the first from "
                     "({}, {}, {}) to ({}, {}, {})",
                     bad, pa.x, pa.y, pa.z, pb.x, pb.y, pb.z));
  }
  if (r.hasUvs) checkUvCharts(path, r, limits.zeroUvChartRatio);
}

// Missing normals: the area-weighted mean of the face normals around each welded position.
void smoothNormals(RawMesh& r) {
  const std::vector<uint32_t> w = weldPositions(r.p);
  std::vector<glm::dvec3> sum(r.p.size(), glm::dvec3(0.0));
  for (size_t f = 0; f < r.idx.size(); f += 3) {
    const glm::dvec3 a(r.p[r.idx[f]]), b(r.p[r.idx[f + 1]]), c(r.p[r.idx[f + 2]]);
    const glm::dvec3 n = glm::cross(b - a, c - a);  // twice the area, outwards for CCW
    for (int k = 0; k < 3; ++k) sum[w[r.idx[f + size_t(k)]]] += n;
  }
  for (size_t i = 0; i < r.p.size(); ++i) r.n[i] = glm::vec3(glm::normalize(sum[w[i]]));
}

}  // namespace

MeshFileLimits meshFileLimits() {
  static const MeshFileLimits fromEnv = [] {
    MeshFileLimits l;
    if (const char* s = std::getenv("MDFBAKE_MAX_MESH_BYTES")) {
      char* end = nullptr;
      const unsigned long long v = std::strtoull(s, &end, 10);
      if (end != s && *end == '\0' && v > 0) l.maxBytes = v;
    }
    return l;
  }();
  return fromEnv;
}

namespace {

// The file's extension, lower case, and its size, checked against the limit.
std::pair<std::string, uint64_t> checkedFile(const std::filesystem::path& path,
                                             const MeshFileLimits& limits) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  if (ext != ".obj" && ext != ".gltf" && ext != ".glb")
    fail(path, "unknown mesh format '" + ext + "' (known: .obj, .gltf, .glb)");
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(st)) fail(path, "no such file");
  if (!std::filesystem::is_regular_file(st))
    fail(path, std::filesystem::is_directory(st) ? "is a directory; a mesh must be a regular file"
                                                 : "is not a regular file (a FIFO or a device); a "
                                                   "mesh must be a regular file");
  const uint64_t bytes = std::filesystem::file_size(path, ec);
  if (ec) fail(path, "cannot read its size: " + ec.message());
  if (bytes > limits.maxBytes)
    fail(path, fmt::format("{} bytes, over the limit of {} (MDFBAKE_MAX_MESH_BYTES raises it)",
                           bytes, limits.maxBytes));
  return {ext, bytes};
}

}  // namespace

std::vector<std::filesystem::path> meshFileBuffers(const std::filesystem::path& path,
                                                   const MeshFileLimits& limits) {
  const auto [ext, bytes] = checkedFile(path, limits);
  std::vector<std::filesystem::path> out;
  if (ext == ".obj") return out;
  checkGltfHead(path, ext == ".glb");
  for (const BufferFile& b : bufferFiles(path, ext == ".glb", bytes, limits)) out.push_back(b.path);
  return out;
}

LoadedMesh loadMeshFile(const std::filesystem::path& path, const std::string& name,
                        const MeshFileLimits& limits, const std::function<void(Mesh&)>& makeUvs) {
  const auto [ext, bytes] = checkedFile(path, limits);
  RawMesh r = ext == ".obj" ? readObj(path, name, bytes)
                            : readGltf(path, name, ext == ".glb", bytes, limits);
  check(path, r, limits, bool(makeUvs));
  LoadedMesh out;
  out.name = r.name;
  out.buffers = r.buffers;
  out.hadNormals = r.hasNormals;
  out.hadTangents = r.hasTangents && r.hasUvs;
  out.hadUvs = r.hasUvs;
  if (!r.hasNormals) smoothNormals(r);
  Mesh& m = out.mesh;
  constexpr int F = Mesh::kFloatsPerVertex;
  m.vertices.resize(r.p.size() * F);
  for (size_t i = 0; i < r.p.size(); ++i) {
    float* v = &m.vertices[i * F];
    glm::vec3 n = r.n[i];
    const float len = glm::length(n);
    n = len > 0 && std::isfinite(len) ? n / len : glm::vec3(0, 0, 1);
    std::memcpy(v + Mesh::kPosition, glm::value_ptr(r.p[i]), 12);
    std::memcpy(v + Mesh::kNormal, glm::value_ptr(n), 12);
    std::memcpy(v + Mesh::kTangent, glm::value_ptr(r.t[i]), 16);  // tangent and sign
    std::memcpy(v + Mesh::kUv, glm::value_ptr(r.uv[i]), 8);
  }
  m.indices = std::move(r.idx);
  if (!r.hasUvs) makeUvs(m);
  if (!out.hadTangents) out.splitVertices = generateTangents(m).splitVertices;
  return out;
}

}  // namespace render
