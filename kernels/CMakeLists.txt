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
