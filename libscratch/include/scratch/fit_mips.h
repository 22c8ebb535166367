// Level-0 maps made consistent with the mips an engine builds from them (MATH.md section
// 17.6). A glTF's PNG (and every engine target's) holds level 0 only; the engine makes
// the other levels by 2×2 box means of its channels. The fit of each level (fit.h) is
// what that level should show, and the box mean of level 0's fit is not it: the texels
// below are chosen so that the engine's own box mips come closest, in least squares over
// the pyramid, to the per-level targets. Pure math: no I/O.
#pragma once

#include <vector>

#include "scratch/fit.h"

namespace scratch {

// The levels of a width × height map that exact 2×2 halving reaches, the base included:
// 1 + the number of times both sides halve evenly (a 1024² map: 11, down to 1×1; 512×256:
// 9, down to 2×1; an odd side: 1, the base alone).
int boxMipLevels(int width, int height);

// The level-0 texels (`channels` floats a texel, width × height) whose box mips come
// closest to `targets` (targets[l]: level l, (width >> l) × (height >> l) texels of
// `channels` floats; 1 <= targets.size() <= boxMipLevels): for each channel in `fitted`,
// the minimum of the sum over the levels of each level's mean squared difference (every
// level weighed alike), in closed form (a pull-push over the Haar decomposition, MATH.md
// 17.6), then clamped to [lo, hi]; the other channels are targets[0]'s. Targets that are
// already the box mips of their level 0 give it back, bit for bit where every level is
// one constant. Throws std::invalid_argument for sizes that disagree. Parallel (TBB); the
// result does not depend on the thread count.
std::vector<float> mipConsistentBase(const std::vector<std::vector<float>>& targets, int width,
                                     int height, int channels, const std::vector<int>& fitted,
                                     float lo, float hi);

// The lobe each level's fit is for: the extension's about z; core glTF's isotropic one
// about the level's normal; an anisotropic one about the level's normal, as Unreal,
// Unity and Godot shade (their frames orthonormal about the normal, MATH.md 10.7).
enum class LevelLobe { Extension, Isotropic, AboutNormal };

// What every level of `chain` that boxMipLevels reaches (box mips with the moments of
// level 0; the other levels' normals alone are read) should show, 4 floats a texel as
// MaterialMaps::gltf. Level 0: fitStockMaps for Extension and Isotropic, materialMaps' widened lobe
// for AboutNormal. Level l >= 1: the stock lobe (centred at z, or at the level's normal) closest in
// L2 to the mixture of its four texels' targets on level l - 1 (level 0's: texelTarget; above,
// their fits), by a fixed point of its normal equations (MATH.md 17.6). Throws as
// fitStockMaps. `level0`, when given, is level 0's fit already made. Parallel (TBB); the
// result does not depend on the thread count.
std::vector<std::vector<float>> levelFits(const std::vector<SurfaceMap>& chain, const AsLobe& base,
                                          LevelLobe lobe,
                                          const std::vector<float>* level0 = nullptr);

// fitForStockEngine on chain[0] (the model chosen at level 0, both models' errors there),
// its four channels made mip-consistent (mipConsistentBase) with levelFits for that model
// on every level that boxMipLevels reaches: roughness and strength in [0, 1], and the
// direction (cos, sin) relative to the material's rotation (gltfLobe(base).direction),
// folded about it, in [-1, 1] and turned back, its length kept (section 17.6).
FittedMaps fitMipConsistent(const std::vector<SurfaceMap>& chain, const AsLobe& base);

}  // namespace scratch
