#include "report/rows.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include "fit.h"
#include "gl/preview_renderer.h"
#include "preview_setup.h"
#include "report/common.h"
#include "scratch/fit.h"

namespace bake {

namespace {

using render::FloatImage;
using render::Technique;
using Timer = render::PreviewRenderer::FrameTimer;

double seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The preview's setup of a scene (the same function as `mdfbake preview`'s) at width².
render::PreviewSetup previewSetup(const Scene& s, const SceneAssets& assets, int width) {
  render::PreviewSetup p = makePreviewSetup(s, assets);
  p.width = p.height = width;
  return p;
}

// The mean of each n×n block.
FloatImage boxDown(const FloatImage& in, int n) {
  if (n == 1) return in;
  FloatImage out;
  out.width = in.width / n;
  out.height = in.height / n;
  out.channels = 3;
  out.pixels.assign(size_t(out.width) * out.height * 3, 0.0f);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      for (int c = 0; c < 3; ++c) {
        double sum = 0;
        for (int j = 0; j < n; ++j)
          for (int i = 0; i < n; ++i)
            sum += in.pixels[(size_t(y * n + j) * in.width + size_t(x * n + i)) * in.channels + c];
        out.pixels[(size_t(y) * out.width + x) * 3 + c] = float(sum / (n * n));
      }
  return out;
}

// As the preview's cost table: rounds of frames, the techniques interleaved within each,
// the median round per technique, so that a burst of load on a shared machine moves one
// round rather than one technique.
using Shading = std::pair<Technique, mdf::Filter>;

std::vector<double> medianFrameSeconds(render::PreviewRenderer& renderer,
                                       const std::vector<Shading>& list, Timer timer, int frames) {
  const TimingRounds rounds = timingRounds(frames);
  std::vector<std::vector<double>> samples(list.size());
  for (int round = 0; round < rounds.rounds; ++round)
    for (size_t k = 0; k < list.size(); ++k)
      samples[k].push_back(
          renderer.secondsPerFrame(list[k].first, rounds.perRound, timer, list[k].second));
  std::vector<double> medians;
  for (std::vector<double>& v : samples) {
    std::sort(v.begin(), v.end());
    medians.push_back(v.size() % 2 ? v[v.size() / 2]
                                   : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]));
  }
  return medians;
}

class RowDrawer {
 public:
  RowDrawer(const ReportRequest& rq, render::GlContext& context, const RowReferences& refs,
            ReportData& d, Progress& progress)
      : rq_(rq),
        context_(context),
        refs_(refs),
        d_(d),
        progress_(progress),
        rowCount_(rowIds(rq).size()) {}

  // The rows of `list` drawn from `base`, at 1 sample per pixel and supersampled.
  void draw(const render::PreviewSetup& base, const std::vector<Shading>& list,
            const std::string& lut, double bakeSeconds, const std::string& name = "") {
    const ReportParams& p = rq_.params;
    for (int n : {1, p.supersample}) {
      render::PreviewSetup setup = base;
      setup.width = setup.height = p.size * n;
      setup.filtered =
          setup.normalMap && std::any_of(list.begin(), list.end(), [](const Shading& s) {
            return s.second == mdf::Filter::Moments;
          });
      render::PreviewRenderer renderer(context_, setup);
      const Timer timer = p.timer == "gl"    ? Timer::GlTimerQuery
                          : p.timer == "cpu" ? Timer::CpuClock
                                             : renderer.defaultFrameTimer();
      d_.gpuTimer = timer == Timer::GlTimerQuery;
      std::vector<FloatImage> drawn;
      for (const auto& [t, f] : list) {
        renderer.prepare(t, f);
        renderer.render(t, f);
        drawn.push_back(renderer.readColor());
        (void)renderer.secondsPerFrame(t, 1, timer, f);  // warm-up
      }
      const std::vector<double> frame = medianFrameSeconds(renderer, list, timer, p.frames);
      for (size_t k = 0; k < list.size(); ++k) {
        d_.rows.push_back(measure(list[k], lut, n, frame[k], bakeSeconds, drawn[k], name));
        advance(progress_, double(d_.rows.size()) / double(rowCount_));
      }
      if (p.supersample == 1) break;
    }
  }

