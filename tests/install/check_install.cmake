# ctest (install.OutsideProjectBuildsAgainstThePackage): cmake --install the build tree BUILD into a
# fresh prefix under WORK, configure and build the outside project tests/install/consumer against it
# (find_package(mdem), CMAKE_PREFIX_PATH only), and run it.
#   cmake -DBUILD=... -DSOURCE=... -DWORK=... -DCXX=<the project's C++ compiler> [-DFLAGS=...] -P check_install.cmake
file(REMOVE_RECURSE "${WORK}")
set(prefix "${WORK}/prefix")
function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  message(STATUS "${what}: ok")
endfunction()
run("cmake --install" ${CMAKE_COMMAND} --install "${BUILD}" --prefix "${prefix}")
foreach(f include/mdem/contact_law.hpp include/mdem/scene_table.hpp include/mdem/biaxial/phases.hpp
          lib/cmake/mdem/mdemConfig.cmake)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "the install has no ${f}")
  endif()
endforeach()
if(EXISTS "${prefix}/include/mdem/biaxial/analysis.hpp")
  message(FATAL_ERROR "the install has the analysis header but not its library")
endif()
run("configure the consumer" ${CMAKE_COMMAND} -S "${SOURCE}/tests/install/consumer" -B "${WORK}/build"
    -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_COMPILER=${CXX}" "-DCMAKE_PREFIX_PATH=${prefix}"
    "-DCMAKE_CXX_FLAGS=${FLAGS}")
run("build the consumer" ${CMAKE_COMMAND} --build "${WORK}/build")
run("run the consumer" "${WORK}/build/consumer")
file(REMOVE_RECURSE "${WORK}")
