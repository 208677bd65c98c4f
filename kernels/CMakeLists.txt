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
  src/health.cpp
)
target_include_directories(mdem_kernels PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                               $<INSTALL_INTERFACE:include>
                                        PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# mdem_flags (warnings, -march, -ffp-contract=off, sanitizers) for the project's own targets only
target_link_libraries(mdem_kernels PUBLIC OpenMP::OpenMP_CXX Eigen3::Eigen $<BUILD_INTERFACE:mdem_flags>
                                   PRIVATE hwy::hwy)
set_target_properties(mdem_kernels PROPERTIES EXPORT_NAME kernels)
add_library(mdem::kernels ALIAS mdem_kernels)
# The contact law (src/contact_law-inl.hpp) is compiled for every SIMD target Highway can reach, not
# only those at least as wide as -march's: the runtime dispatch picks the CPU's best, and the tests
# can run the narrower ones (AVX2 beside AVX-512) and check that they give the same bits.
# HWY_WANT_AVX3_DL: Highway 1.0.3 leaves AVX3_DL (Ice Lake and later) out unless asked, and then
# fails to compile under -march=native on such a CPU.
target_compile_definitions(mdem_kernels PRIVATE HWY_COMPILE_ALL_ATTAINABLE HWY_WANT_AVX3_DL)

