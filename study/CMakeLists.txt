# End-to-end design studies: simulate -> reconstruct -> evaluate per point, shards, baselines.
add_library(hcsl_study STATIC
  key_path.cpp
  figure.cpp
  shard.cpp
  solver_options.cpp
  study_spec.cpp
  point_run.cpp
  study_tables.cpp
  study_run.cpp
  regression.cpp
  shard_merge.cpp
  classification_point.cpp
  spc_point.cpp
)
target_link_libraries(hcsl_study PUBLIC hcsl_recon hcsl_twin hcsl_nn hcsl_vehicles hcsl_spc hcsl_scene hcsl_optics hcsl_core TBB::tbb
  PRIVATE hcsl_warnings)
