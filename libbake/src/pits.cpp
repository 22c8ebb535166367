// The pits stage (bake/pits.h): libscratch's pit set and rasterisation (Kang 2010,
// section 2.4; MATH.md section 7) written through render::ImageRowWriter.
#include "bake/pits.h"

#include <fmt/format.h>

#include <cctype>
#include <chrono>
#include <map>
#include <memory>

#include "files/atomic_file.h"
#include "oiio/image_io.h"
#include "oiio/image_stream.h"
#include "scratch/raster.h"
#include "stage_util.h"

namespace bake {

namespace {

enum class Format { Png, Tiff, Exr };

struct Output {
  std::string map;     // normal, height, ids, mask, moments
  std::string option;  // the flag that names it
  fs::path path;
  Format format;
  render::PixelType type;
};

std::string typeName(render::PixelType t) {
  switch (t) {
    case render::PixelType::UInt8:
      return "uint8";
    case render::PixelType::UInt16:
      return "uint16";
    case render::PixelType::Half:
      return "half";
    case render::PixelType::Float:
      return "float";
  }
  return "float";
}

std::string valueText(double v) {
  return scene::detail::toText(v == 0 ? 0.0 : v);
}

// The largest id a format holds exactly.
uint64_t idCapacity(const Output& out) {
  return out.format == Format::Exr              ? (1u << 24)
         : out.type == render::PixelType::UInt8 ? 255u
                                                : 65535u;
}

struct Job {
  scene::ResolvedPits pits;
  std::vector<Output> outputs;
};

Job makeJob(const PitsRequest& r) {
  Job job;
  job.pits = r.pits;
  const scene::PitsParams& p = job.pits.params;
  const auto add = [&](const std::string& map, const std::string& option, const fs::path& path) {
    if (path.empty()) return;
    std::string ext = path.extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    Format format;
    if (ext == ".png")
      format = Format::Png;
    else if (ext == ".tif" || ext == ".tiff")
      format = Format::Tiff;
    else if (ext == ".exr")
      format = Format::Exr;
    else
      throw InputError(
          fmt::format("{} {}: write .png (8 or 16 bit), .tif (8 or 16 bit) or .exr (half or float)",
                      option, path.string()));
    Output out{map, option, path, format, render::PixelType::Float};
    if (format == Format::Exr)
      out.type = (p.exrType == "float" || map == "ids") ? render::PixelType::Float
                                                        : render::PixelType::Half;
    else
      out.type = p.bits == 8 ? render::PixelType::UInt8 : render::PixelType::UInt16;
    if (map == "moments" && format != Format::Exr)
      throw InputError(fmt::format("{} {}: the slope moments (5 channels) are written as .exr",
                                   option, path.string()));
    for (const Output& other : job.outputs)
      if (fs::absolute(other.path).lexically_normal() == fs::absolute(path).lexically_normal())
        throw InputError(
            fmt::format("{} and {} name the same file {}", other.option, option, path.string()));
    job.outputs.push_back(out);
  };
  add("normal", "-o", r.normalMap);
  add("height", "--height", r.height);
  add("ids", "--ids", r.ids);
  add("mask", "--mask", r.mask);
  add("moments", "--moments", r.moments);
  if (job.outputs.empty())
    throw InputError(
        "nothing to write: give -o (the normal map) and/or --height, --ids, --mask, --moments");
  // An id map holds the count exactly or is refused (checked again once the count is known).
  if (!job.pits.generate.coverage)
    for (const Output& out : job.outputs)
      if (out.map == "ids" && job.pits.generate.count > idCapacity(out))
        throw InputError(
            fmt::format("--ids {}: {} pits do not fit: this format holds ids up to {}{}",
                        out.path.string(), job.pits.generate.count, idCapacity(out),
                        out.format == Format::Exr ? "" : " (use .exr: up to 16777216)"));
  for (const Output& out : job.outputs) {
    try {
      render::checkWritable(out.path);
    } catch (const std::runtime_error& e) {
      throw InputError(out.option + " " + e.what());
    }
  }
  return job;
}

// The command line that rebuilds the files (ImageDescription: TIFF keeps no other).
std::string recipe(const Job& job) {
  const scene::ResolvedPits& r = job.pits;
  const scene::PitsParams& p = r.params;
  std::string s = fmt::format("mdfbake pits --size {}x{}", r.width, r.height);
  if (r.generate.coverage)
    s += " --coverage " + valueText(*r.generate.coverage);
  else
    s += fmt::format(" --count {}", r.generate.count);
  const bool brushed = r.distribution.orientation == scratch::Orientation::Brushed;
  s += fmt::format(" --radius {} --radius-dist {} --depth {} --stretch {} --orientation {}",
                   r.radiusText, p.radiusDist, r.depthText, r.stretchText, p.orientation);
  if (brushed) s += fmt::format(" --angle={} --jitter={}", r.angleText, r.jitterText);
  s += fmt::format(" --placement {}", p.placement);
  if (p.placement == "blue-noise") s += fmt::format(" --relax-iterations {}", p.relaxIterations);
  s += fmt::format(" --samples {}{} --convention {} --seed {}", r.samples,
                   p.centredSamples ? " --centred-samples" : "", p.convention, p.seed);
  return s;
}

// The header of one output: channels, and what its values mean (mdfbake:encoding).
render::ImageHeader headerFor(const Output& out, const Job& job, double maxDepth,
                              std::map<std::string, std::string> attributes) {
  render::ImageHeader h;
  h.width = job.pits.width;
  h.height = job.pits.height;
  const bool integer = out.format != Format::Exr;
  if (out.map == "normal") {
    h.channels = 3;
    attributes["mdfbake:encoding"] =
        std::string(job.pits.params.normalLength == "mean"
                        ? "RGB = (n + 1) / 2, n the mean of the sub-samples' unit normals "
                          "(length kept), tangent space, "
                        : "RGB = (n + 1) / 2, n the mean of the sub-samples' unit normals "
                          "renormalised (unit length), tangent space, ") +
        (job.pits.directx ? "DirectX (green down: G = (1 - n.y) / 2)" : "OpenGL (green up)");
  } else if (out.map == "height") {
    h.channels = 1;
    h.channelNames = {"Y"};
    const double scale = maxDepth > 0 ? maxDepth : 1;
    attributes["mdfbake:heightScale"] = valueText(scale);
    attributes["mdfbake:encoding"] =
        integer ? fmt::format("Y = 1 + H / {} (H in tile units, <= 0; 1 is the uncarved surface)",
                              valueText(scale))
                : "Y = H in tile units (<= 0; 0 is the uncarved surface)";
  } else if (out.map == "mask") {
    h.channels = 1;
    h.channelNames = {"Y"};
    attributes["mdfbake:encoding"] = "Y = share of the texel's sub-samples that a pit carves";
  } else if (out.map == "ids") {
    h.channels = 1;
    h.channelNames = {integer ? "Y" : "id"};
    attributes["mdfbake:encoding"] =
        integer ? fmt::format(
                      "pit index + 1 = value * {} (0: no pit); the pit that carves most of the "
                      "texel's sub-samples",
                      out.type == render::PixelType::UInt8 ? 255 : 65535)
                : "pit index + 1 (0: no pit); the pit that carves most of the texel's sub-samples";
  } else {  // moments: in the order OpenEXR keeps channels (sorted by name), so that a
            // reader by index gets what the names say
    h.channels = 5;
    h.channelNames = {"slope.x", "slope.y", "slope.xx", "slope.xy", "slope.yy"};
    attributes["mdfbake:encoding"] = fmt::format(
        "slope.x = E[sx], slope.y = E[sy], slope.xx = E[sx^2], slope.xy = E[sx sy], slope.yy = "
        "E[sy^2] of the slope s = (n.x / n.z, n.y / n.z) = -grad H over the texel's sub-samples, "
        "|s| limited to {} ({} convention)",
        valueText(scratch::kDefaultMaxSlope),
        job.pits.directx ? "DirectX: y down" : "OpenGL: y up");
  }
  attributes["mdfbake:map"] = out.map;
  h.attributes = std::move(attributes);
  return h;
}

// One band of rows of one output, in the file's encoding.
std::vector<float> bandPixels(const Output& out, const scratch::RasterMaps& maps, const Job& job,
                              double maxDepth) {
  const size_t texels = size_t(maps.width) * size_t(maps.rows);
  const bool integer = out.format != Format::Exr;
  std::vector<float> p;
  if (out.map == "normal") {
    p.resize(texels * 3);
    const float flipY = job.pits.directx ? -1.0f : 1.0f;
    for (size_t t = 0; t < texels; ++t) {
      p[3 * t] = 0.5f * (maps.normal[3 * t] + 1);
      p[3 * t + 1] = 0.5f * (flipY * maps.normal[3 * t + 1] + 1);
      p[3 * t + 2] = 0.5f * (maps.normal[3 * t + 2] + 1);
    }
  } else if (out.map == "height") {
    p.resize(texels);
    const double scale = maxDepth > 0 ? maxDepth : 1;
    for (size_t t = 0; t < texels; ++t)
      p[t] = integer ? float(1 + maps.height[t] / scale) : maps.height[t];
  } else if (out.map == "mask") {
    p = maps.coverage;
  } else if (out.map == "ids") {
    p.resize(texels);
    const double scale = !integer ? 1.0 : out.type == render::PixelType::UInt8 ? 255.0 : 65535.0;
    for (size_t t = 0; t < texels; ++t) p[t] = float(double(maps.ids[t]) / scale);
  } else {  // moments: libscratch's x, y, xx, yy, xy as the file's x, y, xx, xy, yy
    p.resize(texels * 5);
    const float flipY = job.pits.directx ? -1.0f : 1.0f;  // DirectX flips y, and so xy
    for (size_t t = 0; t < texels; ++t) {
      const float* m = &maps.moments[5 * t];
      float* q = &p[5 * t];
      q[0] = m[0];
      q[1] = flipY * m[1];
      q[2] = m[2];
      q[3] = flipY * m[4];
      q[4] = m[3];
    }
  }
  return p;
}

}  // namespace

SurfaceChannels channelsOf(const PitsRequest& r) {
  return {!r.height.empty(), !r.ids.empty(), !r.mask.empty(), !r.moments.empty()};
}

std::vector<fs::path> outputsOf(const PitsRequest& r) {
  std::vector<fs::path> out;
  for (const fs::path* p : {&r.normalMap, &r.height, &r.ids, &r.mask, &r.moments})
    if (!p->empty()) out.push_back(*p);
  return out;
}

void validate(const PitsRequest& request) {
  makeJob(request);
}

StageResult runPits(const PitsRequest& request, Progress& progress) {
  const Job job = makeJob(request);
  const scene::ResolvedPits& rp = job.pits;
  const scene::PitsParams& p = rp.params;
  const auto t0 = std::chrono::steady_clock::now();
  std::shared_ptr<SurfaceSource> source = request.surface;
  if (!source) source = std::make_shared<SurfaceSource>(rp, channelsOf(request), false);
  source->need(channelsOf(request));
  const std::shared_ptr<const PlacedPits> placed = source->placed(progress);
  const scratch::GenerateReport& generated = placed->generated;
  const scratch::PitField& field = *placed->field;
  for (const Output& out : job.outputs)
    if (out.map == "ids" && field.size() > idCapacity(out))
      throw InputError(
          fmt::format("--ids {}: the {} pits do not fit: this format holds ids up to {}",
                      out.path.string(), field.size(), idCapacity(out)));
  const auto t1 = std::chrono::steady_clock::now();

  // Every generation parameter, in every file (TIFF keeps only ImageDescription: the
  // recipe there rebuilds the file). Nothing that depends on the time or the directory.
  const bool brushed = rp.distribution.orientation == scratch::Orientation::Brushed;
  const std::map<std::string, std::string> attributes = {
      {"ImageDescription", recipe(job)},
      {"mdfbake:command", "pits"},
      {"mdfbake:version", MDFBAKE_VERSION},
      {"mdfbake:preset", p.preset == "none" ? "" : p.preset},
      {"mdfbake:size", fmt::format("{}x{}", rp.width, rp.height)},
      {"mdfbake:count", std::to_string(field.size())},
      {"mdfbake:coverage", valueText(generated.coverage)},
      {"mdfbake:coverageTarget", rp.generate.coverage ? valueText(*rp.generate.coverage) : ""},
      {"mdfbake:radius", rp.radiusText},
      {"mdfbake:radiusDist", p.radiusDist},
      {"mdfbake:depth", rp.depthText},
      {"mdfbake:stretch", rp.stretchText},
      {"mdfbake:orientation", brushed ? "brushed" : "random"},
      {"mdfbake:angle", rp.angleText},
      {"mdfbake:jitter", rp.jitterText},
      {"mdfbake:placement", p.placement},
      {"mdfbake:relaxIterations", std::to_string(p.relaxIterations)},
      {"mdfbake:samples", fmt::format("{}x{}", rp.samples, rp.samples)},
      {"mdfbake:samplePattern", p.centredSamples ? "centred" : "jittered"},
      {"mdfbake:convention", p.convention},
      {"mdfbake:seed", std::to_string(p.seed)},
      {"mdfbake:units",
       "tile units (the tile is the unit square of u, v); angles in degrees from +u"},
  };

  // Bands of rows: each drawn while the writers' threads encode the previous one. A
  // band of at least 128 rows keeps several EXR chunks (16 rows) per write, which
  // OpenEXR compresses in parallel.
  std::vector<std::unique_ptr<render::ImageRowWriter>> writers;
  for (const Output& out : job.outputs)
    writers.push_back(std::make_unique<render::ImageRowWriter>(
        out.path, headerFor(out, job, field.maxDepth(), attributes),
        render::WriteOptions{out.type, "zip"}));
  double rasterSeconds = 0;
  auto b0 = std::chrono::steady_clock::now();
  source->forEachBand(progress, 128, [&](int y, int y1, const scratch::RasterMaps& maps) {
    rasterSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - b0).count();
    for (size_t k = 0; k < job.outputs.size(); ++k)
      writers[k]->write(y, y1 - y, bandPixels(job.outputs[k], maps, job, field.maxDepth()));
    b0 = std::chrono::steady_clock::now();
  });
  // Every map of the run goes into place together, after all are written: a failure or
  // an interrupt leaves the previous set whole.
  render::OutputSet set;
  for (auto& w : writers) w->finish(set);
  commitOutputs(set);
  const auto t3 = std::chrono::steady_clock::now();
  const auto seconds = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };

  StageResult result;
  nlohmann::json files = nlohmann::json::array();
  for (const Output& out : job.outputs) {
    result.wrote.push_back(out.path);
    files.push_back({{"map", out.map}, {"path", out.path.string()}, {"type", typeName(out.type)}});
  }
  result.summary = {{"command", "pits"},
                    {"width", rp.width},
                    {"height", rp.height},
                    {"pits", field.size()},
                    {"coverage", generated.coverage},
                    {"samples", rp.samples},
                    {"seed", p.seed},
                    {"convention", p.convention},
                    {"outputs", files},
                    {"placeSeconds", seconds(t0, t1)},
                    {"rasterSeconds", rasterSeconds},
                    {"totalSeconds", seconds(t0, t3)}};
  return result;
}

}  // namespace bake
