cmake_minimum_required(VERSION 3.22)
project(pdlee VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(PDLEE_WERROR "Treat warnings as errors" ON)
option(PDLEE_NATIVE "Tune for the build machine (-march=native); pdlee is built where it runs" ON)
option(PDLEE_BUILD_TESTS "Build tests" ON)
option(PDLEE_BUILD_BENCH "Build benchmarks" ON)
# libFuzzer targets (fuzz/): clang only; instruments the whole library for coverage and with ASan + UBSan
option(PDLEE_FUZZ "Build the libFuzzer targets (clang)" OFF)
if(PDLEE_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(OpenMP REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow)
if(PDLEE_WERROR)
  add_compile_options(-Werror)
endif()
# -fno-math-errno lets sqrt vectorise; no -ffast-math: results must stay IEEE-reproducible.
add_compile_options($<$<CONFIG:Release>:-O3> -fno-math-errno)
if(PDLEE_NATIVE)
  add_compile_options(-march=native)
endif()

configure_file(src/pdlee/core/version.hpp.in ${CMAKE_BINARY_DIR}/generated/pdlee/core/version.hpp)

file(GLOB_RECURSE PDLEE_SOURCES CONFIGURE_DEPENDS src/pdlee/*.cpp)
add_library(pdlee_core STATIC ${PDLEE_SOURCES})
# GCC 12's avx512fintrin.h builds many intrinsics (_mm512_extractf64x4_pd, _mm512_cvtps_pd, ...) on
# _mm512_undefined_pd(), which -Wmaybe-uninitialized reports as uninitialized once inlined: a known
# false positive (GCC PR 105593), silenced for the kernel file only.
set_source_files_properties(src/pdlee/pd/bond_tiles.cpp PROPERTIES COMPILE_OPTIONS "-Wno-maybe-uninitialized")
# `pdlee study` draws its plots with this folder's study_report.py (PDLEE_TOOLS_DIR overrides it)
set_source_files_properties(src/pdlee/study/study.cpp PROPERTIES COMPILE_DEFINITIONS
                            PDLEE_TOOLS_DIR="${PROJECT_SOURCE_DIR}/tools")
target_include_directories(pdlee_core PUBLIC src ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(pdlee_core PUBLIC OpenMP::OpenMP_CXX yaml-cpp fmt::fmt nlohmann_json::nlohmann_json
                      PNG::PNG ZLIB::ZLIB PkgConfig::CAIRO)

add_executable(pdlee apps/pdlee.cpp)
target_link_libraries(pdlee PRIVATE pdlee_core CLI11::CLI11)

if(PDLEE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PDLEE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(PDLEE_FUZZ)
  add_subdirectory(fuzz)
endif()
