# Packaging tests (docs/packaging.md). The configuration library's unit tests (test_config.cpp)
# need it linked into the test binary.
if(TARGET ehs_config)
  target_link_libraries(ehs_tests PRIVATE ehs_config)
endif()
