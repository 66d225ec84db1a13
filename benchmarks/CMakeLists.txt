add_executable(benchmark benchmark.cc)
target_link_libraries(benchmark fdem)
deal_ii_setup_target(benchmark)
target_compile_definitions(benchmark PRIVATE FDEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# a smoke run so that the benchmark keeps building and running
add_test(NAME benchmark.smoke COMMAND benchmark --tets 1000 --heat-tets 1000 --contact-tets 1000 --steps 2 --repeat 1 --coupled off
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
# an unknown option is refused with the usage line (it does not start the
# full default run)
add_test(NAME benchmark.unknown_option COMMAND benchmark --help)
set_tests_properties(benchmark.unknown_option PROPERTIES WILL_FAIL TRUE)
