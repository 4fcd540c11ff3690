# nn benches
add_executable(nn_bench ${CMAKE_CURRENT_LIST_DIR}/nn_bench.cpp)
target_link_libraries(nn_bench PRIVATE hcsl_nn TBB::tbb hcsl_warnings)
set_target_properties(nn_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
