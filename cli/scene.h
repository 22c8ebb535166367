// The scene model lives in libscene (scene/scene.h); the CLI names it unqualified.
#pragma once

#include "common.h"
#include "scene/scene.h"

namespace cli {
using scene::builtinScene;
using scene::builtinSceneNames;
using scene::builtinSceneText;
using scene::loadScene;
using scene::loadSceneAssets;
using scene::parseScene;
using scene::Scene;
using scene::SceneAssets;
using scene::SceneError;
using scene::sceneF0;
using scene::SceneLight;
using scene::sceneLut;
using scene::SceneOutputs;
using scene::ScenePits;
using scene::scenePits;
using scene::SceneVariation;
}  // namespace cli
