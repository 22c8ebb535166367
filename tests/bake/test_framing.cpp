// The default camera of a mesh without [camera] (bake/framing.h): every corner of the
// bounding box projects inside the frame, the nearest corner's margin is the one asked
// (the framing is tight, not merely far away), and the view is not head-on (it sees three
// faces of the box: its direction is far from every axis).
#include <gtest/gtest.h>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>

#include "bake/framing.h"

namespace {

struct Case {
  glm::vec3 lo, hi;
  float fov, aspect;
};

TEST(Framing, EveryCornerOfTheBoundsIsInsideAThreeQuarterFrame) {
  const Case cases[] = {
      {{-1, -1, -1}, {1, 1, 1}, 30, 1},                    // a unit cube about the origin
      {{-0.5f, -0.2f, -0.3f}, {0.5f, 0.2f, 0.3f}, 30, 1},  // a rounded box's bounds
      {{2, 5, -7}, {2.1f, 9, -6}, 45, 1},                  // thin and tall, off the origin
      {{-10, 0, -10}, {10, 0.01f, 10}, 30, 16.0f / 9},     // a floor, a wide frame
  };
  const float margin = 1.08f;
  for (const Case& c : cases) {
    const bake::Framing f = bake::threeQuarterFraming(c.lo, c.hi, c.fov, c.aspect, margin);
    EXPECT_NEAR(glm::length(f.target - 0.5f * (c.lo + c.hi)), 0.0f, 1e-4f);
    const glm::mat4 view = glm::lookAt(f.position, f.target, f.up);
    const glm::mat4 proj = glm::perspective(glm::radians(c.fov), c.aspect, 0.01f, 1000.0f);
    float widest = 0;  // the largest |NDC| coordinate of any corner
    for (int k = 0; k < 8; ++k) {
      const glm::vec3 corner(k & 1 ? c.hi.x : c.lo.x, k & 2 ? c.hi.y : c.lo.y,
                             k & 4 ? c.hi.z : c.lo.z);
      const glm::vec4 clip = proj * view * glm::vec4(corner, 1);
      ASSERT_GT(clip.w, 0) << "corner " << k << " behind the camera";
      const glm::vec3 ndc = glm::vec3(clip) / clip.w;
      EXPECT_LE(std::abs(ndc.x), 1 / margin + 1e-4f) << "corner " << k;
      EXPECT_LE(std::abs(ndc.y), 1 / margin + 1e-4f) << "corner " << k;
      EXPECT_GT(ndc.z, -1);
      EXPECT_LT(ndc.z, 1);
      widest = std::max({widest, std::abs(ndc.x), std::abs(ndc.y)});
    }
    EXPECT_NEAR(widest, 1 / margin, 1e-3f) << "not framed tightly";
    // Not head-on: the view direction is at least 30 degrees from each axis.
    const glm::vec3 d = glm::normalize(f.target - f.position);
    for (const glm::vec3 axis : {glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(0, 0, 1)})
      EXPECT_LT(std::abs(glm::dot(d, axis)), std::cos(glm::radians(30.0f))) << d.x << d.y << d.z;
    // Looking down on it (from above), with +y up on the screen.
    EXPECT_GT(f.position.y, f.target.y);
    EXPECT_GT(glm::dot(f.up, glm::vec3(0, 1, 0)), 0.5f);
  }
}

}  // namespace
