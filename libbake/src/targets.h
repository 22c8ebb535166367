// The export's engine targets ([export] target, bake/export.h): each engine's file set,
// its names from [export] target_names, and its textures packed from the one surface and
// its lobes (MATH.md section 10.7). Channel layouts as each engine documents them (cited
// in man/mdfbake.1, EXPORT TARGETS).
#pragma once

#include <array>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "oiio/image_io.h"

namespace bake {

namespace fs = std::filesystem;

// gltf, unreal, unity-urp, unity-hdrp, godot.
const std::vector<std::string>& targetNames();

// A list of targets as written (comma or newline separated): canonical "a,b", each once,
// in the order given. Throws scene::ParamError naming the unknown one.
std::string parseTargets(std::string_view text);
std::vector<std::string> targetList(const std::string& canonical);

// One file of a target: the map it holds (normal, orm, ...) and its path.
struct TargetFile {
  std::string target, map;
  fs::path path;
};

// The files of every target, in order: `pattern` ({target}, {scene}, {map}; the extension
// appended) under `dir`. "" for a pattern without {map}, else what is wrong with it.
std::string targetPatternProblem(const std::string& pattern);
std::vector<TargetFile> targetFiles(const std::string& targets, const std::string& pattern,
                                    const fs::path& dir, const std::string& scene);

// Per texel, what the targets pack (MATH.md section 10.7): the unit normal (OpenGL), the
// GGX α across and along the rough axis, the rough axis's direction in tangent space
// (radians from +u), the occlusion.
struct EngineTexels {
  int width = 0, height = 0;
  std::vector<float> normal;  // 3 a texel
  std::vector<float> alphaLo, alphaHi, direction, occlusion;
  // [export] fit = "engine" (MATH.md section 17.6): per TargetLobe, 2 floats a texel, the
  // roughness sqrt(α) and the anisotropy the target's channels hold, made consistent with
  // the engine's box mips; empty: both from alphaLo and alphaHi. gltfDirection: the gltf
  // target's rough axis, 2 floats a texel as its anisotropy texture holds it (turned by
  // the material's rotation, its length kept); empty: direction.
  std::array<std::vector<float>, 4> fitted;
  std::vector<float> gltfDirection;
};

// How a target spreads one texel's lobe over its roughness and anisotropy channels
// (MATH.md section 10.7): glTF's pair, Godot's Burley aspect, the isotropic equivalent
// (Unity URP), Kulla and Conty's (Unreal, Unity HDRP).
enum class TargetLobe { Gltf, Burley, Isotropic, KullaConty };
TargetLobe targetLobe(const std::string& target);
// The target's α and anisotropy (glTF: the strength) of the lobe α_lo, α_hi.
void targetLobeOf(TargetLobe model, double alphaLo, double alphaHi, double& alpha, double& a);

// The glTF KHR_materials_anisotropy texels (roughness, strength, cos, sin: libscratch
// MaterialMaps::gltf) as EngineTexels; occlusion 1.
EngineTexels engineTexels(int width, int height, const std::vector<float>& unitNormals,
                          const std::vector<float>& gltf);

// What a target file holds, as its mdfbake:map names it: "target:map", or for a file two
// targets share pixel for pixel the same name in both ("normal:opengl", "normal:directx",
// "anisotropy:kulla-conty"), so that their bytes are the same and encoded once.
std::string targetContent(const TargetFile& file);

// The image of one target file (not the glTF's .gltf): channels packed as the engine
// reads them, green in its convention, `attributes` with mdfbake:map and
// mdfbake:encoding. `rotation`: the glTF material's anisotropyRotation (the gltf target's
// anisotropy texture is relative to it).
render::FloatImage targetImage(const TargetFile& file, const EngineTexels& t, double rotation,
                               std::map<std::string, std::string> attributes);
// The same into `image`, whose pixel buffer is reused (no fresh pages to fault in).
void packTargetImage(const TargetFile& file, const EngineTexels& t, double rotation,
                     std::map<std::string, std::string> attributes, render::FloatImage& image);

// zlib's level for the targets' PNGs: 3 encodes in about a third of the time of
// OpenImageIO's default 6, the files some 15% larger (docs/benchmarks.md, "engine targets").
inline constexpr int kTargetPngLevel = 3;

// Writes every target file but the glTF's .gltf into `set`, in the order of `files`,
// calling wrote(file) after each: each distinct content (targetContent) packed and
// encoded (PNG, `options`) once, the encodings in parallel (TBB); the same bytes for any
// thread count.
void writeTargetImages(render::OutputSet& set, const std::vector<TargetFile>& files,
                       const EngineTexels& t, double rotation,
                       const std::map<std::string, std::string>& attributes,
                       const render::WriteOptions& options,
                       const std::function<void(const TargetFile&)>& wrote);

}  // namespace bake
