# nn tests (owned by the nn work)
hcsl_add_test_exe(test_nn
  SOURCES nn/test_fwht.cpp nn/test_training.cpp nn/test_data.cpp nn/test_measurement_operator.cpp
  LIBS hcsl_nn TBB::tbb ZLIB::ZLIB)
# The command line: bad input gives one clear error line and leaves nothing behind.
add_test(NAME nn.cli_errors
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/nn/test_classify_cli.sh $<TARGET_FILE:hcsl> ${PROJECT_SOURCE_DIR})
# Real data no one here made: sklearn's digits, hcsl against an independent sklearn reference
# on exactly the same split and measurements (fails on the 2-point rule).
find_program(HCSL_SYSTEM_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(HCSL_SYSTEM_PYTHON3)
  add_test(NAME nn.sklearn_digits
    COMMAND ${HCSL_SYSTEM_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/classify_sklearn_check.py
      --hcsl $<TARGET_FILE:hcsl> --measurements 16 32 --seeds 1 2 3 4 5)
  set_tests_properties(nn.sklearn_digits PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
endif()
# The synthetic vehicle chips at M/N = 0.1: >= 99 % clean, noise curves and the smashed filter.
add_test(NAME nn.vehicle_chips
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/nn/test_vehicle_chips.sh $<TARGET_FILE:hcsl>)
set_tests_properties(nn.vehicle_chips PROPERTIES TIMEOUT 300)
# Vehicles through the twin's single-pixel camera vs the image-domain measurement path (M/N = 0.1,
# 20 dB detector noise, 10 seeds): network accuracy within 1 point (about 2 minutes).
add_test(NAME nn.spc_chips
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/nn/test_spc_chips.sh $<TARGET_FILE:hcsl> ${PROJECT_SOURCE_DIR})
set_tests_properties(nn.spc_chips PROPERTIES TIMEOUT 600)
