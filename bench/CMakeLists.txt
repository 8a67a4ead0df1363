# Google Benchmark suites for the hot paths (see README: Benchmarks).
add_executable(conelab_bench kinematics_bench.cc rig_bench.cc store_bench.cc)
target_link_libraries(conelab_bench PRIVATE conelab::rig conelab::plan conelab::convert conelab::storage
  benchmark::benchmark_main
  conelab::warnings)
