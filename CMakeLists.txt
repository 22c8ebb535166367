cmake_minimum_required(VERSION 3.25)
project(mdfbake VERSION 0.1.0 DESCRIPTION "Bakes scratched and brushed metal materials" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MDF_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MDF_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(MDF_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
# The tests' own code is a thin driver of the libraries, which keep the build type's
# optimisation: compiled at -O1 (-O0 under the sanitizers) it builds a third faster.
set(MDF_TEST_OPTIMIZATION "-O1" CACHE STRING "Optimisation of the test programs' own sources")

# Each library's sources compiled a few to one unit: they share their headers' inline
# code (fmt, nlohmann-json, toml++, the scene's tables), which the optimiser would
# otherwise compile once per source (docs/benchmarks.md, "Build").
option(MDF_UNITY_BUILD "Compile each target's sources in batches (CMake unity builds)" ON)
if(MDF_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
endif()
# The linker: lld or gold where the toolchain has them; either links a test program in
# half the time of BFD's ld (docs/benchmarks.md, "Build").
include(CheckLinkerFlag)
foreach(ld lld gold)
  check_linker_flag(CXX -fuse-ld=${ld} MDF_HAVE_LD_${ld})
  if(MDF_HAVE_LD_${ld})
    add_link_options(-fuse-ld=${ld})
    break()
  endif()
endforeach()

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(MdfDependencies)

# Warnings on everywhere; no fast-math anywhere (the stable forms of MATH.md rely on
# IEEE semantics: log1p, exact zero tests, no reassociation).
add_library(mdf_warnings INTERFACE)
target_compile_options(mdf_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                       -Wno-sign-conversion -fno-fast-math)
if(MDF_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(libmdf)
add_subdirectory(libscratch)
add_subdirectory(libfiles)
add_subdirectory(libgeom)
add_subdirectory(adapters)
if(MDF_WITH_EMBREE)
  add_subdirectory(libreference)
endif()
add_subdirectory(libscene)
add_subdirectory(libbake)
add_subdirectory(cli)

if(MDF_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MDF_BUILD_BENCH)
  add_subdirectory(bench)
endif()

install(FILES man/mdfbake.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
