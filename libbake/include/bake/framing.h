// The default camera of a scene with [geometry] mesh and no [camera]: a three-quarter
// view framed on the mesh's bounds, so that a box reads as a box and not as a square.
#pragma once

#include <glm/vec3.hpp>

namespace bake {

struct Framing {
  glm::vec3 position, target, up;
};

// Looks at the centre of the box [lo, hi] from 45 degrees round from +z towards +x and
// 30 degrees above the horizon (+y up), from the nearest distance at which every corner
// of the box lies inside the frame of a perspective camera of vertical field of view
// `fovYDegrees` and width / height `aspect`, with `margin` (1.08: 8 % to spare) about it.
Framing threeQuarterFraming(glm::vec3 lo, glm::vec3 hi, float fovYDegrees, float aspect = 1.0f,
                            float margin = 1.08f);

}  // namespace bake
