find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per concept (tests/test_<concept>.cpp); ctest runs every test case.
# test_scene*.cpp link the scene library, test_viz*.cpp the VTK writers, test_app*.cpp the app,
# test_analysis*.cpp the analysis library, the rest the biaxial module and the kernels.
function(mdem_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE MDEM_SOURCE_DIR_FALLBACK="${PROJECT_SOURCE_DIR}")
  # the thread-count tests of the kernels thread every loop of their small systems
  # (parallel_threshold, mdem/threading.hpp; tests/packing_support.hpp: every_loop_threaded)
  set(threshold "")
  if(name MATCHES "^test_(system|contacts)$")
    set(threshold ENVIRONMENT_MODIFICATION "MDEM_PARALLEL_THRESHOLD=set:0")
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "MDEM_SOURCE_DIR=${PROJECT_SOURCE_DIR}" ${threshold})
endfunction()

file(GLOB MDEM_TESTS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS test_*.cpp)
foreach(src ${MDEM_TESTS})
  get_filename_component(name ${src} NAME_WE)
  if(name MATCHES "^test_scene")
    mdem_test(${name} mdem_scene tomlplusplus::tomlplusplus)
  elseif(name MATCHES "^test_viz")
    if(MDEM_WITH_VTK)
      mdem_test(${name} mdem_viz)
    endif()
  elseif(name MATCHES "^test_app")
    if(MDEM_WITH_VTK)
      mdem_test(${name} mdem_app)
      # the end-to-end tests run the mdem binary as a child process
      target_compile_definitions(${name} PRIVATE MDEM_BINARY="$<TARGET_FILE:mdem>"
                                                 MDEM_TEST_CACHE="${CMAKE_BINARY_DIR}/test-cache")
      add_dependencies(${name} mdem)
    endif()
  elseif(name MATCHES "^test_analysis")
    mdem_test(${name} mdem_analysis)
  else()
    mdem_test(${name} mdem_biaxial)
  endif()
endforeach()

# test_contacts runs the contact passes on every SIMD target the kernels were compiled for: it sees
# the same Highway target list as mdem_kernels (kernels/CMakeLists.txt).
target_link_libraries(test_contacts PRIVATE hwy::hwy)
target_compile_definitions(test_contacts PRIVATE HWY_COMPILE_ALL_ATTAINABLE HWY_WANT_AVX3_DL)

# GCC 12 with the sanitizers at -O3 warns of a maybe-uninitialized std::function inside
# libstdc++'s <regex> (test_scene.cpp uses std::regex); a false positive in the system headers.
if(MDEM_SANITIZE AND TARGET test_scene AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(test_scene.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
endif()

# The studies workflow (workflow/Snakefile, README "Studies"): a 2 x 2 sweep of a 2000-disc
# specimen stopped by SIGINT and resumed with the same command, bad sweep configs refused, the
# paper's plan and the paper on the small scene, byte-identity with mdem run (test_studies.py,
# about 70 s); the Slurm profile through stand-ins for sbatch, sacct and scancel
# (test_slurm_profile.py, about 50 s). Skipped when snakemake is not installed (scripts/setup.sh installs it); not in the
# sanitizer build (the resume paths they drive are test_app_resume's there). Both run Snakemake in the source tree, whose
# .snakemake folder (locks, job metadata, logs) every Snakemake run there shares: never at once (`ctest -j2` once failed
# slurm_profile beside studies, before any job was submitted).
if(MDEM_WITH_VTK AND NOT MDEM_SANITIZE)
  foreach(t studies slurm_profile)
    add_test(NAME workflow.${t}
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/workflow/test_${t}.py $<TARGET_FILE:mdem>)
    set_tests_properties(workflow.${t} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900
                         ENVIRONMENT "OMP_WAIT_POLICY=passive" RESOURCE_LOCK snakemake_in_source_tree)
  endforeach()
endif()

# The kernels as a library: cmake --install gives a CMake package that an outside project builds
# against (tests/install/). A sanitized build's libraries need the sanitizers at the consumer's link,
# and the consumer is built with the project's compiler: the libraries' OpenMP runtime (libgomp for
# g++, libomp for clang) is the one the consumer's find_dependency(OpenMP) must find.
set(_mdem_consumer_flags "")
if(MDEM_SANITIZE)
  set(_mdem_consumer_flags "-fsanitize=address,undefined")
endif()
add_test(NAME install.OutsideProjectBuildsAgainstThePackage
         COMMAND ${CMAKE_COMMAND} -DBUILD=${CMAKE_BINARY_DIR} -DSOURCE=${PROJECT_SOURCE_DIR}
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/install-check "-DFLAGS=${_mdem_consumer_flags}"
                 -DCXX=${CMAKE_CXX_COMPILER} -P ${CMAKE_CURRENT_SOURCE_DIR}/install/check_install.cmake)
