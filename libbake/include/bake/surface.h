// The surface of a scene: the pits of [normal_map.pits] placed (libscratch generate.h,
// relaxed by render/periodic_lloyd.h) and drawn (libscratch raster.h: unit normals and,
// as asked, height, pit ids, coverage and LEAN slope moments; MATH.md section 7), or the
// texels of a [normal_map] file and their slope moments (MATH.md section 10.8). A bake
// makes it once, in a SurfaceSource that every stage needing it shares (the pits stage's
// maps, the export, the preview's in-place map, the reference's pits); a subcommand
// makes its own.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <mutex>

#include "bake/stage.h"
#include "scene/pits_params.h"
#include "scratch/generate.h"
#include "scratch/pits.h"
#include "scratch/raster.h"

namespace bake {

// The pits as placed (progress step "placing"; blue noise relaxed by
// render/periodic_lloyd.h), `report` (may be null) what generation measured. Throws
// Interrupted (Progress::update returned false), InputError (the coverage asks for too
// many pits; the message names the flag, as the pits stage's).
std::vector<scratch::Pit> placePits(const scene::ResolvedPits& pits, Progress& progress,
                                    scratch::GenerateReport* report = nullptr);

// The maps drawn beside the normals.
struct SurfaceChannels {
  bool height = false, ids = false, coverage = false, moments = false;
  SurfaceChannels& operator|=(const SurfaceChannels& o) {
    height |= o.height;
    ids |= o.ids;
    coverage |= o.coverage;
    moments |= o.moments;
    return *this;
  }
  bool covers(const SurfaceChannels& o) const {
    return (height || !o.height) && (ids || !o.ids) && (coverage || !o.coverage) &&
           (moments || !o.moments);
  }
};

// The pits as placed, and what placing measured.
struct PlacedPits {
  std::shared_ptr<const scratch::PitField> field;
  scratch::GenerateReport generated;
  double seconds = 0;
};

// The whole surface: maps.rows is the height, every texel's normal, the channels asked.
struct Surface {
  PlacedPits pits;
  SurfaceChannels channels;
  scratch::RasterMaps maps;
  int tileRows = 1;  // the rasterizer's band unit (scratch::BandRasterizer::bandRows)
  double drawSeconds = 0;
};

// One band of rows [row0, row1) of the surface, as scratch::BandRasterizer gives it.
using SurfaceBand = std::function<void(int row0, int row1, const scratch::RasterMaps& band)>;

// The surface of one resolved [normal_map.pits], made at most once: the first caller
// places (progress step "placing") and draws ("drawing"), later callers get the same.
// `keep` false (one stage's own) streams forEachBand without holding the whole map.
// Thread-safe. Throws what placeStagePits and the rasterizer throw: InputError,
// Interrupted (nothing kept: the next caller starts again).
class SurfaceSource {
 public:
  SurfaceSource(scene::ResolvedPits pits, SurfaceChannels channels, bool keep = true);
  // A normal map file (RGB = (n + 1)/2, `directx`: green down): its texels, read once,
  // as unit OpenGL normals (readNormalTexels), with the moments of their slopes where a
  // stage needs them (need()).
  SurfaceSource(fs::path normalMap, bool directx);
  bool fromFile() const { return !file_.empty(); }

  const scene::ResolvedPits& pits() const { return pits_; }
  // Adds channels the stages will ask for (before the first draw, else a redraw).
  void need(const SurfaceChannels& channels);
  // Whether forEachBand keeps the whole surface for later callers.
  void keepWhole(bool keep);

  std::shared_ptr<const PlacedPits> placed(Progress& progress);
  std::shared_ptr<const Surface> drawn(Progress& progress);
  // The maps of `drawn` (drawn()'s) for its last user: the source lets go of the
  // surface (a later drawn() draws again), and the maps are moved out where no one else
  // holds them, else copied.
  scratch::RasterMaps take(std::shared_ptr<const Surface> drawn);
  // The placed pits and the surface's bands in order, `minRows` rows at least a band
  // (the last may be shorter): from the kept surface, or drawn as they are handed on.
  std::shared_ptr<const PlacedPits> forEachBand(Progress& progress, int minRows,
                                                const SurfaceBand& band);

 private:
  std::shared_ptr<const PlacedPits> placedLocked(Progress& progress);
  std::mutex mutex_;
  scene::ResolvedPits pits_;
  fs::path file_;
  bool directx_ = false;
  SurfaceChannels channels_;
  bool keep_;
  std::shared_ptr<const PlacedPits> placed_;
  std::shared_ptr<const Surface> surface_;
};

// A normal map's texels as unit normals in the OpenGL convention: n = 2 c - 1 (y negated
// where `directx`), each renormalised; refused (InputError naming the file and the texel)
// where it has fewer than 3 channels, or a texel's n is shorter than 0.5 or has n.z <= 0
// (no normal facing out; readImage refuses NaN and infinite texels). maps.rows is the
// height; maps.moments, where `moments`, the slope moments of each texel's own normal
// (MATH.md 10.8). The file is decoded in bands of rows (render::readImageBands).
scratch::RasterMaps readNormalTexels(const fs::path& file, bool directx, bool moments = true);

// How many times this process has drawn a surface (every SurfaceSource together): what
// the tests count to see that a bake draws its surface once.
size_t surfaceDrawCount();

}  // namespace bake
