// The export's maps fitted for a stock engine ([export] fit = "engine"; libscratch fit.h,
// MATH.md section 17) for a scene, as the report's gltf-fitted rows draw them.
#pragma once

#include "scene/scene.h"
#include "scratch/fit.h"

namespace bake {

// The scene's surface ([normal_map.pits] or a [normal_map] file) drawn with its slope
// moments and fitted with the scene's lobe ([material] ex, ey, brushing) as the export
// fits it: level 0 consistent with the box mips an engine makes of it (section 17.6).
// Throws as the surface does (InputError, Interrupted).
scratch::FittedMaps engineFit(const scene::Scene& scene);

}  // namespace bake
