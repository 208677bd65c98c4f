# The scene file: parsing (toml++), validation and the effective-scene dump. Needs no VTK: built
# (and tested) with every option.
add_library(mdem_scene src/scene.cpp)
target_include_directories(mdem_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mdem_scene PUBLIC mdem_kernels PRIVATE tomlplusplus::tomlplusplus)  # kernels: mdem/format.hpp
