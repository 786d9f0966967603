# Every CSV the examples write is plain (one header line, data below): each example runs on its
# shipped config and tests/plain_csv_check.py reads every CSV it wrote with numpy, no options.
if(VISCODEM_BUILD_EXAMPLES AND EXISTS /usr/bin/python3)
  set(_plain ${PROJECT_BINARY_DIR}/plain_csv)
  add_test(NAME plain_csv_capillary
           COMMAND $<TARGET_FILE:capillary_curve>
                   --config ${PROJECT_SOURCE_DIR}/examples/capillary_curve/capillary_curve.toml
                   --out ${_plain}/capillary)
  add_test(NAME plain_csv_burgers_verification
           COMMAND $<TARGET_FILE:burgers_verification> --out ${_plain}/burgers_verification)
  add_test(NAME plain_csv_oil_sand_sample
           COMMAND $<TARGET_FILE:oil_sand_sample>
                   --config ${PROJECT_SOURCE_DIR}/examples/oil_sand_sample/quick.toml
                   --out ${_plain}/oil_sand_sample)
  set_tests_properties(plain_csv_capillary plain_csv_burgers_verification
                       plain_csv_oil_sand_sample PROPERTIES FIXTURES_SETUP plain_csv_runs
                       TIMEOUT 300)
  set(_dirs ${_plain}/capillary ${_plain}/burgers_verification ${_plain}/oil_sand_sample
            ${PROJECT_BINARY_DIR}/calibrate_example_out)
  set(_fixtures plain_csv_runs calibrate_out)
  if(TARGET test_oil_sand_cyclic)
    list(APPEND _dirs ${PROJECT_BINARY_DIR}/oil_sand_cyclic_quick)
    list(APPEND _fixtures oil_sand_cyclic_quick_study)
  endif()
  # A sweep's tables lead with a text column, the sample's name (tests/oil_sand_cyclic.cmake).
  list(APPEND _dirs ${PROJECT_BINARY_DIR}/oil_sand_cyclic_sweep)
  list(APPEND _fixtures sweep_study)
  add_test(NAME plain_csv
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/plain_csv_check.py ${_dirs})
  set_tests_properties(plain_csv PROPERTIES FIXTURES_REQUIRED "${_fixtures}" TIMEOUT 120)
endif()
