# Synthetic infrared vehicles (scene/vehicles/): Embree silhouettes, thermal model, noise,
# data set writer; and the `hcsl dataset vehicles` command line.
hcsl_add_test_exe(test_vehicles
  SOURCES scene/vehicles/test_ir_camera.cpp scene/vehicles/test_thermal.cpp
          scene/vehicles/test_dataset.cpp
  LIBS hcsl_vehicles TBB::tbb)
add_test(NAME cli.vehicles
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/scene/vehicles/test_cli_vehicles.sh $<TARGET_FILE:hcsl> ${PROJECT_SOURCE_DIR})
