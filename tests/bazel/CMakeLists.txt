# mdfbake as a build system's action: --list-inputs/--list-outputs against what a bake
# writes, --hermetic bakes byte for byte (test_lists.cpp).
mdf_add_test(test_bake_lists SOURCES test_lists.cpp
             LIBS tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
