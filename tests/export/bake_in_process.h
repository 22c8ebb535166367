// Shared by the export stage's tests: a scene baked in process, every stage required to
// succeed.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "bake/engine.h"

namespace export_test {

// Writes `text` as dir/s.toml and runs its bake with the real stages.
inline void bakeInProcess(const std::filesystem::path& dir, const std::string& text) {
  { std::ofstream(dir / "s.toml") << text; }
  bake::Bake engine(bake::loadJob((dir / "s.toml").string()), {});
  bake::FunctionRunner runner;
  for (const auto& r : engine.run(
           runner, [](const bake::Stage&) -> bake::Progress& { return bake::Progress::none(); }))
    ASSERT_TRUE(r.ok) << r.id << ": " << r.error;
}

}  // namespace export_test
