// Small vector vocabulary of libmdf: glm's vectors, templated on the scalar so that the
// same code runs in float (the path the GLSL shaders mirror) and in double.
#pragma once

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <numbers>

namespace mdf {

template <class T>
using Vec2 = glm::vec<2, T, glm::defaultp>;
template <class T>
using Vec3 = glm::vec<3, T, glm::defaultp>;

template <class T>
inline constexpr T kPi = std::numbers::pi_v<T>;

template <class T>
constexpr T sqr(T x) {
  return x * x;
}

}  // namespace mdf
