# perf/: Google Benchmark suites. Figures go to perf/RESULTS.md with machine, date, commit and
# the command. Never asserted in tests.
add_executable(bench_hex_cycle bench_hex_cycle.cpp)
target_link_libraries(bench_hex_cycle PRIVATE ejecta_core benchmark::benchmark ejecta_warnings)
target_compile_definitions(bench_hex_cycle PRIVATE EJECTA_COMMIT_FOR_BENCH="${EJECTA_GIT_COMMIT}")
set_target_properties(bench_hex_cycle PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
add_executable(bench_sph bench_sph.cpp)
target_link_libraries(bench_sph PRIVATE ejecta_core benchmark::benchmark ejecta_warnings)
set_target_properties(bench_sph PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
add_executable(bench_contact bench_contact.cpp)
target_link_libraries(bench_contact PRIVATE ejecta_core benchmark::benchmark ejecta_warnings)
set_target_properties(bench_contact PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
