find_package(CLI11 REQUIRED)

# The run driver (biaxial test phases, run folder, state files) as a library the tests can link.
add_library(mdem_app biaxial_run.cpp checkpoint.cpp output.cpp particle_file.cpp analysis_run.cpp)
target_include_directories(mdem_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mdem_app PUBLIC mdem_biaxial mdem_analysis mdem_scene tomlplusplus::tomlplusplus)
if(TARGET mdem_viz)
  target_link_libraries(mdem_app PUBLIC mdem_viz)
endif()

add_executable(mdem main.cpp)
target_link_libraries(mdem PRIVATE mdem_app CLI11::CLI11)
