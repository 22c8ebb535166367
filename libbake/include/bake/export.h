// The export stage: the pits stage's surface (unit normals and LEAN slope moments of
// [normal_map.pits]; libscratch roughness.h, MATH.md section 10) as files an engine loads:
// glTF's roughness and KHR_materials_anisotropy maps, the widened Ashikhmin–Shirley lobe
// as exponents, normals with mip chains filtered for normals (KTX2, tiled mip-mapped
// OpenEXR) and a glTF 2.0 material on the scene's geometry. `mdfbake export` and the bake
// engine ([outputs] roughness_map, anisotropy_map, exponents, normal_ktx2, normal_mips,
// moments_mips, gltf) call it. Only what is asked is computed: no mips without normal_ktx2 or
// normal_mips or moments_mips, no BC5 compression without normal_ktx2 in bc5, no glTF writer
// without gltf.
//
// Conventions: tangent space, x along +u (the tangent), y along +v, angles in radians
// counter-clockwise from +u. The normal maps follow [normal_map.pits] convention (DirectX
// negates y); the lobe maps and everything of the glTF are OpenGL's (glTF's).
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "bake/stage.h"
#include "bake/surface.h"
#include "scene/params.h"
#include "scene/scene.h"

namespace bake {

// The table [export] (and the flags of mdfbake export). PNG bits and the EXR type of
// normal_mips are [normal_map.pits] bits and exr_type, as for the pits stage's maps.
struct ExportParams {
  std::string normalFormat = "bc5";  // normal_ktx2: bc5 | rg8 | rg16 | rgba16f
  std::string mipFilter = "box";     // box | tent (scratch/mips.h)
  int64_t gltfBits = 8;              // the glTF's PNG textures: 8 or 16 bits a channel
  // The glTF's roughness and anisotropy: engine (fitted for a stock engine, MATH.md
  // section 17) or plain (the widened lobe as it is, section 10.3).
  std::string fit = "engine";
  // Engine targets (canonical "a,b": gltf, unreal, unity-urp, unity-hdrp, godot) and the
  // names of their files ({target}, {scene}, {map}; the extension appended).
  std::string target;
  std::string targetNames = "{target}/{scene}_{map}";
  // Azimuths a texel of the targets' ambient occlusion (MATH.md 10.9); 0: occlusion 1.
  int64_t occlusionRays = 0;
};
const scene::ParamTable<ExportParams>& exportTable();

struct ExportRequest {
  // The surface ([normal_map.pits], required), the lobe ([material] ex, ey, brushing),
  // F0 (metal or f0: the glTF base colour), the geometry ([geometry]: shape, sizes,
  // segments, or mesh and node; rotation), [camera] and [normal_map] tiling (the glTF's
  // texture coordinates).
  scene::Scene scene;
  ExportParams params;
  // The files to write; empty: not written.
  //   roughnessMap   .png: glTF metallicRoughness (G roughness, B metallic = 1, R = 1)
  //   anisotropyMap  .png: KHR_materials_anisotropy (RG direction, B strength)
  //   exponents      .exr: float ex, ey, rotation of the widened lobe
  //   normalKtx2     .ktx2: unit normals, every mip level, in params.normalFormat
  //   normalMips     .exr: unit normals as RGB = (n + 1) / 2, tiled, every mip level
  //   momentsMips    .exr: the slope moments, float, tiled, every mip level: the textures
  //                  of the filtered shader include (moments_mips.h, MATH.md section 16)
  //   gltf           .gltf (buffer embedded) or .glb: the material on the geometry (the
  //                  built-in shape, or geometry.mesh with its UVs and its own or
  //                  MikkTSpace tangents); the texture files beside it (implicitOutputsOf)
  fs::path roughnessMap, anisotropyMap, exponents, normalKtx2, normalMips, momentsMips, gltf;
  // Where params.target's file sets go (targetFilesOf); empty: the working directory.
  fs::path targetDir;
  // The bake's surface of [normal_map.pits] (bake/surface.h); null: drawn here.
  std::shared_ptr<SurfaceSource> surface;
};

// The maps beside the normals the export draws: the slope moments where a lobe output
// (roughness, anisotropy, exponents, glTF, targets) needs them, the height for the
// occlusion. The mips of normal_ktx2 and normal_mips filter the normals alone.
SurfaceChannels exportChannels(const ExportRequest& request);

// The texture files the glTF references that no explicit output provides:
// <stem>_normal.png always, <stem>_metallic_roughness.png without roughnessMap,
// <stem>_anisotropy.png without anisotropyMap (beside the glTF). Empty without gltf.
std::vector<fs::path> implicitOutputsOf(const ExportRequest& request);

// The glTF maps the request writes, the roughness (metallicRoughness) and the
// anisotropy PNG, explicit or beside the glTF; empty where it writes none.
struct GltfMapPaths {
  fs::path roughness, anisotropy;
};
GltfMapPaths gltfMapsOf(const ExportRequest& request);

// What is wrong with `path` as the output `key` (roughness_map, anisotropy_map,
// exponents, normal_ktx2, normal_mips, moments_mips, gltf): "" when its extension fits, else what
// to write ("write .png: glTF reads its textures as PNG"). The bake engine names the scene key with
// it, validate() the flag.
std::string exportPathProblem(const std::string& key, const fs::path& path);

// The files of params.target, each target's set in its order (man/mdfbake.1, EXPORT
// TARGETS): under targetDir, named by params.targetNames with the scene's label for {scene}.
struct TargetOutput {
  std::string target, map;
  fs::path path;
};
std::vector<TargetOutput> targetFilesOf(const ExportRequest& request);

// Every file the request writes: the explicit ones as named, in the order above, then the
// implicit ones, then the targets' files.
std::vector<fs::path> outputsOf(const ExportRequest& request);

// The canonical text of everything the files' bytes depend on (the parameters, the pits
// as given, the lobe, F0, the geometry, tiling, and the texture names the glTF
// references relative to it), for the bake's content key. Paths themselves are not in it:
// the contents of geometry.mesh and of its buffers, which the glTF carries, are the bake
// stage's inputs.
std::string exportKey(const ExportRequest& request);

// Every check that needs no computing: the scene has [normal_map.pits] and it resolves,
// an output at least, each output's extension, no two outputs naming one file, the tent
// filter's power-of-two sides (a mipped output only), the memory, writable places.
// Throws InputError naming the option ("--normal-ktx2 n.png: write .ktx2").
void validate(const ExportRequest& request);

// Places the pits (step "placing"), draws the surface in bands (step "drawing"), then
// only what the outputs need: the lobe per texel ("lobes"), the mip chain ("mips"), the
// encoders ("writing"); every file is written into one render::OutputSet and put in place
// together. The files' bytes depend on the request only (not on the thread count, the
// directory or the time). With gltf and geometry.mesh, the mesh is read first
// (render/mesh_file.h). Throws InputError (validate's, and a mesh file's refusal named by
// the scene's geometry.mesh line; nothing written), Interrupted (nothing written),
// std::runtime_error (a file could not be written). summary: command, width, height,
// pits, mipLevels (0: no mips made), normalFormat, computed (the steps run, of surface,
// lobes, fit, mips, bc5, gltf; fit: [export] fit = "engine", its time in lobeSeconds),
// anisotropyRotation (radians: the material's), outputs
// [{output, path}], placeSeconds, drawSeconds, lobeSeconds, mipSeconds, writeSeconds,
// totalSeconds.
StageResult runExport(const ExportRequest& request, Progress& progress);

}  // namespace bake
