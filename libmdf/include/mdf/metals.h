// Named metal presets: linear-RGB reflectance at normal incidence (F0) for Schlick's
// Fresnel.
//
// Source: N. Hoffman, "Physics and Math of Shading", SIGGRAPH 2015 course "Physically
// Based Shading in Theory and Practice", table of metal F0 values in linear RGB
// (computed from measured spectral indices of refraction). Chrome is that table's
// chromium.
#pragma once

#include <array>
#include <optional>
#include <string_view>

namespace mdf {

struct MetalPreset {
  std::string_view name;
  std::array<double, 3> f0;  // linear RGB
};

inline constexpr std::array<MetalPreset, 6> kMetalPresets = {{
    {"aluminium", {0.913, 0.922, 0.924}},
    {"silver", {0.972, 0.960, 0.915}},
    {"iron", {0.560, 0.570, 0.580}},
    {"copper", {0.955, 0.638, 0.538}},
    {"gold", {1.000, 0.766, 0.336}},
    {"chrome", {0.550, 0.556, 0.554}},
}};

constexpr std::optional<MetalPreset> findMetal(std::string_view name) {
  for (const MetalPreset& m : kMetalPresets)
    if (m.name == name) return m;
  return std::nullopt;
}

}  // namespace mdf
