find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)

# The output writers: atomic files, CSV tables, VTU snapshots and their .pvd series. The only
# place that includes VTK (linked PRIVATE: users see plain C++ types only).
add_library(mdem_viz
  src/atomic_file.cpp
  src/fields.cpp
  src/vtu.cpp
  src/pvd.cpp
  src/csv.cpp
  src/particles_vtu.cpp
)
target_include_directories(mdem_viz PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mdem_viz PUBLIC mdem_kernels PRIVATE ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS mdem_viz MODULES ${VTK_LIBRARIES})
