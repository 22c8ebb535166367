// The pits of a resolved [normal_map.pits] placed as the pits stage places them, for the
// stages that draw the surface themselves (pits.cpp, export.cpp): libscratch's pit set
// with the blue-noise relaxation of render/periodic_lloyd.h, both reporting progress.
#pragma once

#include <vector>

#include "bake/stage.h"
#include "scene/pits_params.h"
#include "scratch/generate.h"

namespace bake {

// Progress step "placing", then the pits (`report`, may be null: what generation
// measured). Throws Interrupted (Progress::update returned false), InputError (the
// coverage asks for too many pits; the message names the flag, as the pits stage's).
std::vector<scratch::Pit> placeStagePits(const scene::ResolvedPits& pits, Progress& progress,
                                         scratch::GenerateReport* report);

}  // namespace bake
