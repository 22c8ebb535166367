#!/usr/bin/env bash
# Installs what is missing, builds mdfbake (Release) and runs the main job on the
# built-in default scene, writing into out/.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release
exe=build/release/cli/mdfbake
# The built-in default scene: normal map, LUT, contact sheet and cost table into out/.
"$exe" bake
