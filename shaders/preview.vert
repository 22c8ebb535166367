// Vertex stage of every per-pixel technique: world position, normal, tangent (dP/du) and
// bitangent sign (aTangent.w, MATH.md section 12) for the fragment stage, which builds the
// tangent frame per pixel.
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec4 aTangent;
layout(location = 3) in vec2 aUv;

uniform mat4 uModel;
uniform mat3 uNormalMatrix;
uniform mat4 uViewProjection;

out vec3 vPosition;
out vec3 vNormal;
out vec3 vTangent;
out float vBitangentSign;
out vec2 vUv;

void main() {
  vec4 world = uModel * vec4(aPosition, 1.0);
  vPosition = world.xyz;
  vNormal = uNormalMatrix * aNormal;
  vTangent = mat3(uModel) * aTangent.xyz;
  vBitangentSign = aTangent.w;
  vUv = aUv;
  gl_Position = uViewProjection * world;
}
