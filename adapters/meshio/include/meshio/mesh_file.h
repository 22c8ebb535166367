// A triangle mesh read from a file: Wavefront OBJ (tinyobjloader) or glTF 2.0, .gltf or
// .glb (tinygltf), as a render::Mesh in the texture space of MATH.md section 1 (glTF's
// t = 1 - v). Normals, UVs and tangents are used where the file has them; missing
// normals are the angle-weighted mean of the face normals, missing tangents MikkTSpace
// (mesh_tangents.h).
#pragma once

#include "files/input_file.h"
#include "geom/mesh.h"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace render {

// A file that cannot be used; what() names the file and what is wrong (and the line, for
// an OBJ's text). It is bad input: every command exits 2 for it (bake::isInputError).
struct MeshFileError : InputError {
  using InputError::InputError;
};

struct MeshFileLimits {
  // The bytes read for one mesh: the file and the glTF buffers its URIs name, together;
  // each size is checked before the file is read.
  uint64_t maxBytes = uint64_t(512) << 20;
  // A triangle is degenerate when its area is at most this times the square of the
  // bounding box's diagonal; any such triangle refuses the mesh.
  double degenerateArea = 1e-14;
  // A UV chart (faces joined by edges whose ends share position and UV) has zero area when
  // its UV area per surface area is at most this times the mesh's (MATH.md section 14).
  double zeroUvChartRatio = 1e-6;
};
// MeshFileLimits' defaults, with MDFBAKE_MAX_MESH_BYTES (a byte count) from the
// environment when set (a value that does not parse is ignored).
MeshFileLimits meshFileLimits();

struct LoadedMesh {
  Mesh mesh;
  std::string name;  // the node, mesh or OBJ object picked
  bool hadNormals = false, hadTangents = false, hadUvs = false;
  size_t splitVertices = 0;                    // vertices MikkTSpace split at UV mirror seams
  std::vector<std::filesystem::path> buffers;  // the files read beside it (meshFileBuffers)
};

// The files beside `path` that loadMeshFile reads: the buffers of a .gltf or .glb given
// by URI (percent-decoded as tinygltf decodes them), under the file's directory, each once
// in the order of the file's buffers. None for OBJ (its .mtl is not read) nor for data:
// URIs and a .glb's binary chunk, which are inside the file. Image URIs are never read.
// The bake tracks these files as inputs. Throws MeshFileError naming the file, the buffer
// and what is wrong for: a URI with a scheme other than data: (http:, file:; only files
// beside the glTF are read), an absolute path, a path that leaves the glTF's directory
// (".."; glTF URIs are relative to the file, and one that climbs out of it could read any
// file of the user's), a buffer file that is missing, or one that takes the bytes read past
// limits.maxBytes; and for the checks of loadMeshFile that come before its buffers (the
// extension, the file's size, contents that are not JSON or a binary glTF).
std::vector<std::filesystem::path> meshFileBuffers(const std::filesystem::path& path,
                                                   const MeshFileLimits& limits = meshFileLimits());

// Reads the mesh `name` (a glTF node or mesh name, an OBJ object or group name; empty:
// the file must hold exactly one) from `path`, the format from its extension. A glTF
// node's world transform is applied. Throws MeshFileError for: an unknown extension, a
// file over the size limit, a glTF buffer URI that meshFileBuffers refuses (no other file
// is read), contents that are not what the extension says, an OBJ line whose numbers are
// not finite 32-bit floats (nan, inf, an overflow, text) or whose face indices are not
// integers, are 0, overflow 64 bits or point past the vertices (the error names the
// line), a glTF buffer view past its buffer or accessor past its view, glTF nodes that
// are not trees (a cycle, a child of two nodes), more vertices or indices than the byte
// limit allows (primitives repeating an accessor), a name that is not there or is
// ambiguous (the error lists the names), no triangles, non-finite positions, degenerate
// triangles, an edge shared by more than two triangles, a UV chart of zero UV area, or no
// UVs where `makeUvs` is empty. A mesh without UVs is given to
// `makeUvs` with its positions, normals and faces (e.g. render::generateUvs, which may add
// vertices) before its tangents are made.
LoadedMesh loadMeshFile(const std::filesystem::path& path, const std::string& name = "",
                        const MeshFileLimits& limits = meshFileLimits(),
                        const std::function<void(Mesh&)>& makeUvs = {});

}  // namespace render
