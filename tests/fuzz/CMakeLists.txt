# libFuzzer targets (clang, CONELAB_FUZZ=ON; see deploy/fuzz.sh): campaign validation from JSON
# and from protobuf bytes, the server's config file, trace BLOB decoding, the BW-VG serial stream. The seed corpus is in
# corpus/<target>/; CTest runs each target for CONELAB_FUZZ_SECONDS on a copy of it.
set(CONELAB_FUZZ_SECONDS 10 CACHE STRING "Seconds each fuzz target runs under CTest")
set(CONELAB_FUZZ_RUNS -1 CACHE STRING "Executions each fuzz target runs (-1: until the time is up)")
# One input's wall-clock bound [s]; the long checks raise it (a busy machine may deschedule a
# fuzzer for seconds: that is not a hang).
set(CONELAB_FUZZ_TIMEOUT 10 CACHE STRING "Seconds one fuzz input may take")
math(EXPR conelab_fuzz_timeout "${CONELAB_FUZZ_SECONDS} + 300")

function(conelab_fuzz_target name)
  add_executable(${name} ${name}_fuzz.cc)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE ${ARGN})
  set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus-${name})
  add_test(NAME fuzz_${name}
    COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1
      sh -c "mkdir -p '${work}' && exec \"$0\" -max_total_time=${CONELAB_FUZZ_SECONDS} -runs=${CONELAB_FUZZ_RUNS} -seed=1 -timeout=${CONELAB_FUZZ_TIMEOUT} -rss_limit_mb=2048 -max_len=8192 -print_final_stats=1 '${work}' '${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}'"
      $<TARGET_FILE:${name}>)
  set_tests_properties(fuzz_${name} PROPERTIES TIMEOUT ${conelab_fuzz_timeout})
endfunction()

conelab_fuzz_target(campaign_json conelab::plan)
conelab_fuzz_target(campaign_proto conelab::plan)
conelab_fuzz_target(config_json conelab::convert conelab::server_config conelab::lab_config)
conelab_fuzz_target(trace_blob conelab::storage)
conelab_fuzz_target(bwvg_stream conelab::hardware)

add_executable(fuzz_seed_writer seed_writer.cc)
target_link_libraries(fuzz_seed_writer PRIVATE conelab::plan conelab::storage)
