add_library(hcsl_nn STATIC placeholder.cpp)
target_link_libraries(hcsl_nn PUBLIC hcsl_core Eigen3::Eigen TBB::tbb PRIVATE hcsl_warnings)
