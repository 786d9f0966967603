# The calibrate_bitumen example on the shipped (synthetic) DSR data with its default config, then
# its figures; the second needs the first's outputs.
if(VISCODEM_BUILD_EXAMPLES)
  set(_calibrate_out ${PROJECT_BINARY_DIR}/calibrate_example_out)
  add_test(NAME calibrate_example
           COMMAND $<TARGET_FILE:calibrate_bitumen> --data ${PROJECT_SOURCE_DIR}/data/bitumen_dsr.csv
                   --out ${_calibrate_out}
                   --config ${PROJECT_SOURCE_DIR}/examples/calibrate_bitumen/config.toml)
  set_tests_properties(calibrate_example PROPERTIES FIXTURES_SETUP calibrate_out TIMEOUT 120)
  if(EXISTS /usr/bin/python3)
    add_test(NAME calibrate_example_plot
             COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/examples/calibrate_bitumen/plot.py
                     ${_calibrate_out})
    set_tests_properties(calibrate_example_plot PROPERTIES FIXTURES_REQUIRED calibrate_out TIMEOUT 120)
  endif()
endif()
