// The export stage (bake/export.h): libscratch's surface, widened lobes and normal-aware
// mip chains (roughness.h, mips.h; MATH.md section 10) through the adapters' encoders
// (texture_export.h: KTX2, BC5 by libsquish, tiled mip-mapped OpenEXR; image_io.h: PNG
// and EXR) and meshio's glTF writer (gltf_writer.h: glTF 2.0 with KHR_materials_anisotropy).
#include "bake/export.h"

#include <fmt/format.h>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>

#include "cgal/uv_charts.h"
#include "files/atomic_file.h"
#include "geom/mesh.h"
#include "geom/mesh_uv.h"
#include "meshio/gltf_writer.h"
#include "meshio/mesh_file.h"
#include "oiio/image_io.h"
#include "texture/ktx2.h"
#ifdef MDF_HAVE_EMBREE
#include "oiio/fourier.h"
#include "reference/occlusion.h"
#endif
#include "scratch/fit.h"
#include "scratch/mips.h"
#include "scratch/raster.h"
#include "scratch/roughness.h"
#include "texture/ktx2.h"
#include "texture/texture_export.h"

#include "export_fit.h"
#include "moments_mips.h"
#include "preview_setup.h"
#include "stage_util.h"
#include "targets.h"

namespace bake {

namespace {

constexpr double kPi = std::numbers::pi;

// The outputs by scene key and flag, in the order of ExportRequest.
struct OutputSpec {
  const char* key;
  const char* flag;
  fs::path ExportRequest::*member;
  std::vector<std::string> extensions;
  const char* problem;  // what to write instead
};
const std::vector<OutputSpec>& outputSpecs() {
  static const std::vector<OutputSpec> specs = {
      {"roughness_map",
       "--roughness-map",
       &ExportRequest::roughnessMap,
       {".png"},
       "write .png: glTF reads its metallicRoughness texture as PNG"},
      {"anisotropy_map",
       "--anisotropy-map",
       &ExportRequest::anisotropyMap,
       {".png"},
       "write .png: glTF reads its KHR_materials_anisotropy texture as PNG"},
      {"exponents",
       "--exponents",
       &ExportRequest::exponents,
       {".exr"},
       "write .exr: the exponents are 3 float channels (ex, ey, rotation)"},
      {"normal_ktx2",
       "--normal-ktx2",
       &ExportRequest::normalKtx2,
       {".ktx2"},
       "write .ktx2 (Khronos KTX 2.0)"},
      {"normal_mips",
       "--normal-mips",
       &ExportRequest::normalMips,
       {".exr"},
       "write .exr: the mip chain is a tiled, mip-mapped OpenEXR (as maketx writes)"},
      {"moments_mips",
       "--moments-mips",
       &ExportRequest::momentsMips,
       {".exr"},
       "write .exr: the moments' mip chain is a tiled, mip-mapped OpenEXR"},
      {"gltf",
       "--gltf",
       &ExportRequest::gltf,
       {".gltf", ".glb"},
       "write .gltf (JSON, its buffer embedded) or .glb (binary glTF)"},
  };
  return specs;
}

std::string lowerExtension(const fs::path& p) {
  std::string ext = p.extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// A relative URI (RFC 3986): every byte but the unreserved ones and '/' percent-encoded.
std::string uriOf(const fs::path& relative) {
  std::string out;
  for (unsigned char c : relative.generic_string()) {
    if (std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~' || c == '/')
      out += char(c);
    else
      out += fmt::format("%{:02X}", c);
  }
  return out;
}

struct Job {
  scene::ResolvedPits pits;
  render::NormalEncoding encoding = render::NormalEncoding::Bc5;
  scratch::MipFilter filter = scratch::MipFilter::Box;
  bool wantLobes = false, wantMips = false;
  scratch::AsLobe base;
  double anisotropyRotation = 0;  // the glTF material's: the base lobe's rougher axis
  // The textures the glTF references, and their URIs relative to it.
  fs::path gltfNormal, gltfRoughness, gltfAnisotropy;
  std::string normalUri, roughnessUri, anisotropyUri;
  bool occlusion = false;  // the metallicRoughness texture's R is the occlusion (ORM)
  // The material carries KHR_materials_anisotropy (false: the engine fit chose the
  // isotropic model, MATH.md section 17.4).
  bool anisotropyExtension = true;
  std::vector<TargetFile> targets;
};

// The name of the glTF's mesh, material, node and scene: the scene's title, else the
// scene file's stem (a built-in scene's name), never a file name with its extension.
std::string gltfName(const scene::Scene& s) {
  if (!s.title.empty()) return s.title;
  const std::string stem = fs::path(s.name).stem().string();
  return stem.empty() ? s.name : stem;
}

fs::path beside(const fs::path& gltf, const std::string& suffix) {
  return gltf.parent_path() / (gltf.stem().string() + suffix);
}

// The glTF's three textures: its normals beside it, the roughness and anisotropy maps the
// request names or else beside it too. The one naming of the writer (makeJob), the key
// (exportKey) and the lists (implicitOutputsOf, gltfMapsOf). A glTF only.
struct GltfTextures {
  fs::path normal, roughness, anisotropy;
};
GltfTextures gltfTextures(const ExportRequest& r) {
  return {beside(r.gltf, "_normal.png"),
          r.roughnessMap.empty() ? beside(r.gltf, "_metallic_roughness.png") : r.roughnessMap,
          r.anisotropyMap.empty() ? beside(r.gltf, "_anisotropy.png") : r.anisotropyMap};
}

std::string relativeUri(const fs::path& file, const fs::path& gltf) {
  const fs::path dir = fs::absolute(gltf).lexically_normal().parent_path();
  return uriOf(fs::absolute(file).lexically_normal().lexically_relative(dir));
}

// The tent filter's power-of-two sides and the memory, for a surface of w x h texels.
void checkSize(const Job& job, int w, int h) {
  if (job.wantMips && job.filter == scratch::MipFilter::Tent)
    for (const int side : {w, h})
      if ((side & (side - 1)) != 0)
        throw InputError(fmt::format(
            "--mip-filter tent: the size {}x{} halves to an odd side above 1 (tent needs a "
            "power of two a side; box takes any size)",
            w, h));
  // The surface (3 + 5 floats a texel), the lobes (3 + 4), the encoded copies and the
  // mip chain (a third more of the normals, twice: levels and their encoding).
  const double texels = double(w) * double(h);
  checkMemory(fmt::format("--size {}x{}", w, h),
              texels * 4 * (8 + 4 + (job.wantLobes ? 7 + 4 : 0) + (job.wantMips ? 8 : 0)));
}

Job makeJob(const ExportRequest& r) {
  Job job;
  const scene::Scene& s = r.scene;
  if (!s.pits && s.normalMapFile.empty())
    throw InputError(fmt::format(
        "{}: the export needs a surface: [normal_map.pits] or a [normal_map] file, and the "
        "scene has no normal map",
        s.name));
  if (!s.pits)
    job.pits.directx = s.normalMapDirectX;  // its size is known once read
  else
    job.pits = s.pits->resolved;
  const ExportParams& p = r.params;
  job.encoding = p.normalFormat == "rg8"       ? render::NormalEncoding::Rg8
                 : p.normalFormat == "rg16"    ? render::NormalEncoding::Rg16
                 : p.normalFormat == "rgba16f" ? render::NormalEncoding::Rgba16f
                                               : render::NormalEncoding::Bc5;
  job.filter = p.mipFilter == "tent" ? scratch::MipFilter::Tent : scratch::MipFilter::Box;
  if (p.gltfBits != 8 && p.gltfBits != 16)
    throw InputError(
        exportTable().flagMessage(p, scene::ParamConflict("gltf_bits", "must be 8 or 16")));

  std::vector<std::pair<const char*, fs::path>> named;
  for (const OutputSpec& o : outputSpecs()) {
    const fs::path& path = r.*o.member;
    if (path.empty()) continue;
    const std::string problem = exportPathProblem(o.key, path);
    if (!problem.empty())
      throw InputError(fmt::format("{} {}: {}", o.flag, path.string(), problem));
    named.emplace_back(o.flag, path);
  }
#ifndef MDF_HAVE_EMBREE
  if (p.occlusionRays > 0)
    throw InputError("--occlusion-rays: built without Embree (-DMDF_WITH_EMBREE=ON)");
#endif
  if (!p.target.empty()) {
    const std::string problem = targetPatternProblem(p.targetNames);
    if (!problem.empty())
      throw InputError(exportTable().flagMessage(p, scene::ParamConflict("target_names", problem)));
    for (const TargetOutput& t : targetFilesOf(r)) {
      job.targets.push_back({t.target, t.map, t.path});
      named.emplace_back("--target", t.path);
    }
  }
  if (named.empty())
    throw InputError(
        "nothing to write: give --roughness-map, --anisotropy-map, --exponents, --normal-ktx2, "
        "--normal-mips, --moments-mips, --gltf and/or --target");
  if (!r.gltf.empty()) {
    const GltfTextures t = gltfTextures(r);
    job.gltfNormal = t.normal;
    job.gltfRoughness = t.roughness;
    job.gltfAnisotropy = t.anisotropy;
    job.normalUri = relativeUri(job.gltfNormal, r.gltf);
    job.roughnessUri = relativeUri(job.gltfRoughness, r.gltf);
    job.anisotropyUri = relativeUri(job.gltfAnisotropy, r.gltf);
    for (const fs::path& implicit : implicitOutputsOf(r)) named.emplace_back("--gltf", implicit);
  }
  for (size_t i = 0; i < named.size(); ++i)
    for (size_t k = 0; k < i; ++k)
      if (fs::absolute(named[i].second).lexically_normal() ==
          fs::absolute(named[k].second).lexically_normal())
        throw InputError(fmt::format("{} and {} name the same file {}", named[k].first,
                                     named[i].first, named[i].second.string()));

  job.wantLobes = !r.roughnessMap.empty() || !r.anisotropyMap.empty() || !r.exponents.empty() ||
                  !r.gltf.empty() || !job.targets.empty();
  job.wantMips = !r.normalKtx2.empty() || !r.normalMips.empty() || !r.momentsMips.empty();
  if (s.pits) checkSize(job, job.pits.width, job.pits.height);

  job.base = {s.ex, s.ey, s.brushingDeg * kPi / 180};
  job.anisotropyRotation = scratch::gltfLobe(job.base).direction;
  for (const auto& [flag, path] : named) checkOutputPath(flag, path);
  return job;
}

// The generation parameters, in every file: the pits as drawn, the lobe.
std::map<std::string, std::string> attributesOf(const ExportRequest& r, const Job& job) {
  std::string pits = scene::pitsTable().key(job.pits.params);
  std::replace(pits.begin(), pits.end(), '\n', ' ');
  while (!pits.empty() && pits.back() == ' ') pits.pop_back();
  const bool file = !r.scene.pits;
  return {
      {"mdfbake:command", "export"},
      {"mdfbake:version", MDFBAKE_VERSION},
      {file ? "mdfbake:normalMap" : "mdfbake:pits",
       file ? fmt::format("{} ({})", r.scene.normalMapFile.filename().string(),
                          job.pits.directx ? "directx" : "opengl")
            : pits},
      {"mdfbake:lobe", fmt::format("ex={} ey={} brushing={}", num(r.scene.ex), num(r.scene.ey),
                                   num(r.scene.brushingDeg))},
      {"mdfbake:units", "tangent space, x along +u, y along +v; angles in radians from +u"},
  };
}

// The normals of a level as RGB = (n + 1) / 2, y negated for DirectX.
std::vector<float> encodedNormals(const scratch::SurfaceMap& m, bool directx) {
  std::vector<float> p(m.normal.size());
  const float flipY = directx ? -1.0f : 1.0f;
  for (size_t t = 0; t < p.size(); t += 3) {
    p[t] = 0.5f * (m.normal[t] + 1);
    p[t + 1] = 0.5f * (flipY * m.normal[t + 1] + 1);
    p[t + 2] = 0.5f * (m.normal[t + 2] + 1);
  }
  return p;
}

render::FloatImage imageOf(int width, int height, int channels, std::vector<float> pixels,
                           std::map<std::string, std::string> attributes, const std::string& map,
                           const std::string& encoding) {
  render::FloatImage img;
  img.width = width;
  img.height = height;
  img.channels = channels;
  img.pixels = std::move(pixels);
  attributes["mdfbake:map"] = map;
  attributes["mdfbake:encoding"] = encoding;
  img.attributes = std::move(attributes);
  return img;
}

// The anisotropy direction relative to the material's rotation R, on the half circle
// about 0 (the direction is an axis: d and -d are one), so that neighbouring texels of a
// brushed map (directions near ±90°) do not filter to a direction of zero length.
void relativeDirection(float c, float s, double rotation, float& x, float& y) {
  double a = std::atan2(double(s), double(c)) - rotation;
  a -= kPi * std::round(a / kPi);
  x = float(std::cos(a));
  y = float(std::sin(a));
}

// --- glTF ----------------------------------------------------------------------------

// geometry.mesh read as the preview reads it, its errors named by the scene's line.
render::LoadedMesh sceneMeshFile(const scene::Scene& s) {
  try {
    // UVs made where the file has none (MATH.md section 14), as the preview makes them:
    // the glTF carries them, so that the baked maps fit the mesh.
    return render::loadMeshFile(s.meshFile, s.meshNode, render::meshFileLimits(),
                                [](render::Mesh& m) { render::generateUvs(m); });
  } catch (const render::MeshFileError& e) {
    throw InputError(fmt::format("{}: {}", s.at("geometry.mesh").stated(), e.what()));
  } catch (const std::invalid_argument& e) {  // UVs that cannot be made (generateUvs)
    throw InputError(
        fmt::format("{}: {}: {}", s.at("geometry.mesh").stated(), s.meshFile.string(), e.what()));
  }
}

// `file`: geometry.mesh as read (empty: the scene's built-in shape). `embedded`: the PNG
// bytes of the normal, metallicRoughness and anisotropy textures for a .glb's binary
// chunk (bufferView images); empty: the textures are referenced by URI.
std::string gltfBytes(const ExportRequest& r, const Job& job, bool binary,
                      const std::optional<render::LoadedMesh>& file,
                      const std::vector<std::vector<uint8_t>>& embedded) {
  const scene::Scene& s = r.scene;
  // What the preview draws, from the camera it draws it with (the mesh framed on its
  // bounds where the scene has no [camera]): preview_setup.h.
  SceneAssets assets;
  if (file) {
    assets.mesh = file->mesh;
    assets.uvStretch = render::uvStretch(file->mesh, kUvAnisotropyWarning);
  }
  resolveTiling(s, assets);  // the map's repeat: tiling or the physical size
  const render::PreviewSetup setup = makePreviewSetup(s, assets);
  assets.mesh.reset();  // the setup holds its own

  render::GltfDocument doc;
  doc.generator = "mdfbake " MDFBAKE_VERSION;
  // A mesh file's node (or mesh, or OBJ object) keeps its name: geometry.node picks it
  // again from the glTF. Its node transform is already in its positions, normals and
  // tangents (mesh_file.h): the node carries the preview's [geometry] rotation only, as
  // for the built-in shapes.
  const std::string label = gltfName(s);
  doc.sceneName = doc.materialName = label;
  doc.meshName = file && !file->name.empty() ? file->name : label;
  doc.mesh = &setup.mesh;
  doc.tilingU = assets.tilingU;
  doc.tilingV = assets.tilingV;
  const auto rad = [](double deg) { return float(deg * kPi / 180); };
  const glm::quat q = glm::angleAxis(rad(s.rotationDeg.z), glm::vec3(0, 0, 1)) *
                      glm::angleAxis(rad(s.rotationDeg.y), glm::vec3(0, 1, 0)) *
                      glm::angleAxis(rad(s.rotationDeg.x), glm::vec3(1, 0, 0));
  if (s.rotationDeg.x != 0 || s.rotationDeg.y != 0 || s.rotationDeg.z != 0)
    doc.rotation = std::array<float, 4>{q.x, q.y, q.z, q.w};  // Rz · Ry · Rx, as the preview

  doc.textureUris = {job.normalUri, job.roughnessUri, job.anisotropyUri};
  doc.embeddedTextures = embedded;
  // A metal (metallic 1) of base colour F0, the roughness and the anisotropy per texel
  // from the widened lobe (MATH.md section 10.2), or fitted (section 17).
  const mdf::Vec3<double> f0 = scene::sceneF0(s);
  doc.baseColor = {f0.x, f0.y, f0.z};
  doc.occlusion = job.occlusion;
  doc.anisotropy = job.anisotropyExtension;
  doc.anisotropyRotation = job.anisotropyRotation;

  doc.yfov = s.fovDeg * kPi / 180;
  const glm::mat4 view = glm::lookAt(setup.cameraPosition, setup.cameraTarget, setup.cameraUp);
  const glm::quat cq = glm::normalize(glm::quat_cast(glm::mat3(glm::inverse(view))));
  if (file && !s.cameraSet)
    doc.cameraTranslation = {setup.cameraPosition.x, setup.cameraPosition.y,
                             setup.cameraPosition.z};
  else
    doc.cameraTranslation = {s.cameraPosition.x, s.cameraPosition.y, s.cameraPosition.z};
  doc.cameraRotation = {cq.x, cq.y, cq.z, cq.w};
  try {
    return render::gltfBytes(doc, binary);
  } catch (const std::runtime_error&) {
    throw std::runtime_error(fmt::format("cannot serialise the glTF of {}", r.gltf.string()));
  }
}

// One export's files: the output set they are committed in, the glTF's textures (a .glb
// carries their bytes), and the list of what was written for the summary and progress.
class ExportWriter {
 public:
  ExportWriter(const ExportRequest& r, Job& job, Progress& progress, int width, int height)
      : r_(r),
        job_(job),
        progress_(progress),
        w_(width),
        h_(height),
        attributes_(attributesOf(r, job)),
        // The glTF's textures at [export] gltf_bits (MATH.md section 10.6).
        pngType_(r.params.gltfBits == 16 ? render::PixelType::UInt16 : render::PixelType::UInt8),
        glb_(!r.gltf.empty() && lowerExtension(r.gltf) == ".glb"),
        embedded_(glb_ ? 3 : 0) {
    const bool withGltf = !r.gltf.empty();
    toWrite_ = int(!r.roughnessMap.empty() || withGltf) +
               int(!r.anisotropyMap.empty() || withGltf) + int(!r.exponents.empty()) +
               2 * int(withGltf) + int(!r.normalKtx2.empty()) + int(!r.normalMips.empty()) +
               int(!r.momentsMips.empty());
  }

  // The roughness and anisotropy maps (the glTF's, or fitted for a stock engine) and the
  // exponents of the widened lobes.
  void writeLobes(const std::vector<float>& gltfTexels, scratch::MaterialMaps& lobes, bool fitted);
  // Every target from the one surface: the convention and the packing applied here.
  void writeTargets(const EngineTexels& engine, const std::optional<render::LoadedMesh>& mesh);
  // The glTF's normal texture.
  void writeGltfNormal(const scratch::SurfaceMap& surface);
  // The KTX2 and the mipped EXR of the normals' chain.
  void writeMips(const std::vector<scratch::SurfaceMap>& chain);
  void writeGltf(const std::optional<render::LoadedMesh>& mesh);
  void commit() { set_.commit(); }
  const nlohmann::json& files() const { return files_; }
  std::vector<fs::path> written;

 private:
  void writeTexture(const fs::path& path, const render::FloatImage& img, size_t slot);
  void wrote(const char* output, const fs::path& path);

  const ExportRequest& r_;
  Job& job_;
  Progress& progress_;
  const int w_, h_;
  const std::map<std::string, std::string> attributes_;
  const render::PixelType pngType_;
  const bool glb_;
  std::vector<std::vector<uint8_t>> embedded_;  // in the order of gltfBytes' images
  render::OutputSet set_;
  nlohmann::json files_ = nlohmann::json::array();
  int toWrite_ = 0;
};

void ExportWriter::writeTexture(const fs::path& path, const render::FloatImage& img, size_t slot) {
  if (!glb_) {
    render::writeImage(set_, path, img, {pngType_, "zip"});
    return;
  }
  embedded_[slot] = render::encodeImageToMemory(img, "png", {pngType_, "zip"});
  set_.addText(path, std::string_view(reinterpret_cast<const char*>(embedded_[slot].data()),
                                      embedded_[slot].size()));
}

// The "writing" steps' progress: one file of all those asked for at a time.
void ExportWriter::wrote(const char* output, const fs::path& path) {
  written.push_back(path);
  files_.push_back({{"output", output}, {"path", path.string()}});
  advance(progress_, double(files_.size()) / double(std::max(toWrite_, 1)));
}

void ExportWriter::writeLobes(const std::vector<float>& gltfTexels, scratch::MaterialMaps& lobes,
                              bool fitted) {
  const ExportRequest& r = r_;
  const Job& job = job_;
  const int w = w_, h = h_;
  const size_t texels = size_t(w) * size_t(h);
  const auto& attributes = attributes_;
  if (!r.roughnessMap.empty() || !r.gltf.empty()) {
    std::vector<float> px(texels * 3);
    for (size_t t = 0; t < texels; ++t) {
      px[3 * t] = 1;
      px[3 * t + 1] = gltfTexels[4 * t];
      px[3 * t + 2] = 1;
    }
    const fs::path path = r.roughnessMap.empty() ? job.gltfRoughness : r.roughnessMap;
    writeTexture(path,
                 imageOf(w, h, 3, std::move(px), attributes, "roughness",
                         "glTF metallicRoughness: G = roughness (sqrt of GGX alpha across the "
                         "anisotropy direction, MATH.md section 10.2), B = metallic = 1, R = 1"),
                 1);
    wrote(r.roughnessMap.empty() ? "gltf" : "roughness_map", path);
  }
  if (!r.anisotropyMap.empty() || !r.gltf.empty()) {
    std::vector<float> px(texels * 3);
    for (size_t t = 0; t < texels; ++t) {
      const float* g = &gltfTexels[4 * t];
      float x, y;
      if (fitted)
        fittedDirection(g[2], g[3], job.anisotropyRotation, x, y);
      else
        relativeDirection(g[2], g[3], job.anisotropyRotation, x, y);
      px[3 * t] = 0.5f * (x + 1);
      px[3 * t + 1] = 0.5f * (y + 1);
      px[3 * t + 2] = g[1];
    }
    std::map<std::string, std::string> a = attributes;
    a["mdfbake:anisotropyRotation"] = num(job.anisotropyRotation);
    a["mdfbake:anisotropyStrength"] = "1";
    if (fitted) a["mdfbake:fit"] = job.anisotropyExtension ? "extension" : "isotropic";
    const fs::path path = r.anisotropyMap.empty() ? job.gltfAnisotropy : r.anisotropyMap;
    writeTexture(path,
                 imageOf(w, h, 3, std::move(px), std::move(a), "anisotropy",
                         fmt::format("KHR_materials_anisotropy texture: RG = (d + 1) / 2, d the "
                                     "unit direction of the rougher axis in tangent space "
                                     "turned by {} radians (minus anisotropyRotation), B = "
                                     "strength (anisotropyStrength 1); OpenGL convention (+v up)",
                                     num(-job.anisotropyRotation))),
                 2);
    wrote(r.anisotropyMap.empty() ? "gltf" : "anisotropy_map", path);
  }
  if (!r.exponents.empty()) {
    render::FloatImage img =
        imageOf(w, h, 3, std::move(lobes.lobe), attributes, "exponents",
                "ex, ey: Ashikhmin-Shirley exponents of the texel's lobe widened by its slope "
                "covariance (MATH.md section 10.3), ex along the direction turned by "
                "rotation (radians, from the tangent t' about the texel's unit normal, "
                "towards +v; OpenGL convention)");
    img.channelNames = {"ex", "ey", "rotation"};
    render::writeImage(set_, r.exponents, img, {render::PixelType::Float, "zip"});
    wrote("exponents", r.exponents);
  }
}

void ExportWriter::writeTargets(const EngineTexels& engine,
                                const std::optional<render::LoadedMesh>& meshFile) {
  const ExportRequest& r = r_;
  const Job& job = job_;
  writeTargetImages(set_, job.targets, engine, job.anisotropyRotation, attributes_,
                    {pngType_, "zip", kTargetPngLevel},
                    [&](const TargetFile& f) { wrote("target", f.path); });
  for (const TargetFile& f : job.targets) {
    if (f.map != "gltf") continue;
    Job g = job;
    g.occlusion = true;
    const auto uri = [&](const char* map) {
      for (const TargetFile& t : job.targets)
        if (t.target == f.target && t.map == map) return relativeUri(t.path, f.path);
      return std::string();
    };
    g.normalUri = uri("normal");
    g.roughnessUri = uri("orm");
    g.anisotropyUri = uri("anisotropy");
    set_.addText(f.path, gltfBytes(r, g, false, meshFile, {}));
    wrote("target", f.path);
  }
}

void ExportWriter::writeGltfNormal(const scratch::SurfaceMap& surface) {
  writeTexture(job_.gltfNormal,
               imageOf(w_, h_, 3, encodedNormals(surface, false), attributes_, "normal",
                       "RGB = (n + 1) / 2, n the unit normal, tangent space, OpenGL "
                       "(glTF: green up)"),
               0);
  wrote("gltf", job_.gltfNormal);
}

void ExportWriter::writeMips(const std::vector<scratch::SurfaceMap>& chain) {
  const ExportRequest& r = r_;
  const Job& job = job_;
  const bool directx = job.pits.directx;
  const auto& attributes = attributes_;
  const scene::ResolvedPits& rp = job.pits;
  if (!r.normalKtx2.empty()) {
    render::MipChainView views;
    for (const auto& l : chain) views.push_back({l.width, l.height, 3, l.normal.data()});
    render::ktx2::KeyValues kv(attributes.begin(), attributes.end());
    kv.emplace_back("mdfbake:map", "normal");
    kv.emplace_back(
        "mdfbake:encoding",
        fmt::format("unit tangent-space normals, {}; every level filtered from "
                    "the one above (MATH.md section 10.5, {} filter)",
                    directx ? "DirectX (y negated)" : "OpenGL (green up)", r.params.mipFilter));
    const render::ktx2::Texture tex = render::normalTexture(views, job.encoding, kv, directx);
    render::ktx2::write(set_.create(r.normalKtx2), tex);
    wrote("normal_ktx2", r.normalKtx2);
  }
  if (!r.normalMips.empty()) {
    std::vector<std::vector<float>> encoded;
    render::MipChainView views;
    for (const auto& l : chain) encoded.push_back(encodedNormals(l, directx));
    for (size_t k = 0; k < chain.size(); ++k)
      views.push_back({chain[k].width, chain[k].height, 3, encoded[k].data()});
    render::ExrOptions eo;
    eo.half = rp.params.exrType != "float";
    eo.attributes.assign(attributes.begin(), attributes.end());
    eo.attributes.emplace_back("mdfbake:map", "normal");
    eo.attributes.emplace_back(
        "mdfbake:encoding",
        fmt::format("RGB = (n + 1) / 2, n the unit normal, tangent space, {}; every level "
                    "filtered from the one above (MATH.md section 10.5, {} filter)",
                    directx ? "DirectX (green down: G = (1 - n.y) / 2)" : "OpenGL (green up)",
                    r.params.mipFilter));
    render::writeMipmappedExr(set_.create(r.normalMips), views, eo);
    wrote("normal_mips", r.normalMips);
  }
  if (!r.momentsMips.empty()) {
    writeMomentsMips(set_.create(r.momentsMips), chain, {attributes.begin(), attributes.end()});
    wrote("moments_mips", r.momentsMips);
  }
}

void ExportWriter::writeGltf(const std::optional<render::LoadedMesh>& meshFile) {
  set_.addText(r_.gltf, gltfBytes(r_, job_, glb_, meshFile, embedded_));
  wrote("gltf", r_.gltf);
}

}  // namespace

SurfaceChannels exportChannels(const ExportRequest& r) {
  const ExportParams& p = r.params;
  SurfaceChannels c;
  c.moments = !r.roughnessMap.empty() || !r.anisotropyMap.empty() || !r.exponents.empty() ||
              !r.momentsMips.empty() || !r.gltf.empty() || !p.target.empty();
  c.height = p.occlusionRays > 0 && !p.target.empty();
  return c;
}

const scene::ParamTable<ExportParams>& exportTable() {
  static const auto table = [] {
    scene::ParamTable<ExportParams> t("export");
    t.choice("normal_format", &ExportParams::normalFormat, {"bc5", "rg8", "rg16", "rgba16f"},
             "the normals of normal_ktx2: bc5 (BC5_UNORM_BLOCK, z rebuilt in the shader), rg8, "
             "rg16 (R8G8 / R16G16_UNORM) or rgba16f (R16G16B16A16_SFLOAT, z kept)");
    t.choice("mip_filter", &ExportParams::mipFilter, {"box", "tent"},
             "the mip filter of normal_ktx2 and normal_mips: box (exact footprint, any size) or "
             "tent (1 3 3 1, power-of-two sides)");
    t.text("target", &ExportParams::target, "a list of gltf, unreal, unity-urp, unity-hdrp, godot",
           parseTargets,
           "the engines whose file sets to write (man/mdfbake.1, EXPORT TARGETS); repeatable "
           "on the command line");
    t.text(
        "target_names", &ExportParams::targetNames,
        "a relative path with {map}, and {target}, {scene} as wanted",
        [](std::string_view v) {
          const std::string s(v);
          const std::string problem = targetPatternProblem(s);
          if (!problem.empty()) throw scene::ParamError(problem);
          return s;
        },
        "the targets' file names: {target} the engine, {scene} the scene's name, {map} the "
        "file's map (normal, orm, ...); .png or .gltf appended");
    t.integer("occlusion_rays", &ExportParams::occlusionRays, 0, 4096,
              "azimuths a texel of the targets' ambient occlusion, the sky above each "
              "texel's horizon in each on the periodic height field (a [normal_map] file's "
              "integrated from its normals; MATH.md sections 10.8, 10.9); 0: no occlusion (1)");
    t.choice("fit", &ExportParams::fit, {"engine", "plain"},
             "the glTF's metallicRoughness and anisotropy textures (roughness_map, "
             "anisotropy_map too) and the targets' roughness and anisotropy: engine (fitted per "
             "texel so that a stock engine's glTF model comes closest to the widened lobe, and "
             "so that the mips an engine makes of level 0 come closest to each level's fit; the "
             "anisotropy extension left out where the isotropic model with the normal map fits "
             "better; MATH.md section 17) or plain (the widened lobe as glTF's pair, section "
             "10.2)");
    t.integer("gltf_bits", &ExportParams::gltfBits, 8, 16,
              "bits a channel of the glTF's PNG textures (normal, metallicRoughness, "
              "anisotropy; roughness_map and anisotropy_map too): 8 (what engines read; a "
              "normal within 0.39 degrees, MATH.md section 10.6) or 16");
    return t;
  }();
  return table;
}

std::string exportPathProblem(const std::string& key, const fs::path& path) {
  for (const OutputSpec& o : outputSpecs()) {
    if (o.key != key) continue;
    const std::string ext = lowerExtension(path);
    return std::find(o.extensions.begin(), o.extensions.end(), ext) != o.extensions.end()
               ? ""
               : o.problem;
  }
  return "not an output of the export stage";
}

std::vector<fs::path> implicitOutputsOf(const ExportRequest& r) {
  if (r.gltf.empty()) return {};
  const GltfTextures t = gltfTextures(r);
  std::vector<fs::path> out = {t.normal};
  if (r.roughnessMap.empty()) out.push_back(t.roughness);
  if (r.anisotropyMap.empty()) out.push_back(t.anisotropy);
  return out;
}

GltfMapPaths gltfMapsOf(const ExportRequest& r) {
  if (r.gltf.empty()) return {r.roughnessMap, r.anisotropyMap};
  const GltfTextures t = gltfTextures(r);
  return {t.roughness, t.anisotropy};
}

std::vector<fs::path> outputsOf(const ExportRequest& r) {
  std::vector<fs::path> out;
  for (const OutputSpec& o : outputSpecs())
    if (!(r.*o.member).empty()) out.push_back(r.*o.member);
  for (const fs::path& p : implicitOutputsOf(r)) out.push_back(p);
  for (const TargetOutput& t : targetFilesOf(r)) out.push_back(t.path);
  return out;
}

std::vector<TargetOutput> targetFilesOf(const ExportRequest& r) {
  std::vector<TargetOutput> out;
  if (r.params.target.empty()) return out;
  const fs::path dir = r.targetDir.empty() ? fs::path(".") : r.targetDir;
  for (const TargetFile& f : targetFiles(r.params.target, r.params.targetNames, dir,
                                         fs::path(sceneLabel(r.scene)).stem().string()))
    out.push_back({f.target, f.map, f.path.lexically_normal()});
  return out;
}

std::string exportKey(const ExportRequest& r) {
  const scene::Scene& s = r.scene;
  std::string k = "export\n" + exportTable().key(r.params);
  if (!s.pits) k += fmt::format("normal_map_file_directx={}\n", s.normalMapDirectX);
  if (s.pits) {
    k += scene::pitsTable().key(s.pits->params) + "given=";
    for (const std::string& g : s.pits->given) k += g + ",";
    k += "\n";
  }
  const mdf::Vec3<double> f0 = scene::sceneF0(s);
  k += fmt::format("ex={}\ney={}\nbrushing={}\n", num(s.ex), num(s.ey), num(s.brushingDeg));
  for (const OutputSpec& o : outputSpecs())
    k += fmt::format("{}={}\n", o.key, (r.*o.member).empty() ? "no" : "yes");
  if (!r.params.target.empty()) k += "scene=" + fs::path(sceneLabel(s)).stem().string() + "\n";
  if (!r.gltf.empty() || r.params.target.find("gltf") != std::string::npos) {
    k += fmt::format("f0={},{},{}\nmetal={}\nname={}\n", num(f0.x), num(f0.y), num(f0.z), s.metal,
                     gltfName(s));
    // A mesh file's contents are the bake's inputs (engine_stages.cpp); its node is here.
    if (s.meshFile.empty())
      k += fmt::format("shape={}\nradius={}\nminor_radius={}\nplane_size={}\nsegments={}\n",
                       s.shape, num(s.radius), num(s.minorRadius), num(s.planeSize), s.segments);
    else
      k += fmt::format("mesh_node={}\ncamera_set={}\n", s.meshNode, s.cameraSet);
    k += fmt::format("rotation={},{},{}\ntiling={},{}\n", num(s.rotationDeg.x),
                     num(s.rotationDeg.y), num(s.rotationDeg.z), num(s.tilingU), num(s.tilingV));
    if (s.texelDensity > 0 || s.tileSize > 0)
      k += fmt::format("texel_density={}\ntile_size={}\n", num(s.texelDensity), num(s.tileSize));
    k += fmt::format("camera={},{},{}:{},{},{}:{},{},{}\nfov={}\n", num(s.cameraPosition.x),
                     num(s.cameraPosition.y), num(s.cameraPosition.z), num(s.cameraTarget.x),
                     num(s.cameraTarget.y), num(s.cameraTarget.z), num(s.cameraUp.x),
                     num(s.cameraUp.y), num(s.cameraUp.z), num(s.fovDeg));
    const GltfTextures t = gltfTextures(r);
    k += "textures=" + relativeUri(t.normal, r.gltf) + "," + relativeUri(t.roughness, r.gltf) +
         "," + relativeUri(t.anisotropy, r.gltf) + "\n";
  }
  return k;
}

void validate(const ExportRequest& request) {
  makeJob(request);
}

StageResult runExport(const ExportRequest& r, Progress& progress) {
  Job job = makeJob(r);
  const scene::ResolvedPits& rp = job.pits;
  const auto t0 = std::chrono::steady_clock::now();
  const auto since = [](auto a) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
  };
  std::vector<std::string> computed = {"surface"};
  // The glTF's mesh first: a bad mesh fails before any drawing.
  std::optional<render::LoadedMesh> meshFile;
  const bool gltfTarget = std::any_of(job.targets.begin(), job.targets.end(),
                                      [](const TargetFile& f) { return f.map == "gltf"; });
  if ((!r.gltf.empty() || gltfTarget) && !r.scene.meshFile.empty())
    meshFile = sceneMeshFile(r.scene);

  // The surface: the pits stage's pits, drawn with their moments (or the bake's).
  std::shared_ptr<SurfaceSource> source = r.surface;
  if (!source && r.scene.pits) source = std::make_shared<SurfaceSource>(rp, SurfaceChannels{});
  if (!source) source = std::make_shared<SurfaceSource>(r.scene.normalMapFile, rp.directx);
  source->need(exportChannels(r));
  const std::shared_ptr<const PlacedPits> placed = source->placed(progress);
  const size_t pitCount = placed->field ? placed->field->size() : 0;
  const double placeSeconds = since(t0);
  const auto t1 = std::chrono::steady_clock::now();
  std::shared_ptr<const Surface> drawn = source->drawn(progress);
  // The subcommand's own surface (no other stage shares it) is moved, not copied.
  scratch::RasterMaps own;
  if (!r.surface) own = source->take(std::move(drawn));
  const std::vector<float>& heights = r.surface ? drawn->maps.height : own.height;
  scratch::SurfaceMap surface = r.surface ? scratch::surfaceFromRaster(drawn->maps)
                                          : scratch::surfaceFromRaster(std::move(own));
  const int w = surface.width, h = surface.height;
  if (!r.scene.pits) checkSize(job, w, h);
  const double drawSeconds = since(t1);

  ExportWriter out(r, job, progress, w, h);
  StageResult result;
  if (meshFile) {
    result.read.push_back(r.scene.meshFile);
    result.read.insert(result.read.end(), meshFile->buffers.begin(), meshFile->buffers.end());
  }

  // The lobes, and the files made of them.
  double lobeSeconds = 0, writeSeconds = 0;
  if (job.wantLobes) {
    const auto t2 = std::chrono::steady_clock::now();
    progress.step("lobes");
    advance(progress, 0);
    scratch::MaterialMaps lobes = scratch::materialMaps(surface, job.base);
    computed.push_back("lobes");
    // The glTF's two textures: the lobes as they are, or fitted for a stock engine.
    // Fitted on every level an engine's box mips reach (MATH.md 17.6), the targets too.
    std::optional<scratch::FittedMaps> fitted;
    std::vector<scratch::SurfaceMap> fitChain;
    if (r.params.fit == "engine" && (!r.roughnessMap.empty() || !r.anisotropyMap.empty() ||
                                     !r.gltf.empty() || !job.targets.empty())) {
      fitChain = boxMipChain(std::move(surface));
      fitted = gltfFit(fitChain, job.base);
      job.anisotropyExtension = fitted->model == scratch::StockModel::Extension;
      computed.push_back("fit");
    }
    if (fitted && job.targets.empty()) surface = std::move(fitChain[0]);  // held for the fit
    lobeSeconds = since(t2);
    advance(progress, 1);
    const auto tw = std::chrono::steady_clock::now();
    progress.step("writing");
    out.writeLobes(fitted ? fitted->gltf : lobes.gltf, lobes, fitted.has_value());
    if (!job.targets.empty()) {
      EngineTexels engine =
          engineTexels(w, h, fitChain.empty() ? surface.normal : fitChain[0].normal, lobes.gltf);
      if (fitted) {
        fitTargets(engine, job.targets, fitChain, job.base, *fitted, job.anisotropyRotation);
        surface = std::move(fitChain[0]);  // the chain held it for the fit
      }
#ifdef MDF_HAVE_EMBREE
      if (r.params.occlusionRays > 0) {
        progress.step("occlusion");
        render::OcclusionInput oi;
        oi.width = w;
        oi.height = h;
        // A normal map file's height: its normals integrated (MATH.md 10.8).
        const std::vector<float> integrated =
            r.scene.pits
                ? std::vector<float>()
                : render::integrateNormals(w, h, surface.normal, scratch::kDefaultMaxSlope);
        oi.heights = r.scene.pits ? heights.data() : integrated.data();
        oi.normals = surface.normal.data();
        oi.rays = int(r.params.occlusionRays);
        oi.seed = r.scene.pits ? r.scene.pits->params.seed : 1;
        oi.progress = [&](double f) { return progress.update(f); };
        engine.occlusion = render::ambientOcclusion(oi);
        if (engine.occlusion.empty()) throw Interrupted();
        computed.push_back("occlusion");
      }
#endif
      out.writeTargets(engine, meshFile);
      computed.push_back("targets");
    }
    writeSeconds += since(tw);
  }
  if (!r.gltf.empty()) {
    const auto tn = std::chrono::steady_clock::now();
    out.writeGltfNormal(surface);
    writeSeconds += since(tn);
  }

  // The mip chain, and the files made of it.
  double mipSeconds = 0;
  int mipLevels = 0;
  if (job.wantMips) {
    progress.step("mips");
    advance(progress, 0);
    const auto tm = std::chrono::steady_clock::now();
    if (r.momentsMips.empty()) {  // the normals alone are written: their mean is what filters
      surface.moments.clear();
      surface.moments.shrink_to_fit();
    }
    const std::vector<scratch::SurfaceMap> chain =
        scratch::surfaceMips(std::move(surface), {job.filter});
    computed.push_back("mips");
    mipLevels = int(chain.size());
    mipSeconds = since(tm);
    advance(progress, 1);
    progress.step("writing");
    const auto tw = std::chrono::steady_clock::now();
    out.writeMips(chain);
    if (!r.normalKtx2.empty() && job.encoding == render::NormalEncoding::Bc5)
      computed.push_back("bc5");
    writeSeconds += since(tw);
  }

  if (!r.gltf.empty()) {
    const auto tg = std::chrono::steady_clock::now();
    out.writeGltf(meshFile);
    computed.push_back("gltf");
    writeSeconds += since(tg);
  }
  if (!progress.update(1)) throw Interrupted();
  const auto tc = std::chrono::steady_clock::now();
  out.commit();
  writeSeconds += since(tc);

  result.wrote = out.written;
  result.summary = {{"command", "export"},
                    {"width", w},
                    {"height", h},
                    {"pits", pitCount},
                    {"mipLevels", mipLevels},
                    {"normalFormat", r.params.normalFormat},
                    {"computed", computed},
                    {"anisotropyRotation", job.anisotropyRotation},
                    {"outputs", out.files()},
                    {"placeSeconds", placeSeconds},
                    {"drawSeconds", drawSeconds},
                    {"lobeSeconds", lobeSeconds},
                    {"mipSeconds", mipSeconds},
                    {"writeSeconds", writeSeconds},
                    {"totalSeconds", since(t0)}};
  return result;
}

}  // namespace bake
