find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)

# The files: atomic files, CSV tables, VTU snapshots and their .pvd series, versioned binary files
# (state files, checkpoints) and the reference assembly's cache names. The only place that includes
# VTK (linked PRIVATE: users see plain C++ types only).
add_library(mdem_viz
  src/atomic_file.cpp
  src/fields.cpp
  src/vtu.cpp
  src/pvd.cpp
  src/csv.cpp
  src/particles_vtu.cpp
  src/binary_io.cpp
  src/state_io.cpp
)
target_include_directories(mdem_viz PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mdem_viz PUBLIC mdem_biaxial PRIVATE ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS mdem_viz MODULES ${VTK_LIBRARIES})
