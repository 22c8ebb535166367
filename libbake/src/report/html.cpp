// report.html (writeReportHtml, bake/report.h): the report on one self-contained page, the
// plot, the colour bar and the contact sheet inlined as data URIs.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "oiio/image_io.h"
#include "report/common.h"
#include "report/figures.h"

// tinygltf's base64 encoder (René Nyffenegger's, padded with '='), exported by libtinygltf,
// which the export stage links; tiny_gltf.h declares it only in its implementation part.
// Not OpenImageIO's Strutil::base64_encode: the program loads OpenImageIO only on first
// use (adapters/oiio/src/oiio_backend.h), and linking OpenImageIO_Util would load it and what
// it pulls in at every start.
namespace tinygltf {
std::string base64_encode(unsigned char const* bytes, unsigned int length);
}

namespace bake {

namespace {

using render::FloatImage;

std::string base64(const void* data, size_t size) {
  return tinygltf::base64_encode(static_cast<const unsigned char*>(data), unsigned(size));
}

// A PNG data URI of an sRGB image in [0, 1], encoded in memory (8 bits).
std::string pngDataUri(const FloatImage& img) {
  const std::vector<uint8_t> bytes =
      render::encodeImageToMemory(img, "png", {render::PixelType::UInt8});
  return "data:image/png;base64," + base64(bytes.data(), bytes.size());
}

std::string svgDataUri(const std::string& svg) {
  return "data:image/svg+xml;base64," + base64(svg.data(), svg.size());
}

// The heat maps' colour bar as SVG: the inferno ramp and five ticks of its scale.
std::string colourBarSvg(double scale) {
  const int W = 560, H = 70, x0 = 20, w = 520;
  std::string s = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} "
      "{1}\" font-family=\"DejaVu Sans, Verdana, sans-serif\"><defs><linearGradient id=\"g\">",
      W, H);
  std::vector<float> at(11);
  for (size_t k = 0; k < at.size(); ++k) at[k] = float(k) / 10;
  const FloatImage stops = render::colorMap(at, int(at.size()), 1, "inferno");
  for (size_t k = 0; k < at.size(); ++k) {
    auto c = [&](int i) {
      return int(std::lround(std::clamp(stops.pixels[k * 3 + size_t(i)], 0.f, 1.f) * 255));
    };
    s += fmt::format("<stop offset=\"{}\" stop-color=\"rgb({},{},{})\"/>", double(k) / 10, c(0),
                     c(1), c(2));
  }
  s += fmt::format(
      "</linearGradient></defs><rect x=\"{}\" y=\"4\" width=\"{}\" height=\"24\" "
      "fill=\"url(#g)\"/>",
      x0, w);
  for (int t = 0; t <= 4; ++t) {
    const double x = x0 + w * t / 4.0;
    s += fmt::format(
        "<line x1=\"{0}\" y1=\"28\" x2=\"{0}\" y2=\"34\" stroke=\"black\"/><text x=\"{0}\" "
        "y=\"48\" font-size=\"13\" text-anchor=\"middle\">{1:.3g}</text>",
        x, scale * t / 4);
  }
  s += fmt::format(
      "<text x=\"{}\" y=\"65\" font-size=\"12\" text-anchor=\"middle\">|L − L_ref|, luminance "
      "(linear radiance; full scale 10% of the reference's peak)</text></svg>",
      x0 + w / 2);
  return s;
}

}  // namespace

