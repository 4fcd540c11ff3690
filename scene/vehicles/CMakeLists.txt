add_library(hcsl_vehicles STATIC placeholder.cpp)
target_link_libraries(hcsl_vehicles PUBLIC hcsl_core hcsl_optics embree TBB::tbb PRIVATE hcsl_warnings)
