// The export's maps fitted for a stock engine ([export] fit = "engine", MATH.md sections
// 17 and 17.6): the glTF's textures and every engine target's roughness and anisotropy
// chosen so that the mips the engine builds from level 0 come closest to what each level
// should show.
#pragma once

#include <vector>

#include "scratch/fit.h"
#include "scratch/roughness.h"
#include "targets.h"

namespace bake {

// The levels of `surface` (with its moments) that 2×2 box halving reaches
// (scratch::boxMipLevels), as scratch::surfaceMips' Box levels, the base first.
std::vector<scratch::SurfaceMap> boxMipChain(const scratch::SurfaceMap& surface);

// The glTF's textures: scratch::fitMipConsistent on `chain` (boxMipChain).
scratch::FittedMaps gltfFit(const std::vector<scratch::SurfaceMap>& chain,
                            const scratch::AsLobe& base);

// Fills t.fitted for the lobe model of each target in `files` and t.gltfDirection: the gltf
// target the glTF's own fit `gltf` (its roughness and strength, its direction); Unreal,
// Unity and Godot, which shade about the normal map's normal, the widened lobe of every
// level of `chain` (section 10.3) in the target's terms (section 10.7), roughness and
// anisotropy made consistent with their box mips (section 17.6).
void fitTargets(EngineTexels& t, const std::vector<TargetFile>& files,
                const std::vector<scratch::SurfaceMap>& chain, const scratch::AsLobe& base,
                const scratch::FittedMaps& gltf);

}  // namespace bake