void writeReportHtml(const ReportData& d, render::OutputSet& set, const fs::path& path) {
  const Verdict& v = reportVerdict(d);
  const double gouraud = gouraudSeconds(d);
  auto e = [](const std::string& t) { return xmlEscape(t); };
  std::string h =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>mdfbake "
      "report: " +
      e(d.sceneName) +
      "</title>\n<style>body{font-family:'DejaVu Sans',Verdana,sans-serif;margin:2em;max-width:"
      "1200px;color:#1a1a1a}table{border-collapse:collapse;font-size:13px;margin:1em "
      "0}td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}td:first-child,th:first-"
      "child{text-align:left}tr.pareto td{background:#fde8e4}img{max-width:100%;display:block;"
      "margin:1em 0}li{margin:.3em 0}</style>\n</head><body>\n";
  h += "<h1>mdfbake report: " + e(d.sceneName) + "</h1>\n<p>" + e(d.sceneTitle) + "</p>\n";
  h += "<h2>Verdict</h2>\n<ul>\n";
  for (const std::string& s : v.plainSentences) h += "<li>" + e(s) + "</li>\n";
  h += "</ul>\n<h3>How the verdict was reached</h3>\n<ul>\n<li>" + e(v.rankingSentence) + "</li>\n";
  h += "<li>" + e(v.frontSentence) + "</li>\n";
  for (const std::string& b : v.budgetSentences) h += "<li>" + e(b) + "</li>\n";
  h += "<li>" + e(v.timerSentence) + "</li>\n</ul>\n";
  if (!d.stability.is_null())
    h += fmt::format(
        "<p><b>Stability</b> (MATH.md section 8): {} cases, {} NaN/Inf, worst error against "
        "double off the rim {:.3g} ({}); the sweeps are in <a "
        "href=\"stability.md\">stability.md</a>.</p>\n",
        d.stabilityCases, d.stabilityNonFinite, d.stabilityWorst, e(d.stabilityWorstAt));
  h += "<h2>Error against frame time</h2>\n<img alt=\"plot\" src=\"" +
       svgDataUri(errorTimePlotSvg(plotPoints(d, v), plotText(d, v))) + "\">\n";
  h += fmt::format(
      "<h2>Rows</h2>\n<p>Image {0}x{0}; reference {1} spp; preview {2}. Pareto and rank by "
      "{3}; Pareto rows shaded.</p>\n<table><tr><th>row</th><th>filter</th><th>frame ms</th><th>vs "
      "nmap</th><th>vs Gouraud</th><th>bake ms</th><th>rel. RMSE</th><th>shading "
      "rel. RMSE</th><th>max error</th><th>highlight rel. RMSE</th><th>PSNR "
      "dB</th><th>Pareto</th><th>rank</th></tr>\n",
      d.params.size, d.params.spp, e(d.gl), v.rankedBy);
  for (size_t k = 0; k < d.rows.size(); ++k) {
    const ReportRow& r = d.rows[k];
    h += fmt::format(
        "<tr{}><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.4f}</td>"
        "<td>{:.4f}</td><td>{:.4f}</td><td>{:.4f}</td><td>{:.2f}</td><td>{}</td><td>{}</td></tr>\n",
        v.pareto[k] ? " class=\"pareto\"" : "", e(r.id), e(r.filter), fmtMs(r.frameSeconds),
        fmtRatio(v.vsBaseline[k]), fmtRatio(gouraud > 0 ? r.frameSeconds / gouraud : NAN),
        r.bakeSeconds > 0 ? fmt::format("{:.1f}", 1e3 * r.bakeSeconds) : "", r.relRmse,
        r.shadingRelRmse, r.maxError, r.highlightRelRmse, r.psnrDb, v.pareto[k] ? "yes" : "",
        v.rank[k]);
  }
  h += "</table>\n";
  if (!d.referenceShadingOnly.empty())
    h += fmt::format(
        "<p>The real geometry (parallax, masking, shadows) moves the reference {:.4f} (rel. "
        "RMSE) from the shading-only reference, what an exact normal map gives.</p>\n",
        d.geometryRelRmse);
  if (!d.convergence.empty()) {
    h += "<h2>The reference's convergence</h2>\n<table><tr><th>spp</th><th>seconds</th><th>rel. "
         "RMSE against the final</th></tr>\n";
    for (const ConvergenceRow& c : d.convergence)
      h += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td></tr>\n", c.spp,
                       c.cached ? std::string("(cached)") : fmt::format("{:.2f}", c.seconds),
                       c.spp == d.params.spp ? "—" : fmt::format("{:.4f}", c.relRmse));
    h += "</table>\n";
  }
  std::string warning;
  const FloatImage sheet = contactSheet(d, &warning);
  // Small sheets (small reports) enlarged up to 4×, pixels kept sharp.
  const int zoom = std::clamp(1100 / std::max(sheet.width, 1), 1, 4);
  h += fmt::format(
      "<h2>Images and error heat maps</h2>\n<img alt=\"colour bar\" src=\"{}\">\n<img "
      "alt=\"contact sheet\" style=\"width:{}px;image-rendering:pixelated\" src=\"{}\">\n",
      svgDataUri(colourBarSvg(heatScale(d))), zoom * sheet.width, pngDataUri(sheet));
  // Sets the title to "images-ok N" once every image has decoded (a test reads it).
  h += "<script>window.addEventListener('load',function(){var "
       "im=document.images,ok=im.length>0;for(var "
       "i=0;i<im.length;i++)if(!im[i].complete||im[i].naturalWidth===0)ok=false;document.title=ok?"
       "'images-ok '+im.length:'images-broken';});</script>\n</body></html>\n";
  set.addText(path, h);
}

}  // namespace bake
