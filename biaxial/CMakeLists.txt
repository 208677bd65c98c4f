# The biaxial test (the paper's protocol) on the kernels: specimen generation, the loading frame,
# membranes, servo, measures, the compression. Knows nothing of files.
add_library(mdem_biaxial
  src/specimen.cpp
  src/platens.cpp
  src/membranes.cpp
  src/measures.cpp
  src/servo.cpp
  src/compression.cpp
  src/open_run.cpp
  src/pair_classes.cpp
  src/laws.cpp
  src/failures.cpp
  src/phases.cpp
  src/loading.cpp
  src/reference.cpp
)
target_include_directories(mdem_biaxial PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                               $<INSTALL_INTERFACE:include>)
target_link_libraries(mdem_biaxial PUBLIC mdem_kernels mdem_scene)
set_target_properties(mdem_biaxial PROPERTIES EXPORT_NAME biaxial)
add_library(mdem::biaxial ALIAS mdem_biaxial)

# The paper's section 4 measures (analysis.hpp): the radical tessellation comes from voro++
# (Debian voro++-dev, no CMake package: found by hand).
find_path(VORO_INCLUDE_DIR voro++/voro++.hh REQUIRED)
find_library(VORO_LIBRARY voro++ REQUIRED)
add_library(mdem_analysis src/analysis.cpp)
target_include_directories(mdem_analysis SYSTEM PRIVATE ${VORO_INCLUDE_DIR})
target_link_libraries(mdem_analysis PUBLIC mdem_biaxial PRIVATE ${VORO_LIBRARY})