 private:
  // The row of technique t drawn at n×n samples a pixel (`full`), box-filtered to the
  // output size and measured against the references.
  ReportRow measure(const Shading& shading, const std::string& lut, int n, double frameSeconds,
                    double bakeSeconds, const FloatImage& full, const std::string& name) const {
    const auto [t, f] = shading;
    ReportRow row;
    row.technique = name.empty() ? std::string(render::techniqueName(t)) : name;
    row.lut = lut;
    row.filter = std::string(mdf::filterName(f));
    row.samples = n * n;
    row.id = rowId(row.technique, lut, n, f);
    row.frameSeconds = frameSeconds;
    row.bakeSeconds = bakeSeconds;
    FloatImage img = boxDown(full, n);
    img.attributes = {{"mdfbake:technique", row.technique},
                      {"mdfbake:scene", d_.sceneName},
                      {"mdfbake:samples", std::to_string(n * n)},
                      {"mdfbake:gl", d_.gl},
                      {"mdfbake:version", MDFBAKE_VERSION}};
    if (!lut.empty()) img.attributes["mdfbake:lut"] = lut;
    if (f != mdf::Filter::None) img.attributes["mdfbake:filter"] = row.filter;
    row.image = reportRowImage(rq_.dir, row.id);
    const ImageError e = compareToReference(img, refs_.full, d_.exposure);
    row.relRmse = e.relRmse;
    row.maxError = e.maxError;
    row.highlightRelRmse = e.highlightRelRmse;
    row.psnrDb = e.psnrDb;
    row.shadingRelRmse = refs_.shadingOnly
                             ? compareToReference(img, *refs_.shadingOnly, d_.exposure).relRmse
                             : e.relRmse;
    row.pixels = std::move(img);
    return row;
  }

  const ReportRequest& rq_;
  render::GlContext& context_;
  const RowReferences& refs_;
  ReportData& d_;
  Progress& progress_;
  size_t rowCount_;
};

}  // namespace

void drawReportRows(const ReportRequest& rq, const SceneAssets& assets, render::GlContext& context,
                    const RowReferences& refs, ReportData& d, Progress& progress) {
  const Scene& scene = rq.scene;
  const ReportParams& p = rq.params;
  const std::vector<Technique> techniques = reportTechniques(p);
  const std::vector<mdf::LutLayout> lutLayouts = lutLayoutsOf(rq);
  RowDrawer drawer(rq, context, refs, d, progress);
  drawer.draw(previewSetup(scene, assets, p.size), reportShadings(p), "", 0);
  if (hasFittedRow(rq)) {
    // gltf-aniso with the export's maps of [export] fit = "engine" (MATH.md section 17).
    const scratch::FittedMaps fit = engineFit(scene);
    FloatImage map;
    map.width = fit.width;
    map.height = fit.height;
    map.channels = 4;
    map.pixels = fit.gltf;
    render::PreviewSetup setup = previewSetup(scene, assets, p.size);
    setup.gltfMap = &map;
    setup.gltfCore = fit.model == scratch::StockModel::Isotropic;
    d.fittedModel = fit.model == scratch::StockModel::Isotropic ? "isotropic" : "extension";
    d.fitExtensionError = fit.extensionError;
    d.fitIsotropicError = fit.isotropicError;
    drawer.draw(setup, {{Technique::GltfAniso, mdf::Filter::None}}, "", 0, kFittedRow);
  }
  for (const mdf::LutLayout& layout : lutLayouts) {
    for (Technique t : {Technique::LutMdf, Technique::LutWarp}) {
      if (std::find(techniques.begin(), techniques.end(), t) == techniques.end()) continue;
      Scene s = scene;
      s.lut.deltaRes = layout.deltaRes;
      s.lut.hRes = layout.hRes;
      const auto t0 = std::chrono::steady_clock::now();
      const mdf::LutImage lut = t == Technique::LutMdf
                                    ? sceneLut(s, mdf::LutContent::Mdf, s.ex, s.ey)
                                    : sceneLut(s, mdf::LutContent::Warp, 0, 0);
      const double bake = seconds(t0);
      render::PreviewSetup setup = previewSetup(s, assets, p.size);
      (t == Technique::LutMdf ? setup.lutMdf : setup.lutWarp) = &lut;
      drawer.draw(setup, {{t, mdf::Filter::None}},
                  fmt::format("{}x{}", lut.layout.deltaRes, lut.layout.hRes), bake);
    }
  }
}

}  // namespace bake
