# The reference-system benchmark (a measurement, never a test).
add_executable(bench_reference bench_reference.cpp)
target_link_libraries(bench_reference PRIVATE dragdem_run dragdem_options CLI11::CLI11)
