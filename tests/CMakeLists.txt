find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per kernel concept; ctest runs every test case.
function(mdem_test name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE mdem_kernels GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

file(GLOB MDEM_KERNEL_TESTS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS test_*.cpp)
foreach(src ${MDEM_KERNEL_TESTS})
  get_filename_component(name ${src} NAME_WE)
  mdem_test(${name})
endforeach()
