add_library(mdem_kernels
  src/particles.cpp
  src/cell_list.cpp
  src/contact_law.cpp
  src/contacts.cpp
  src/boundaries.cpp
  src/integrate.cpp
  src/stress.cpp
  src/system.cpp
  src/threading.cpp
  src/biaxial.cpp
  src/health.cpp
)
target_include_directories(mdem_kernels PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                        PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mdem_kernels PUBLIC OpenMP::OpenMP_CXX Eigen3::Eigen mdem_flags PRIVATE hwy::hwy)
# The contact law (src/contact_law-inl.hpp) is compiled for every SIMD target Highway can reach, not
# only those at least as wide as -march's: the runtime dispatch picks the CPU's best, and the tests
# can run the narrower ones (AVX2 beside AVX-512) and check that they give the same bits.
# HWY_WANT_AVX3_DL: Highway 1.0.3 leaves AVX3_DL (Ice Lake and later) out unless asked, and then
# fails to compile under -march=native on such a CPU.
target_compile_definitions(mdem_kernels PRIVATE HWY_COMPILE_ALL_ATTAINABLE HWY_WANT_AVX3_DL)

# The paper's section 4 measures (analysis.hpp): the radical tessellation comes from voro++
# (Debian voro++-dev, no CMake package: found by hand).
find_path(VORO_INCLUDE_DIR voro++/voro++.hh REQUIRED)
find_library(VORO_LIBRARY voro++ REQUIRED)
add_library(mdem_analysis src/analysis.cpp)
target_include_directories(mdem_analysis SYSTEM PRIVATE ${VORO_INCLUDE_DIR})
target_link_libraries(mdem_analysis PUBLIC mdem_kernels PRIVATE ${VORO_LIBRARY})
