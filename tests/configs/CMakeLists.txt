# Every shipped experiment spec (configs/*.yaml) validates against the plugins it names: a
# renamed parameter or plugin cannot silently break the main job or its variants. The specs use
# the torch plugins, so a build without torch (e.g. the asan preset) cannot check them.
if(NOT TARGET il_nn)
  message(STATUS "shipped_configs_validate: not registered (the shipped specs need the torch plugins)")
  return()
endif()
add_test(NAME shipped_configs_validate
  COMMAND sh -c "status=0; for f in '${PROJECT_SOURCE_DIR}'/configs/*.yaml; do '$<TARGET_FILE:runner>' validate \"$f\" || status=1; done; exit $status")
set_tests_properties(shipped_configs_validate PROPERTIES TIMEOUT 120)

# The composed studies are dagger.yaml with exactly their documented differences (docs/specs.md).
add_test(NAME shipped_configs_composed_as_documented
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/composed_as_overrides.sh $<TARGET_FILE:runner> ${PROJECT_SOURCE_DIR}/configs)
set_tests_properties(shipped_configs_composed_as_documented PROPERTIES TIMEOUT 120)

# The label-budget study's composed spec, with run.sh's overrides for a subset of its budgets.
add_test(NAME label_budget_spec_validates
  COMMAND sh -c "VALIDATE=1 RUNNER='$<TARGET_FILE:runner>' sh '${PROJECT_SOURCE_DIR}/experiments/label_budget/run.sh' 2,10 0,1 5 >/dev/null")
set_tests_properties(label_budget_spec_validates PROPERTIES TIMEOUT 120)
