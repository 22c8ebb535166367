# The GL preview (adapters/gl, mdfbake preview). Each test makes its own
# context; CTest runs each in its own process, so OSMesa and EGL never share one.
# Mesa's llvmpipe keeps some allocations for the life of the process: lsan.supp names
# them for the AddressSanitizer build: lsan_options.cpp points the leak checker of these
# programs at it, and test_preview_cli.cpp passes it to the mdfbake it runs.
# The GLSL-against-CPU and filtered tests integrate libmdf's BRDF on fine grids in their own code:
# -O1 under the sanitizers too (MDF_TEST_OPTIMIZATION; at -O0 the white furnace took 32 s).
set(MDF_TEST_OPTIMIZATION -O1)
mdf_add_test(render_test
  SOURCES test_gl_context.cpp test_glsl_vs_cpu.cpp test_shader_assembly.cpp test_shader_include.cpp
          test_normal_map_orientation.cpp test_glsl_stiff.cpp test_contact_sheet.cpp
          test_filtered.cpp test_preview_cli.cpp lsan_options.cpp
  LIBS mdf::gl mdf::oiio mdf::mdf mdf::scratch fmt::fmt nlohmann_json::nlohmann_json)
target_compile_definitions(render_test PRIVATE MDF_LSAN_SUPPRESSIONS="${PROJECT_SOURCE_DIR}/tests/lsan.supp")
