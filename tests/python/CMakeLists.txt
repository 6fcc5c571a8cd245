# The Python package's tests (pytest, Debian python3-pytest), one CTest test per file, label `python`.
# They run the build tree's package with the interpreter it was built for. Under CTest every fixture's
# variable is set and every dependency is installed (tools/install-deps.sh), so a skipped pytest test means
# something did not run: FAIL_REGULAR_EXPRESSION makes it a failure (pytest exits 0 on skips), -rs prints why.
file(GLOB _py_tests RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(f IN LISTS _py_tests)
  get_filename_component(_name ${f} NAME_WE)
  add_test(NAME python.${_name}
           COMMAND ${FORMSIM_PYTHON} -m pytest -q -rs -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/${f}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python.${_name} PROPERTIES LABELS python TIMEOUT 900 FAIL_REGULAR_EXPRESSION "[1-9][0-9]* skipped"
    ENVIRONMENT "PYTHONPATH=${FORMSIM_PYTHON_PACKAGE_DIR};FORMSIM_CLI=$<TARGET_FILE:formsim>;FORMSIM_TEST_PLUGIN=$<TARGET_FILE:test_plugin_follower>;MPLBACKEND=Agg;FORMSIM_BUILD_DIR=${PROJECT_BINARY_DIR};FORMSIM_CMAKE=${CMAKE_COMMAND}")
endforeach()
