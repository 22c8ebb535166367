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
// (scratch::boxMipLevels), as scratch::surfaceMips' Box levels, the base first; the
// levels above it without moments (the fit reads their normals alone). Pass the surface
// by std::move to spare a copy (and take chain[0] back after).
std::vector<scratch::SurfaceMap> boxMipChain(scratch::SurfaceMap surface);

// The glTF's textures: scratch::fitMipConsistent on `chain` (boxMipChain).
// Its direction (cos, sin) turned by -rotation as the anisotropy texture holds it, with its
// length (the mean an engine's mips take, section 17.6), each component within [-1, 1].
void fittedDirection(float c, float s, double rotation, float& x, float& y);
scratch::FittedMaps gltfFit(const std::vector<scratch::SurfaceMap>& chain,
                            const scratch::AsLobe& base);

// Fills t.fitted for the lobe model of each target in `files` and t.gltfDirection: the gltf
// target the glTF's own fit `gltf` (its roughness and strength, its direction as
// fittedDirection writes it); Unreal,
// Unity and Godot, which shade about the normal map's normal, the lobe of every level of
// `chain` about its normal (scratch::levelFits) in the target's terms (section 10.7),
// roughness and anisotropy made consistent with their box mips (section 17.6). `chain`:
// boxMipChain.
void fitTargets(EngineTexels& t, const std::vector<TargetFile>& files,
                const std::vector<scratch::SurfaceMap>& chain, const scratch::AsLobe& base,
                const scratch::FittedMaps& gltf, double rotation);

}  // namespace bake
