add_library(mdem_kernels
  src/particles.cpp
  src/cell_list.cpp
  src/contacts.cpp
  src/boundaries.cpp
  src/integrate.cpp
  src/stress.cpp
  src/system.cpp
  src/biaxial.cpp
  src/health.cpp
)
target_include_directories(mdem_kernels PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mdem_kernels PUBLIC OpenMP::OpenMP_CXX Eigen3::Eigen mdem_flags)

# The paper's section 4 measures (analysis.hpp): the radical tessellation comes from voro++
# (Debian voro++-dev, no CMake package: found by hand).
find_path(VORO_INCLUDE_DIR voro++/voro++.hh REQUIRED)
find_library(VORO_LIBRARY voro++ REQUIRED)
add_library(mdem_analysis src/analysis.cpp)
target_include_directories(mdem_analysis SYSTEM PRIVATE ${VORO_INCLUDE_DIR})
target_link_libraries(mdem_analysis PUBLIC mdem_kernels PRIVATE ${VORO_LIBRARY})
