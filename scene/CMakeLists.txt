# The scene file: parsing (toml++), validation and the effective-scene dump. Needs no VTK: built
# (and tested) with every option.
add_library(mdem_scene src/scene.cpp)
target_include_directories(mdem_scene PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                             $<INSTALL_INTERFACE:include>)
target_link_libraries(mdem_scene PUBLIC mdem_kernels PRIVATE tomlplusplus::tomlplusplus)  # kernels: mdem/format.hpp
set_target_properties(mdem_scene PROPERTIES EXPORT_NAME scene)
add_library(mdem::scene ALIAS mdem_scene)
