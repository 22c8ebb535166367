// The surface of a scene (bake/surface.h): placed once, drawn once, in bands.
#include "bake/surface.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "oiio/image_io.h"

namespace bake {

namespace {

std::atomic<size_t> drawCount{0};

double since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// The one drawing loop: bands of at least `minRows` rows (a multiple of the rasterizer's
// tile rows), each handed on before the next is drawn.
void drawBands(const scratch::PitField& field, scratch::RasterOptions ro, const SurfaceChannels& c,
               Progress& progress, int minRows, const SurfaceBand& band, int* tileRows = nullptr) {
  ++drawCount;
  progress.step("drawing");
  std::atomic<bool> stop{false};
  ro.wantHeight = c.height;
  ro.wantIds = c.ids;
  ro.wantCoverage = c.coverage;
  ro.wantMoments = c.moments;
  ro.progress = [&](double f) {
    if (!progress.update(f)) stop = true;
    return !stop.load();
  };
  scratch::BandRasterizer raster(field, ro);
  if (tileRows) *tileRows = raster.bandRows();
  const int rows =
      raster.bandRows() * std::max(1, (minRows + raster.bandRows() - 1) / raster.bandRows());
  for (int y = 0; y < ro.height; y += rows) {
    const int y1 = std::min(ro.height, y + rows);
    const scratch::RasterMaps maps = raster.rows(y, y1);
    if (maps.cancelled || stop) throw Interrupted();
    band(y, y1, maps);
  }
}

template <class T>
void append(std::vector<T>& to, const std::vector<T>& from) {
  to.insert(to.end(), from.begin(), from.end());
}

// Rows [row0, row1) of a whole map.
scratch::RasterMaps rowsOf(const scratch::RasterMaps& m, int row0, int row1) {
  scratch::RasterMaps b;
  b.width = m.width;
  b.rows = row1 - row0;
  const size_t t0 = size_t(row0) * size_t(m.width), t1 = size_t(row1) * size_t(m.width);
  const auto slice = [&](const auto& v, size_t per, auto& out) {
    if (!v.empty()) out.assign(v.begin() + ptrdiff_t(t0 * per), v.begin() + ptrdiff_t(t1 * per));
  };
  slice(m.normal, 3, b.normal);
  slice(m.height, 1, b.height);
  slice(m.ids, 1, b.ids);
  slice(m.coverage, 1, b.coverage);
  slice(m.moments, 5, b.moments);
  return b;
}

}  // namespace

scratch::RasterMaps readNormalTexels(const fs::path& file, bool directx, bool moments) {
  scratch::RasterMaps m;
  int channels = 0;
  const double maxSlope = scratch::kDefaultMaxSlope;
  render::ImageBands bands;
  bands.start = [&](int width, int height, int c) {
    if (c < 3)
      throw InputError(fmt::format(
          "normal_map.file {}: {} channel(s); a normal map has RGB = (n + 1)/2", file.string(), c));
    channels = c;
    m.width = width;
    m.rows = height;
    const size_t texels = size_t(width) * size_t(height);
    m.normal.resize(3 * texels);
    if (moments) m.moments.resize(5 * texels);
  };
  // Each band's texels in parallel, straight into the normals (no float image of the
  // whole map); the first texel refused (in row order) is the one named.
  bands.band = [&](int row0, int rows, const float* pixels) {
    const size_t t0 = size_t(row0) * size_t(m.width), count = size_t(rows) * size_t(m.width);
    const auto normalOf = [&](size_t k, double& x, double& y, double& z) {
      const float* c = &pixels[k * size_t(channels)];
      x = 2.0 * c[0] - 1;
      y = (directx ? -1 : 1) * (2.0 * c[1] - 1);
      z = 2.0 * c[2] - 1;
      return std::sqrt(x * x + y * y + z * z);
    };
    std::atomic<size_t> firstBad{count};
    tbb::parallel_for(tbb::blocked_range<size_t>(0, count, 16384), [&](const auto& range) {
      for (size_t k = range.begin(); k != range.end(); ++k) {
        double x, y, z;
        const double len = normalOf(k, x, y, z);
        if (!(len >= 0.5) || !(z > 0)) {
          size_t seen = firstBad.load();
          while (k < seen && !firstBad.compare_exchange_weak(seen, k)) {
          }
          return;
        }
        const size_t t = t0 + k;
        float* n = &m.normal[3 * t];
        n[0] = float(x / len);
        n[1] = float(y / len);
        n[2] = float(z / len);
        if (!moments) continue;
        // The texel's own slope s = (n.x, n.y) / n.z, limited as the rasterizer limits it.
        double sx = x / z, sy = y / z;
        const double sl = std::hypot(sx, sy);
        if (sl > maxSlope) {
          sx *= maxSlope / sl;
          sy *= maxSlope / sl;
        }
        float* q = &m.moments[5 * t];
        q[0] = float(sx);
        q[1] = float(sy);
        q[2] = float(sx * sx);
        q[3] = float(sy * sy);
        q[4] = float(sx * sy);
      }
    });
    if (const size_t k = firstBad.load(); k < count) {
      double x, y, z;
      const double len = normalOf(k, x, y, z);
      const float* c = &pixels[k * size_t(channels)];
      const size_t t = t0 + k;
      throw InputError(fmt::format(
          "normal_map.file {}: texel ({}, {}) = ({:g}, {:g}, {:g}) is no normal facing out (|n| = "
          "{:.3g}, n.z = {:.3g}); a normal map holds RGB = (n + 1)/2 of normals with |n| >= 0.5 "
          "and n.z > 0, renormalised as read",
          file.string(), t % size_t(m.width), t / size_t(m.width), c[0], c[1], c[2], len, z));
    }
  };
  render::readImageBands(file, bands);
  return m;
}

size_t surfaceDrawCount() {
  return drawCount.load();
}

SurfaceSource::SurfaceSource(scene::ResolvedPits pits, SurfaceChannels channels, bool keep)
    : pits_(std::move(pits)), channels_(channels), keep_(keep) {}

SurfaceSource::SurfaceSource(fs::path normalMap, bool directx)
    : file_(std::move(normalMap)), directx_(directx), keep_(true) {}

void SurfaceSource::need(const SurfaceChannels& channels) {
  const std::lock_guard<std::mutex> lock(mutex_);
  channels_ |= channels;
}

void SurfaceSource::keepWhole(bool keep) {
  const std::lock_guard<std::mutex> lock(mutex_);
  keep_ = keep;
}

std::shared_ptr<const PlacedPits> SurfaceSource::placedLocked(Progress& progress) {
  if (!placed_ && fromFile()) {
    placed_ = std::make_shared<const PlacedPits>();  // a file's surface has no pits
  } else if (!placed_) {
    const auto t0 = std::chrono::steady_clock::now();
    auto p = std::make_shared<PlacedPits>();
    p->field = std::make_shared<const scratch::PitField>(placePits(pits_, progress, &p->generated));
    p->seconds = since(t0);
    placed_ = std::move(p);
  }
  return placed_;
}

std::shared_ptr<const PlacedPits> SurfaceSource::placed(Progress& progress) {
  const std::lock_guard<std::mutex> lock(mutex_);
  return placedLocked(progress);
}

std::shared_ptr<const Surface> SurfaceSource::drawn(Progress& progress) {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (surface_ && surface_->channels.covers(channels_)) return surface_;
  auto s = std::make_shared<Surface>();
  s->pits = *placedLocked(progress);
  if (fromFile()) {
    ++drawCount;
    progress.step("reading");
    const auto t0 = std::chrono::steady_clock::now();
    s->maps = readNormalTexels(file_, directx_, channels_.moments);
    s->channels = channels_;
    s->drawSeconds = since(t0);
    surface_ = std::move(s);
    return surface_;
  }
  s->channels = channels_;
  const auto t0 = std::chrono::steady_clock::now();
  scratch::RasterMaps& m = s->maps;
  m.width = pits_.width;
  drawBands(
      *s->pits.field, pits_.raster, channels_, progress, 256,
      [&](int, int, const scratch::RasterMaps& b) {
        m.rows += b.rows;
        append(m.normal, b.normal);
        append(m.height, b.height);
        append(m.ids, b.ids);
        append(m.coverage, b.coverage);
        append(m.moments, b.moments);
      },
      &s->tileRows);
  s->drawSeconds = since(t0);
  surface_ = std::move(s);
  return surface_;
}

scratch::RasterMaps SurfaceSource::take(std::shared_ptr<const Surface> drawn) {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (surface_ == drawn) surface_.reset();
  }
  // The only holder: the Surface was made non-const (make_shared<Surface>), so moving out
  // of it is defined.
  if (drawn.use_count() == 1) return std::move(const_cast<Surface&>(*drawn).maps);
  return drawn->maps;
}

std::shared_ptr<const PlacedPits> SurfaceSource::forEachBand(Progress& progress, int minRows,
                                                             const SurfaceBand& band) {
  if (keep_) {
    const std::shared_ptr<const Surface> s = drawn(progress);
    // The bands the rasterizer would give, cut from the kept map.
    const int tile = std::max(1, s->tileRows);
    const int rows = tile * std::max(1, (minRows + tile - 1) / tile);
    for (int y = 0; y < s->maps.rows; y += rows) {
      const int y1 = std::min(s->maps.rows, y + rows);
      band(y, y1, rowsOf(s->maps, y, y1));
    }
    return std::make_shared<const PlacedPits>(s->pits);
  }
  const std::lock_guard<std::mutex> lock(mutex_);
  const std::shared_ptr<const PlacedPits> p = placedLocked(progress);
  drawBands(*p->field, pits_.raster, channels_, progress, minRows, band);
  return p;
}

}  // namespace bake
