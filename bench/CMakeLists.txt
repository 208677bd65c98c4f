# Google Benchmark suite: one family per kernel, on the LAMMPS peer's 15840-disc packing.
#   mdem_bench [--benchmark_filter=...] [--benchmark_repetitions=5 --benchmark_report_aggregates_only=true]
# The packing is read from $MDEM_PACKING, else from bench/data/packing.data (bench/data/README.md);
# without it every benchmark is skipped with an error message. bench_biaxial.cpp (with
# MDEM_WITH_VTK) needs a cached reference assembly instead: see the top of that file.
find_package(benchmark REQUIRED)

add_executable(mdem_bench
  bench_main.cpp
  packing.cpp
  bench_cell_list.cpp
  bench_contacts.cpp
  bench_contact_law.cpp
  bench_cycle.cpp
  bench_scaling.cpp
  bench_integrate.cpp
  bench_threads.cpp
)
target_link_libraries(mdem_bench PRIVATE mdem_biaxial benchmark::benchmark)
# The biaxial test itself (the cached reference assembly, read with the state files of viz/): with
# VTK only.
if(TARGET mdem_viz)
  target_sources(mdem_bench PRIVATE bench_biaxial.cpp)
  target_link_libraries(mdem_bench PRIVATE mdem_viz)
endif()
string(TOUPPER "${CMAKE_BUILD_TYPE}" _mdem_bt)
get_target_property(_mdem_flag_opts mdem_flags INTERFACE_COMPILE_OPTIONS)
list(JOIN _mdem_flag_opts " " _mdem_flag_opts)
target_compile_definitions(mdem_bench PRIVATE
  MDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MDEM_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
  MDEM_CXX_FLAGS="${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_mdem_bt}} ${_mdem_flag_opts}")
