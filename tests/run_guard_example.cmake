# A run that goes wrong, end to end (docs/reliability.md, "Runs that go wrong"): oil_sand_sample
# on tests/blow_up_sample.toml, whose platens are far too light for their explicit update, with
# the run guard checking every step. It must stop with exit status 2 and the guard's diagnostic
# on stderr, and leave the consolidation history it wrote until then on disk as plain numeric CSV.
if(VISCODEM_BUILD_EXAMPLES AND EXISTS /usr/bin/python3)
  add_test(NAME run_guard_oil_sand_sample_blows_up
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/run_guard_example_check.py
                   $<TARGET_FILE:oil_sand_sample> ${CMAKE_CURRENT_SOURCE_DIR}/blow_up_sample.toml
                   ${PROJECT_BINARY_DIR}/run_guard_blow_up consolidation_history.csv)
  set_tests_properties(run_guard_oil_sand_sample_blows_up PROPERTIES TIMEOUT 300
                       ENVIRONMENT OMP_NUM_THREADS=1)
endif()
