// A mesh's default camera (bake/framing.h).
#include "bake/framing.h"

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <cmath>

namespace bake {

Framing threeQuarterFraming(glm::vec3 lo, glm::vec3 hi, float fovYDegrees, float aspect,
                            float margin) {
  const float azimuth = glm::radians(45.0f), elevation = glm::radians(30.0f);
  // From the target towards the camera.
  const glm::vec3 back(std::sin(azimuth) * std::cos(elevation), std::sin(elevation),
                       std::cos(azimuth) * std::cos(elevation));
  const glm::vec3 forward = -back;
  const glm::vec3 right = glm::normalize(glm::cross(forward, glm::vec3(0, 1, 0)));
  const glm::vec3 up = glm::cross(right, forward);
  const glm::vec3 centre = 0.5f * (lo + hi);
  const float tanY = std::tan(glm::radians(0.5f * fovYDegrees)), tanX = tanY * aspect;
  // A corner c (from the centre) at distance D: depth D + c.forward, and it is inside the
  // frame when |c.right| <= depth tanX / margin and |c.up| <= depth tanY / margin.
  const float size = std::max(glm::length(hi - lo), 1e-6f);
  float distance = 0;
  for (int k = 0; k < 8; ++k) {
    const glm::vec3 c =
        glm::vec3(k & 1 ? hi.x : lo.x, k & 2 ? hi.y : lo.y, k & 4 ? hi.z : lo.z) - centre;
    const float depth = std::max({margin * std::abs(glm::dot(c, right)) / tanX,
                                  margin * std::abs(glm::dot(c, up)) / tanY,
                                  0.05f * size});  // never at or behind a corner
    distance = std::max(distance, depth - glm::dot(c, forward));
  }
  return {centre + distance * back, centre, up};
}

}  // namespace bake
