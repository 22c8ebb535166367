// Gouraud shading: the interpolated vertex colour (see gouraud.vert).
in vec3 vColor;
layout(location = 0) out vec4 outColor;
void main() { outColor = vec4(vColor, 1.0); }
