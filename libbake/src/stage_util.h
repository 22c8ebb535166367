// What the stages of libbake share inside the library: the scene's names unqualified,
// number text, the memory and output-path checks (bad input: InputError).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "bake/assets.h"
#include "bake/stage.h"
#include "scene/scene.h"

#ifndef MDFBAKE_VERSION
#define MDFBAKE_VERSION "unknown"
#endif

namespace render {
class OutputSet;
}

namespace bake {

using scene::Scene;
using scene::sceneF0;
using scene::SceneLight;
using scene::ScenePits;
using scene::SceneVariation;

// Shortest text that reads back to the same double.
std::string num(double v);

// What the reference can trace: a plane, sphere or torus with [normal_map.pits] (or no
// normal map), the checks that need no assets. Throws InputError naming the key.
void checkTraceable(const Scene& s);

// The name of a scene in output files: a built-in's name, or the file name of a scene
// file without its directory (outputs do not depend on where the files are).
std::string sceneLabel(const Scene& s);

// The items of a comma list, empty ones dropped.
std::vector<std::string> techniqueList(const std::string& list);

// Progress::update, throwing Interrupted when it returns false.
void advance(Progress& progress, double fraction);

// Puts a stage's outputs into place together (render::OutputSet::commit). An interrupt
// found at the commit throws Interrupted: nothing was renamed, the previous set is whole.
void commitOutputs(render::OutputSet& set);

}  // namespace bake
