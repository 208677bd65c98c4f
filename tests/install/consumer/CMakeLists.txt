# An outside project: drives the contact law, the contact list and the integrator of an installed
# mdem (find_package(mdem)), and reads a scene with its biaxial module. Built and run by
# tests/install/check_install.cmake.
cmake_minimum_required(VERSION 3.25)
project(mdem_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(mdem 0.1 REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE mdem::biaxial)
