// contact_sheet.png (writeReportContactSheet, bake/report.h) and the sheet report.html
// inlines: images and error heat maps, with the heat maps' colour bar and scale.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "oiio/canvas.h"
#include "oiio/contact_sheet.h"
#include "oiio/image_io.h"
#include "report/common.h"
#include "report/figures.h"

namespace bake {

namespace {

using render::FloatImage;

// Heat map of |I - R| (luminance) in units of `scale`, through the inferno colour map.
FloatImage heatMap(const FloatImage& image, const FloatImage& reference, double scale,
                   bool sqrtOfImage = false) {
  const int W = reference.width, H = reference.height;
  std::vector<float> v(size_t(W) * H);
  for (size_t k = 0; k < v.size(); ++k) {
    const double e = sqrtOfImage
                         ? std::sqrt(std::max(luminance(&image.pixels[k * image.channels]), 0.0))
                         : std::abs(luminance(&image.pixels[k * image.channels]) -
                                    luminance(&reference.pixels[k * reference.channels]));
    v[k] = float(std::clamp(e / scale, 0.0, 1.0));
  }
  return render::colorMap(v, W, H, "inferno");
}

// The colour bar of the heat maps as a contact-sheet cell (width × height): the ramp in
// the top half, its scale (0, half, full, in linear radiance units) below.
FloatImage colourBarCell(int width, int height, double scale, const fs::path& font) {
  using AX = render::Canvas::Align;
  const int rampH = std::max(1, height / 2);
  const int n = width;
  std::vector<float> ramp(size_t(n) * size_t(rampH));
  for (int y = 0; y < rampH; ++y)
    for (int x = 0; x < n; ++x) ramp[size_t(y) * n + x] = n > 1 ? float(x) / float(n - 1) : 0.0f;
  render::Canvas img;
  img.width = width;
  img.height = height;
  img.background = {0.12f, 0.12f, 0.12f};
  img.image(0, 0, render::colorMap(ramp, n, rampH, "inferno"));
  const int size = std::clamp(width / 10, 7, 16);
  // Three ticks where they fit side by side, else the two ends.
  std::vector<std::pair<double, AX>> ticks = {{0, AX::Left}, {1, AX::Right}};
  if (width >= 120) ticks.insert(ticks.begin() + 1, {0.5, AX::Center});
  for (const auto& [f, align] : ticks)
    img.text(int(f * (width - 1)), rampH + size + 2, fmt::format("{:.3g}", f * scale), size,
             {0.9f, 0.9f, 0.9f}, align);
  return render::rasterize(img, font);
}

// A cell of the sheet's background colour: the rows then start on a new line of the grid.
FloatImage emptyCell(int width, int height) {
  FloatImage cell;
  cell.width = width;
  cell.height = height;
  cell.channels = 3;
  cell.pixels.assign(size_t(width) * height * 3, 0.12f);
  return cell;
}

}  // namespace

double heatScale(const ReportData& d) {
  const FloatImage& ref = d.referenceRadiance;
  double maxLum = 0;
  for (size_t k = 0; k < size_t(ref.width) * ref.height; ++k)
    maxLum = std::max(maxLum, luminance(&ref.pixels[k * ref.channels]));
  return std::max(0.1 * maxLum, 1e-12);
}

FloatImage contactSheet(const ReportData& d, std::string* warning) {
  const FloatImage& ref = d.referenceRadiance;
  const double scale = heatScale(d);
  const bool shading = reportVerdict(d).geometryDominates;
  const FloatImage& against = shading ? d.referenceShadingOnlyRadiance : ref;
  std::vector<FloatImage> display;
  std::vector<std::string> labels;
  display.push_back(render::toneMapToSrgb(ref, d.exposure));
  labels.push_back(fmt::format("reference {} spp", d.params.spp));
  display.push_back(heatMap(d.referenceVarianceImage, ref, scale, true));
  labels.push_back("reference noise (1 sigma)");
  display.push_back(colourBarCell(ref.width, ref.height, scale, render::defaultFontPath()));
  labels.push_back(fmt::format("heat scale 0 to {:.3g}", scale));
  if (!d.referenceShadingOnly.empty()) {
    display.push_back(render::toneMapToSrgb(d.referenceShadingOnlyRadiance, d.exposure));
    labels.push_back("shading-only reference");
  } else {
    display.push_back(emptyCell(ref.width, ref.height));
    labels.push_back("");
  }
  for (const ReportRow& r : d.rows) {
    display.push_back(render::toneMapToSrgb(r.pixels, d.exposure));
    labels.push_back(r.id);
    display.push_back(heatMap(r.pixels, against, scale));
    labels.push_back(shading ? fmt::format("|error| shading {:.3f}", r.shadingRelRmse)
                             : fmt::format("|error| rel {:.3f}", r.relRmse));
  }
  std::vector<render::ContactSheetCell> cells;
  for (size_t k = 0; k < display.size(); ++k) cells.push_back({&display[k], labels[k]});
  return render::makeContactSheet(
      cells, render::autoColumns(2),  // an image beside its heat map
      fmt::format("{}: heat maps |L - L_ref| (luminance) against the {}reference, inferno, 0 to "
                  "{:.3g} (10% of the reference's peak)",
                  d.sceneName, shading ? "shading-only " : "", scale),
      render::defaultFontPath(), warning);
}

std::string writeReportContactSheet(const ReportData& d, render::OutputSet& set,
                                    const fs::path& path) {
  std::string warning;
  render::writeImage(set, path, contactSheet(d, &warning), {render::PixelType::UInt8, "zip"});
  return warning;
}

}  // namespace bake
