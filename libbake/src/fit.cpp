#include "fit.h"

#include <memory>
#include <numbers>

#include "bake/surface.h"
#include "export_fit.h"

namespace bake {

scratch::FittedMaps engineFit(const scene::Scene& s) {
  SurfaceChannels moments;
  moments.moments = true;
  std::unique_ptr<SurfaceSource> source =
      s.pits ? std::make_unique<SurfaceSource>(scene::resolveScenePits(*s.pits), moments)
             : std::make_unique<SurfaceSource>(s.normalMapFile, s.normalMapDirectX);
  source->need(moments);
  scratch::SurfaceMap map = scratch::surfaceFromRaster(source->drawn(Progress::none())->maps);
  const scratch::AsLobe base{s.ex, s.ey, s.brushingDeg * std::numbers::pi / 180};
  return gltfFit(boxMipChain(std::move(map)), base);
}

}  // namespace bake
