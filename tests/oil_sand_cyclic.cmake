# The quick oil-sand study and a small sieve-curve (PSD) study through the flagship example, then
# the checks of their summary.csv (skipped doctest cases of test_oil_sand_cyclic, run with
# --no-skip).
if(VISCODEM_BUILD_EXAMPLES AND TARGET test_oil_sand_cyclic)
  set(_quick_out ${PROJECT_BINARY_DIR}/oil_sand_cyclic_quick)
  add_test(NAME oil_sand_cyclic_quick
           COMMAND $<TARGET_FILE:oil_sand_cyclic>
                   --config ${PROJECT_SOURCE_DIR}/examples/oil_sand_cyclic/quick.toml
                   --out ${_quick_out})
  set_tests_properties(oil_sand_cyclic_quick PROPERTIES FIXTURES_SETUP quick_study TIMEOUT 900)
  add_test(NAME oil_sand_cyclic_quick_checks
           COMMAND $<TARGET_FILE:test_oil_sand_cyclic> --no-intro --no-skip
                   "--test-case=quick oil-sand study*")
  set_tests_properties(oil_sand_cyclic_quick_checks PROPERTIES FIXTURES_REQUIRED quick_study
                       ENVIRONMENT VISCODEM_QUICK_OUT=${_quick_out})

  set(_psd_out ${PROJECT_BINARY_DIR}/oil_sand_cyclic_psd)
  add_test(NAME oil_sand_cyclic_psd
           COMMAND $<TARGET_FILE:oil_sand_cyclic>
                   --config ${PROJECT_SOURCE_DIR}/tests/psd_cyclic.toml --out ${_psd_out})
  set_tests_properties(oil_sand_cyclic_psd PROPERTIES FIXTURES_SETUP psd_study TIMEOUT 900)
  add_test(NAME oil_sand_cyclic_psd_checks
           COMMAND $<TARGET_FILE:test_oil_sand_cyclic> --no-intro --no-skip
                   "--test-case=sieve-curve sample through the cyclic stage*")
  set_tests_properties(oil_sand_cyclic_psd_checks PROPERTIES FIXTURES_REQUIRED psd_study
                       ENVIRONMENT VISCODEM_PSD_OUT=${_psd_out})
endif()
