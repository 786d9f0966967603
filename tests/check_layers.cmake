# The headers include only downwards in the layer order (docs/architecture.md, "Layers"):
# tests/check_layers.py reads every #include "viscodem/..." line; its self-test plants each kind
# of violation in a scratch tree and must see every one refused.
if(EXISTS /usr/bin/python3)
  add_test(NAME layers
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py
                   ${PROJECT_SOURCE_DIR}/include)
  add_test(NAME layers_self_test
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py --self-test)
  set_tests_properties(layers layers_self_test PROPERTIES TIMEOUT 60)
endif()
