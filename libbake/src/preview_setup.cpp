// The preview's setup of a scene (preview_setup.h).
#include "preview_setup.h"

#include "bake/framing.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace bake {

render::PreviewSetup makePreviewSetup(const scene::Scene& s, const SceneAssets& assets) {
  render::PreviewSetup p;
  p.width = p.height = s.size;
  const int seg = s.segments;
  if (assets.mesh)
    p.mesh = *assets.mesh;
  else if (s.shape == "plane")
    p.mesh = render::makePlane(float(s.planeSize), std::max(1, seg / 8));
  else if (s.shape == "torus")
    p.mesh = render::makeTorus(float(s.radius), float(s.minorRadius), seg);
  else
    p.mesh = render::makeSphere(float(s.radius), seg);
  glm::mat4 m(1.0f);
  m = glm::rotate(m, glm::radians(float(s.rotationDeg.z)), glm::vec3(0, 0, 1));
  m = glm::rotate(m, glm::radians(float(s.rotationDeg.y)), glm::vec3(0, 1, 0));
  m = glm::rotate(m, glm::radians(float(s.rotationDeg.x)), glm::vec3(1, 0, 0));
  p.model = m;
  p.cameraPosition = glm::vec3(s.cameraPosition);
  p.cameraTarget = glm::vec3(s.cameraTarget);
  p.cameraUp = glm::vec3(s.cameraUp);
  p.fovYDegrees = float(s.fovDeg);
  if (assets.mesh && !s.cameraSet) {
    // A three-quarter view framed on the turned mesh's bounding box (bake/framing.h).
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    const std::vector<float>& v = p.mesh.vertices;
    for (size_t i = 0; i < v.size(); i += render::Mesh::kFloatsPerVertex) {
      const glm::vec3 w(m * glm::vec4(v[i], v[i + 1], v[i + 2], 1.0f));
      lo = glm::min(lo, w);
      hi = glm::max(hi, w);
    }
    const Framing f = threeQuarterFraming(lo, hi, p.fovYDegrees, float(p.width) / float(p.height));
    p.cameraPosition = f.position;
    p.cameraTarget = f.target;
    p.cameraUp = f.up;
  }
  p.background = glm::vec3(s.background);
  for (const scene::SceneLight& l : s.lights)
    p.lights.push_back(
        {l.point, glm::vec3(l.point ? l.position : l.direction), glm::vec3(l.color * l.intensity)});
  p.ex = float(s.ex);
  p.ey = float(s.ey);
  p.f0 = glm::vec3(scene::sceneF0(s));
  p.brushing = float(s.brushingDeg * std::numbers::pi / 180);
  if (assets.normalMap) p.normalMap = &*assets.normalMap;
  if (assets.normalMap && assets.slopeMoments) p.slopeMoments = &*assets.slopeMoments;
  p.tiling = {float(assets.tilingU), float(assets.tilingV)};
  p.normalMapDirectX = s.normalMapDirectX;
  if (assets.environment) p.environment = &*assets.environment;
  if (!s.normalMapFile.empty()) p.normalMapName = "normal_map.file " + s.normalMapFile.string();
  if (!s.environmentFile.empty())
    p.environmentName = "environment.file " + s.environmentFile.string();
  p.environmentIntensity = float(s.environmentIntensity);
  p.environmentSamples = s.environmentSamples;
  p.lutVariant = *mdf::parseVariant(s.lut.variant);
  return p;
}

}  // namespace bake
