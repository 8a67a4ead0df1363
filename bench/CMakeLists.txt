# Google Benchmark suites for the hot paths. Run: build/bench/conelab_bench (see README).
add_executable(conelab_bench kinematics_bench.cc)
target_link_libraries(conelab_bench PRIVATE conelab::core benchmark::benchmark_main
  conelab::warnings)
