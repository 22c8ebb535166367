// The lut stage (bake/lut.h): mdf::tabulate written as an EXR of layout v1.
#include "bake/lut.h"

#include <fmt/format.h>

#include <atomic>
#include <chrono>

#include "files/atomic_file.h"
#include "oiio/image_io.h"
#include "stage_util.h"

namespace bake {

namespace {

scene::ResolvedLut resolve(const LutRequest& r) {
  try {
    return scene::resolveLut(r.params);
  } catch (const scene::ParamConflict& e) {
    throw InputError(scene::lutTable().flagMessage(r.params, e));
  }
}

}  // namespace

std::vector<fs::path> outputsOf(const LutRequest& r) {
  if (r.output.empty()) return {};
  return {r.output};
}

void validate(const LutRequest& r) {
  if (r.output.empty()) throw InputError("-o/--output: give the EXR file to write");
  if (r.output.extension() != ".exr")
    throw InputError("-o " + r.output.string() + ": a LUT is written as OpenEXR (.exr)");
  try {
    render::checkWritable(r.output);
  } catch (const std::runtime_error& e) {
    throw InputError(std::string("-o ") + e.what());
  }
  const scene::ResolvedLut lut = resolve(r);
  // Before anything is allocated (scene::ResolvedLut::bytes, from measured peaks).
  checkMemory(fmt::format("--delta-res {} --h-res {}", lut.layout.deltaRes, lut.layout.hRes),
              lut.bytes);
}

StageResult runLut(const LutRequest& r, Progress& progress) {
  validate(r);
  const scene::ResolvedLut lut = resolve(r);
  const scene::LutParams& p = r.params;
  const auto t0 = std::chrono::steady_clock::now();
  progress.step("tabulating");
  std::atomic<bool> stop{false};
  mdf::TabulateOptions options;
  options.progress = [&](double f) {
    if (!progress.update(f)) stop = true;
    return !stop.load();
  };
  mdf::LutImage table = mdf::tabulate(lut.content, lut.variant, {p.ex, p.ey}, lut.layout, options);
  if (table.pixels.empty() || stop || !progress.update(1)) throw Interrupted();
  const double bakeSeconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  render::FloatImage image;
  image.width = image.height = int(lut.layout.side());
  image.channels = table.channels;
  image.pixels = std::move(table.pixels);
  image.channelNames = lut.content == mdf::LutContent::Mdf
                           ? std::vector<std::string>{"Y"}
                           : std::vector<std::string>{"R", "G", "B"};
  const std::string variant = lut.content == mdf::LutContent::Mdf ? p.variant : "warp";
  image.attributes = {
      {"mdfbake:layout", "v1"},
      {"mdfbake:content", std::string(mdf::lutContentName(lut.content))},
      {"mdfbake:variant", variant},
      {"mdfbake:ex", scene::detail::toText(p.ex)},
      {"mdfbake:ey", scene::detail::toText(p.ey)},
      {"mdfbake:deltaRes", std::to_string(lut.layout.deltaRes)},
      {"mdfbake:hRes", std::to_string(lut.layout.hRes)},
      {"mdfbake:version", MDFBAKE_VERSION},
  };
  render::OutputSet set;
  render::writeImage(set, r.output, image,
                     {p.half ? render::PixelType::Half : render::PixelType::Float, p.compression});
  commitOutputs(set);
  StageResult result;
  result.wrote = {r.output};
  result.summary = {
      {"command", "lut"},     {"output", r.output.string()},     {"content", p.content},
      {"variant", variant},   {"deltaRes", lut.layout.deltaRes}, {"hRes", lut.layout.hRes},
      {"width", image.width}, {"height", image.height},          {"bakeSeconds", bakeSeconds}};
  return result;
}

}  // namespace bake
