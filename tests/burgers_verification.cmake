# The Burgers verification example refuses a misspelt or bad config key, naming key and value.
if(VISCODEM_BUILD_EXAMPLES)
  set(_bv_dir ${CMAKE_CURRENT_BINARY_DIR}/burgers_verification_configs)
  file(WRITE ${_bv_dir}/misspelt.toml "[normal]\nmaxwel_stiffness_N_per_m = 1e6\n")
  file(WRITE ${_bv_dir}/negative.toml "[shear]\nkelvin_viscosity_N_s_per_m = -3.0\n")
  file(WRITE ${_bv_dir}/scheme.toml "scheme = \"implicit\"\n")
  add_test(NAME burgers_config_misspelt
           COMMAND burgers_verification --config ${_bv_dir}/misspelt.toml --out ${_bv_dir}/out)
  set_tests_properties(burgers_config_misspelt PROPERTIES
                       PASS_REGULAR_EXPRESSION "unknown key 'normal.maxwel_stiffness_N_per_m'")
  add_test(NAME burgers_config_negative
           COMMAND burgers_verification --config ${_bv_dir}/negative.toml --out ${_bv_dir}/out)
  set_tests_properties(burgers_config_negative PROPERTIES
                       PASS_REGULAR_EXPRESSION "'shear.kelvin_viscosity_N_s_per_m' must be > 0, got -3")
  add_test(NAME burgers_config_scheme
           COMMAND burgers_verification --config ${_bv_dir}/scheme.toml --out ${_bv_dir}/out)
  set_tests_properties(burgers_config_scheme PROPERTIES
                       PASS_REGULAR_EXPRESSION "'scheme' must be central or exact, got 'implicit'")
endif()
