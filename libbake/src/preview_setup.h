// A scene (scene.h) as the GL preview's setup (render/preview_renderer.h): what
// `mdfbake preview` draws, and what `mdfbake report` measures against the reference on
// the same camera. One function, so that the two cannot drift apart.
#pragma once

#include "bake/assets.h"
#include "gl/preview_renderer.h"
#include "scene/scene.h"

namespace bake {

// The preview's setup of `scene` at scene.size × scene.size pixels: the assets' mesh
// (geometry.mesh) or the mesh of geometry.shape (plane: geometry.segments / 8 quads a
// side), the model rotation Rz · Ry · Rx of geometry.rotation (degrees), the camera (for
// geometry.mesh without [camera]: a three-quarter view framed on the turned mesh's bounds), the
// lights (colour × intensity), the material, and the assets' normal map (with its slope moments)
// and environment. The setup points into `assets` (normal map, moments, environment), which must
// outlive it.
render::PreviewSetup makePreviewSetup(const scene::Scene& scene, const SceneAssets& assets);

}  // namespace bake
