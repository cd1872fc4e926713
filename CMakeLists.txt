cmake_minimum_required(VERSION 3.22)
project(mobman VERSION 0.1.0 LANGUAGES CXX)

# mobman: high-fidelity simulation studies of neuro-fuzzy mobile-manipulator
# navigation (Mbede et al.). See README.md and docs/.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
include(GNUInstallDirs)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MOBMAN_BUILD_TESTS "Build the GoogleTest suites" ON)
option(MOBMAN_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(MOBMAN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MOBMAN_FUZZ "Build the libFuzzer targets (clang; scripts/fuzz.sh)" OFF)
option(MOBMAN_BUILD_PYTHON "Build the Python module (pybind11; not in the sanitizer build)" ON)
option(MOBMAN_PCH "With clang, precompile the heavy third-party headers (Simbody, Eigen, CLI11, JSON, GoogleTest)" ON)

# Three of UndefinedBehaviorSanitizer's checks are left out: object-size,
# pointer-overflow and alignment. Their code in every one of Eigen's small
# fixed-size expressions stopped clang from inlining them (the sanitized
# navigation ran 20 times slower than the plain one, 10 times with these
# three off). AddressSanitizer finds the out-of-bounds accesses object-size
# looks for, and a misaligned Eigen vector faults in any build (aligned SSE
# loads); address arithmetic that wraps around is the one class of undefined
# behaviour left unchecked.
if(MOBMAN_SANITIZE AND NOT MOBMAN_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=object-size,pointer-overflow,alignment
                      -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # Under ASan, Eigen switches to its own aligned malloc (it cannot trust
  # glibc's alignment check there), while Ceres, built without ASan, uses
  # malloc: a matrix allocated in Ceres and freed here would go to the wrong
  # free. glibc's and ASan's malloc both return 16-byte aligned blocks, which
  # is all Eigen needs on x86-64 (EIGEN_DEFAULT_ALIGN_BYTES 16).
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

if(MOBMAN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MOBMAN_FUZZ needs clang (libFuzzer): configure with "
                        "-DCMAKE_CXX_COMPILER=clang++, or run scripts/fuzz.sh")
  endif()
  # Coverage for libFuzzer in all of the project's code, with the same
  # sanitizers as MOBMAN_SANITIZE (and the same Eigen allocation note). With
  # MOBMAN_BUILD_TESTS the same objects also make the sanitized test
  # programs (linked without libFuzzer): one build serves both, which is
  # how .ci/run uses it (scripts/test.sh --sanitize).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize=object-size,pointer-overflow,alignment
                      -fno-omit-frame-pointer -fno-sanitize-recover=undefined
                      -fsanitize-coverage-ignorelist=${PROJECT_SOURCE_DIR}/tests/fuzz/coverage_ignorelist.txt)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

# The Python module links the static libraries into a shared object, so
# they are position-independent; -fno-semantic-interposition keeps the
# calls within a library as direct (and inlinable) as -fPIE made them.
if(MOBMAN_SANITIZE OR MOBMAN_FUZZ)
  set(MOBMAN_BUILD_PYTHON OFF)
endif()
if(MOBMAN_BUILD_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options(-fno-semantic-interposition)
endif()

# Warnings for the project's own targets.
add_library(mobman_warnings INTERFACE)
target_compile_options(mobman_warnings INTERFACE
  -Wall -Wextra -Wshadow -Wnon-virtual-dtor -Woverloaded-virtual)

# Precompiled headers, with clang only (the sanitizer and fuzzing build):
# Simbody.h alone costs 4 s and 340 MB per translation unit, CLI11 5.6 s,
# nlohmann/json 2 s, GoogleTest 1.4 s, and most translation units include
# several of them. Measured on this project: with clang a PCH made a study's
# translation unit 17 % and a test's 32 % faster to compile; with GCC 12 it
# made them slower (14.5 s instead of 12.0 s: its 330 MB .gch costs more to
# load than the headers to parse), so GCC builds without; and since CI
# builds with both, a PCH cannot hide a missing #include.
function(mobman_precompile target)
  if(MOBMAN_PCH AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    target_precompile_headers(${target} PRIVATE ${ARGN})
  endif()
endfunction()

# --- Dependencies (Debian packages, see scripts/install-deps.sh) -------------
find_package(Simbody CONFIG REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
# Ceres built by scripts/install-deps.sh without SuiteSparse (licence: see
# that script); never Debian's libceres, which links GPL code.
set(MOBMAN_CERES_DIR "/opt/mobman-deps/ceres-2.1.0" CACHE PATH
    "Prefix of the Ceres build made by scripts/install-deps.sh")
if(DEFINED ENV{MOBMAN_DEPS_PREFIX})
  set(MOBMAN_CERES_DIR "$ENV{MOBMAN_DEPS_PREFIX}/ceres-2.1.0")
endif()
find_package(Ceres 2.1 REQUIRED CONFIG PATHS "${MOBMAN_CERES_DIR}" NO_DEFAULT_PATH)

# Debian's Simbody is built without NDEBUG and has NDEBUG-dependent members
# in StateImpl.h: every translation unit that sees Simbody headers must be
# compiled with -UNDEBUG, whatever the build type (ENVIRONMENT pitfall 1).
add_library(mobman_simbody INTERFACE)
target_link_libraries(mobman_simbody INTERFACE SimTKsimbody SimTKmath SimTKcommon)
target_compile_options(mobman_simbody INTERFACE -UNDEBUG)
set_target_properties(mobman_simbody PROPERTIES EXPORT_NAME simbody)

# urdfdom exports no target, only variables.
add_library(mobman_urdfdom INTERFACE)
target_include_directories(mobman_urdfdom SYSTEM INTERFACE ${urdfdom_INCLUDE_DIRS})
target_link_libraries(mobman_urdfdom INTERFACE ${urdfdom_LIBRARIES} tinyxml)
set_target_properties(mobman_urdfdom PROPERTIES EXPORT_NAME urdfdom)

# Simbody's LAPACK calls go to whichever libblas.so.3 / liblapack.so.3 the
# system's alternatives name. ATLAS (pulled in by several -dev packages)
# takes code paths that depend on the data's address, so the same run gave
# results differing in the last bits, and then by the integration's chaos
# visibly, when only the heap layout differed (a longer file name, one more
# YAML key). The programs therefore carry a DT_RPATH to Debian's reference
# BLAS and LAPACK (libblas3, liblapack3): DT_RPATH, unlike RUNPATH, also
# applies to the libraries' own dependencies (docs/navigation.md).
set(MOBMAN_REFERENCE_LAPACK_DIRS
    "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/lapack;/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/blas")
if(EXISTS "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/lapack/liblapack.so.3" AND
   EXISTS "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/blas/libblas.so.3")
  add_link_options("LINKER:--disable-new-dtags")
  list(APPEND CMAKE_BUILD_RPATH ${MOBMAN_REFERENCE_LAPACK_DIRS})
  list(APPEND CMAKE_INSTALL_RPATH ${MOBMAN_REFERENCE_LAPACK_DIRS})
  # The same for a program that links the installed package (the quirk stays
  # inside mobman::simbody, which every mobman target carries).
  string(REPLACE ";" ":" _mobman_lapack_rpath "${MOBMAN_REFERENCE_LAPACK_DIRS}")
  target_link_options(mobman_simbody INTERFACE
    "$<INSTALL_INTERFACE:LINKER:--disable-new-dtags>"
    "$<INSTALL_INTERFACE:LINKER:-rpath,${_mobman_lapack_rpath}>")
else()
  message(WARNING "Debian's reference BLAS and LAPACK (libblas3, liblapack3) were not found: "
                  "results may then differ in the last bits between runs (see CMakeLists.txt)")
endif()

# Where the shipped robot files and scripts live, for the default paths: in
# the build tree studies/ of the source tree; installed, share/mobman/ of the
# prefix, found relative to libmobman_data.so wherever the prefix is moved
# (model/src/data_directory.cc).
set(MOBMAN_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/studies")
set(MOBMAN_INSTALL_DATADIR "${CMAKE_INSTALL_DATADIR}/mobman")
set(MOBMAN_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/mobman")
# The installed program and libraries find libmobman_cvode.so and
# libmobman_data.so next to themselves.
list(APPEND CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}" "$ORIGIN")

add_subdirectory(model)
add_subdirectory(integrators)
add_subdirectory(control)
add_subdirectory(planning)
add_subdirectory(identification)
add_subdirectory(studies)

if(MOBMAN_BUILD_PYTHON)
  add_subdirectory(python)
endif()
include(cmake/install.cmake)

if(MOBMAN_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
elseif(MOBMAN_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
