cmake_minimum_required(VERSION 3.25)
project(mdem VERSION 0.1.0 LANGUAGES CXX)

# Build options (.ci/run builds each one both ways: the default build, build-asan with
# MDEM_SANITIZE=ON and MDEM_BENCHMARKS=OFF, build-portable with MDEM_WITH_VTK=OFF and MDEM_NATIVE=OFF):
#   MDEM_NATIVE      -march=native (default ON: this machine's AVX-512); OFF gives a portable x86-64 build
#   MDEM_SANITIZE    AddressSanitizer + UndefinedBehaviorSanitizer (default OFF)
#   MDEM_WITH_VTK    the files of viz/ and the mdem app (default ON); OFF builds the kernels, the
#                    scene, the biaxial module, the analysis and their tests
#   MDEM_BENCHMARKS  the Google Benchmark suite (default ON)
option(MDEM_NATIVE "Build for the host CPU (-march=native)" ON)
option(MDEM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MDEM_WITH_VTK "Build the VTK writers and the mdem application" ON)
option(MDEM_BENCHMARKS "Build the Google Benchmark suite" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_package(OpenMP REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(hwy 1.0 REQUIRED)  # Google Highway (libhwy-dev): the contact law's SIMD vectors
find_package(tomlplusplus REQUIRED)  # the scene files

# Flags for the project's own targets.
add_library(mdem_flags INTERFACE)
# -ffp-contract=off: no compiler fuses a*b + c on its own (g++ does by default, clang within an
# expression); the fused multiply-adds that the contact law wants are written out, so g++ and
# clang give the same bits.
target_compile_options(mdem_flags INTERFACE -Wall -Wextra -fno-math-errno -ffp-contract=off)
if(MDEM_NATIVE)
  target_compile_options(mdem_flags INTERFACE -march=native)
endif()
if(MDEM_SANITIZE)
  target_compile_options(mdem_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(mdem_flags INTERFACE -fsanitize=address,undefined)
endif()

add_subdirectory(kernels)
add_subdirectory(scene)
add_subdirectory(biaxial)
if(MDEM_WITH_VTK)
  add_subdirectory(viz)
  add_subdirectory(app)
endif()

# cmake --install: the libraries as a CMake package, find_package(mdem) -> mdem::kernels,
# mdem::scene, mdem::biaxial, with their public headers (tests/install/ builds an outside project
# against it). The app, viz and the analysis (voro++) are not part of it.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS mdem_kernels mdem_scene mdem_biaxial EXPORT mdemTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY kernels/include/ scene/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY biaxial/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} PATTERN analysis.hpp EXCLUDE)
install(EXPORT mdemTargets NAMESPACE mdem:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mdem)
configure_package_config_file(cmake/mdemConfig.cmake.in ${PROJECT_BINARY_DIR}/mdemConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mdem)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/mdemConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/mdemConfig.cmake ${PROJECT_BINARY_DIR}/mdemConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mdem)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()

if(MDEM_BENCHMARKS)
  add_subdirectory(bench)
endif()
