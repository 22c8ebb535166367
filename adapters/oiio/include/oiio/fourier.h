// A normal map's height by Frankot and Chellappa's integration (MATH.md section 10.8):
// the periodic height whose gradient is nearest, in the least-squares sense, to the
// normals' slopes, solved in the Fourier domain (OpenImageIO's ImageBufAlgo::fft).
#pragma once

#include <vector>

namespace render {

// Heights (tile units, the tile 1 x 1; the highest 0), row-major, row 0 at the top, of
// the unit normals `normals` (3 a texel, tangent space, OpenGL: +v up, the rows running
// along -v); each slope limited to `maxSlope`. Throws std::invalid_argument for a size
// below 1 or a normals buffer of another size.
std::vector<float> integrateNormals(int width, int height, const std::vector<float>& normals,
                                    double maxSlope);

}  // namespace render
