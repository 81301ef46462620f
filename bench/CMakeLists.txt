add_executable(triax_bench
  read_bench.cpp
  fit_bench.cpp
  allan_bench.cpp
)
target_link_libraries(triax_bench PRIVATE triax::triax benchmark::benchmark benchmark::benchmark_main fmt::fmt triax_warnings)
