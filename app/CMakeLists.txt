find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)

# The scene file: parsing (toml++), validation and the effective-scene dump.
add_library(mdem_scene scene.cpp)
target_include_directories(mdem_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mdem_scene PUBLIC mdem_flags tomlplusplus::tomlplusplus)
