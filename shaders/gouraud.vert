// Gouraud shading (per-vertex Blinn-Phong), the cost baseline of Kang 2010, figure 14:
// the specular term of the metal evaluated at the vertices with the geometric normal,
// exponent s = (e_x + e_y)/2, normalised by (s + 8)/(8π), interpolated across faces.
const float kPi = 3.14159265358979323846;

layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;

uniform mat4 uModel;
uniform mat3 uNormalMatrix;
uniform mat4 uViewProjection;
uniform vec3 uCameraPosition;
uniform vec3 uF0;
uniform vec2 uLobe;
#if MDF_NUM_LIGHTS > 0
uniform vec4 uLightPosition[MDF_NUM_LIGHTS];
uniform vec3 uLightRadiance[MDF_NUM_LIGHTS];
#endif

out vec3 vColor;

void main() {
  vec4 world = uModel * vec4(aPosition, 1.0);
  vec3 n = normalize(uNormalMatrix * aNormal);
  vec3 V = normalize(uCameraPosition - world.xyz);
  float s = 0.5 * (uLobe.x + uLobe.y);
  vec3 color = vec3(0.0);
#if MDF_NUM_LIGHTS > 0
  for (int k = 0; k < MDF_NUM_LIGHTS; ++k) {
    vec3 L = uLightPosition[k].xyz;
    vec3 radiance = uLightRadiance[k];
    if (uLightPosition[k].w != 0.0) {
      L -= world.xyz;
      radiance /= dot(L, L);
    }
    L = normalize(L);
    float nl = dot(n, L);
    if (nl > 0.0 && dot(n, V) > 0.0) {
      vec3 h = normalize(L + V);
      color += uF0 * ((s + 8.0) / (8.0 * kPi) * pow(max(dot(n, h), 0.0), s) * nl) * radiance;
    }
  }
#endif
  vColor = color;
  gl_Position = uViewProjection * world;
}
