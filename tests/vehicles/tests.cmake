# Synthetic infrared vehicles (vehicles/): Embree silhouettes, thermal model, noise,
# data set writer; and the `hcsl dataset vehicles` command line.
hcsl_add_test_exe(test_vehicles
  SOURCES vehicles/test_ir_camera.cpp vehicles/test_thermal.cpp
          vehicles/test_dataset.cpp
  LIBS hcsl_vehicles TBB::tbb)
add_test(NAME cli.vehicles
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/vehicles/test_cli_vehicles.sh $<TARGET_FILE:hcsl> ${PROJECT_SOURCE_DIR})
