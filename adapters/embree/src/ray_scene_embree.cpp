// RayScene on Embree 3 (ray_scene.h). The only file of mdfbake that includes Embree:
// porting to Embree 4 means rtcIntersect1(scene, &rayhit[, &args]) without the
// RTCIntersectContext, RTC_SCENE_FLAG_ROBUST unchanged, rtcIntersect1M gone (use a loop).
#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "embree/ray_scene.h"

#if defined(__x86_64__) || defined(_M_X64) || defined(__i386__)
#include <pmmintrin.h>
#include <xmmintrin.h>
#define MDF_HAVE_MXCSR 1
#endif

namespace render {

DenormalsOff::DenormalsOff() : saved_(0) {
#ifdef MDF_HAVE_MXCSR
  saved_ = _mm_getcsr();
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
#endif
}

DenormalsOff::~DenormalsOff() {
#ifdef MDF_HAVE_MXCSR
  _mm_setcsr(saved_);
#endif
}

namespace {

// Cells per side of one RTCGrid primitive: Embree builds its BVH leaves from 3×3-vertex
// sub-grids either way; moderate blocks keep the primitive bounds tight for the build.
constexpr int kBlockCells = 256;

class EmbreeScene final : public RayScene {
 public:
  explicit EmbreeScene(const VertexGrid& grid) {
    device_ = rtcNewDevice(nullptr);
    if (!device_)
      throw std::runtime_error("Embree: rtcNewDevice failed: " +
                               errorName(rtcGetDeviceError(nullptr)));
    rtcSetDeviceErrorFunction(device_, &EmbreeScene::onError, this);
    rtcSetDeviceMemoryMonitorFunction(device_, &EmbreeScene::onMemory, this);
    try {
      build(grid);
    } catch (...) {
      release();
      throw;
    }
  }
  ~EmbreeScene() override { release(); }

  RayHit intersect(const Ray& ray) const override {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh;
    toEmbree(ray, rh);
    rtcIntersect1(scene_, &context, &rh);
    return fromEmbree(rh);
  }

  bool occluded(const Ray& ray) const override {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRay r;
    toEmbree(ray, r);
    rtcOccluded1(scene_, &context, &r);
    return r.tfar < 0;  // Embree sets tfar to -inf on a hit
  }

  void intersect(std::span<const Ray> rays, std::span<RayHit> hits) const override {
    if (rays.size() != hits.size())
      throw std::invalid_argument("RayScene::intersect: rays.size() != hits.size()");
    constexpr size_t kChunk = 64;
    RTCRayHit buffer[kChunk];
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    for (size_t start = 0; start < rays.size(); start += kChunk) {
      const size_t n = std::min(kChunk, rays.size() - start);
      for (size_t k = 0; k < n; ++k) toEmbree(rays[start + k], buffer[k]);
      rtcIntersect1M(scene_, &context, buffer, unsigned(n), sizeof(RTCRayHit));
      for (size_t k = 0; k < n; ++k) hits[start + k] = fromEmbree(buffer[k]);
    }
  }

  size_t memoryBytes() const override { return size_t(std::max<int64_t>(0, memory_.load())); }
  std::array<float, 6> bounds() const override { return bounds_; }

 private:
  void build(const VertexGrid& g) {
    checkSize(g.verticesX, g.verticesY, "vertex grid");
    if (!g.position) throw std::invalid_argument("vertex grid: no position function");
    const size_t nx = size_t(g.verticesX), ny = size_t(g.verticesY);

    scene_ = rtcNewScene(device_);
    rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
    RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_GRID);
    check("rtcNewGeometry(GRID)");

    auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), nx * ny));
    if (!vertices) {
      rtcReleaseGeometry(geom);
      check("vertex buffer");
      throw std::runtime_error("Embree: no vertex buffer for " + std::to_string(nx * ny) +
                               " vertices");
    }
    std::atomic<bool> finite{true};
    tbb::parallel_for(size_t(0), ny, [&](size_t j) {
      float* row = vertices + 3 * j * nx;
      for (size_t i = 0; i < nx; ++i) {
        const std::array<float, 3> p = g.position(int(i), int(j));
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) finite = false;
        row[3 * i + 0] = p[0];
        row[3 * i + 1] = p[1];
        row[3 * i + 2] = p[2];
      }
    });
    if (!finite) {
      rtcReleaseGeometry(geom);
      throw std::invalid_argument("vertex grid: a position (or height) is not finite");
    }

    const int cellsX = g.verticesX - 1, cellsY = g.verticesY - 1;
    const int blocksX = (cellsX + kBlockCells - 1) / kBlockCells;
    const int blocksY = (cellsY + kBlockCells - 1) / kBlockCells;
    auto* grids = static_cast<RTCGrid*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_GRID, 0,
                                                                RTC_FORMAT_GRID, sizeof(RTCGrid),
                                                                size_t(blocksX) * blocksY));
    if (!grids) {
      rtcReleaseGeometry(geom);
      check("grid buffer");
      throw std::runtime_error("Embree: no grid buffer");
    }
    for (int by = 0; by < blocksY; ++by)
      for (int bx = 0; bx < blocksX; ++bx) {
        RTCGrid& b = grids[size_t(by) * blocksX + bx];
        const int i0 = bx * kBlockCells, j0 = by * kBlockCells;
        b.startVertexID = unsigned(size_t(j0) * nx + size_t(i0));
        b.stride = unsigned(nx);
        b.width = static_cast<unsigned short>(std::min(kBlockCells, cellsX - i0) + 1);
        b.height = static_cast<unsigned short>(std::min(kBlockCells, cellsY - j0) + 1);
      }
    rtcCommitGeometry(geom);
    rtcAttachGeometry(scene_, geom);
    rtcReleaseGeometry(geom);
    rtcCommitScene(scene_);
    check("rtcCommitScene");

    RTCBounds b;
    rtcGetSceneBounds(scene_, &b);
    bounds_ = {b.lower_x, b.lower_y, b.lower_z, b.upper_x, b.upper_y, b.upper_z};
  }

  static void checkSize(int verticesX, int verticesY, const char* what) {
    constexpr int kMaxVertices = 1 << 20;
    if (verticesX < 2 || verticesY < 2 || verticesX > kMaxVertices || verticesY > kMaxVertices)
      throw std::invalid_argument(std::string(what) + " of " + std::to_string(verticesX) + " x " +
                                  std::to_string(verticesY) +
                                  " vertices: each side needs 2 to 2^20");
    if (size_t(verticesX) * size_t(verticesY) > size_t(std::numeric_limits<unsigned>::max()))
      throw std::invalid_argument(std::string(what) + ": more than 2^32 vertices");
  }

 public:
  // A height grid as the vertex grid of its points (x, y, H).
  static VertexGrid vertexGrid(const HeightGrid& g) {
    checkSize(g.verticesX, g.verticesY, "height grid");
    if (!(g.spacingX > 0) || !(g.spacingY > 0) || !std::isfinite(g.spacingX) ||
        !std::isfinite(g.spacingY) || !std::isfinite(g.originX) || !std::isfinite(g.originY))
      throw std::invalid_argument("height grid: origin and spacing must be finite, spacing > 0");
    if (!g.height) throw std::invalid_argument("height grid: no height function");
    VertexGrid v;
    v.verticesX = g.verticesX;
    v.verticesY = g.verticesY;
    v.position = [&g](int i, int j) {
      return std::array<float, 3>{float(g.originX + double(i) * g.spacingX),
                                  float(g.originY + double(j) * g.spacingY), g.height(i, j)};
    };
    return v;
  }

 private:
  static void toEmbree(const Ray& ray, RTCRay& r) {
    r.org_x = ray.org[0];
    r.org_y = ray.org[1];
    r.org_z = ray.org[2];
    r.dir_x = ray.dir[0];
    r.dir_y = ray.dir[1];
    r.dir_z = ray.dir[2];
    r.tnear = ray.tNear;
    r.tfar = ray.tFar;
    r.time = 0;
    r.mask = 0xFFFFFFFFu;
    r.id = 0;
    r.flags = 0;
  }
  static void toEmbree(const Ray& ray, RTCRayHit& rh) {
    toEmbree(ray, rh.ray);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  }
  static RayHit fromEmbree(const RTCRayHit& rh) {
    RayHit h;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return h;
    h.hit = true;
    h.t = rh.ray.tfar;
    h.ng[0] = rh.hit.Ng_x;
    h.ng[1] = rh.hit.Ng_y;
    h.ng[2] = rh.hit.Ng_z;
    h.primitive = rh.hit.primID;
    return h;
  }

  static std::string errorName(RTCError e) {
    switch (e) {
      case RTC_ERROR_NONE:
        return "no error";
      case RTC_ERROR_UNKNOWN:
        return "unknown error";
      case RTC_ERROR_INVALID_ARGUMENT:
        return "invalid argument";
      case RTC_ERROR_INVALID_OPERATION:
        return "invalid operation";
      case RTC_ERROR_OUT_OF_MEMORY:
        return "out of memory";
      case RTC_ERROR_UNSUPPORTED_CPU:
        return "unsupported CPU";
      case RTC_ERROR_CANCELLED:
        return "cancelled";
    }
    return "error " + std::to_string(int(e));
  }
  static void onError(void* self, RTCError code, const char* str) {
    auto* s = static_cast<EmbreeScene*>(self);
    std::lock_guard<std::mutex> lock(s->errorMutex_);
    if (s->error_.empty())
      s->error_ = errorName(code) + (str ? std::string(": ") + str : std::string());
  }
  static bool onMemory(void* self, ssize_t bytes, bool /*post*/) {
    static_cast<EmbreeScene*>(self)->memory_ += int64_t(bytes);
    return true;
  }
  void check(const char* what) {
    std::lock_guard<std::mutex> lock(errorMutex_);
    if (!error_.empty()) throw std::runtime_error(std::string("Embree (") + what + "): " + error_);
  }
  void release() {
    if (scene_) rtcReleaseScene(scene_);
    if (device_) rtcReleaseDevice(device_);
    scene_ = nullptr;
    device_ = nullptr;
  }

  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  std::atomic<int64_t> memory_{0};
  std::array<float, 6> bounds_{};
  std::mutex errorMutex_;
  std::string error_;
};

}  // namespace

std::unique_ptr<RayScene> RayScene::fromHeightGrid(const HeightGrid& grid) {
  return std::make_unique<EmbreeScene>(EmbreeScene::vertexGrid(grid));
}

std::unique_ptr<RayScene> RayScene::fromVertexGrid(const VertexGrid& grid) {
  return std::make_unique<EmbreeScene>(grid);
}

std::string RayScene::backendName() {
  return "Embree " + std::to_string(RTC_VERSION_MAJOR) + "." + std::to_string(RTC_VERSION_MINOR) +
         "." + std::to_string(RTC_VERSION_PATCH);
}

}  // namespace render
