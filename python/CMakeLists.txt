# NO_EXTRAS: no link-time optimisation (its late warnings drown the build log).
pybind11_add_module(_triax MODULE NO_EXTRAS triax_module.cpp bind_results.cpp bind_reading.cpp bind_calibration.cpp
                    bind_noise.cpp bind_commands.cpp error_words.cpp)
triax_unity_build(_triax)
target_link_libraries(_triax PRIVATE triax_commands triax::triax fmt::fmt triax_warnings)
# The package in the build tree: build/python/triax/{__init__.py, __init__.pyi, py.typed, _triax*.so}.
set(TRIAX_PY_DIR ${PROJECT_BINARY_DIR}/python/triax)
set_target_properties(_triax PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${TRIAX_PY_DIR})
set(TRIAX_PY_FILES __init__.py __init__.pyi py.typed fleet/__init__.py fleet/__main__.py fleet/inputs.py
    fleet/outliers.py fleet/records.py fleet/report.py fleet/fleet.js fleet/run.py fleet/table.py fleet/unit_task.py)
foreach(f ${TRIAX_PY_FILES})
  configure_file(triax/${f} ${TRIAX_PY_DIR}/${f} COPYONLY)
endforeach()

# Installed where Debian's /usr/bin/python3 looks: PREFIX/lib/python3.X/dist-packages, which
# is on its path for PREFIX /usr/local (the default) and /usr; elsewhere the site-packages.
if(NOT TRIAX_PYTHON_INSTALL_DIR)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c
    "import sys, sysconfig; v = '%d.%d' % sys.version_info[:2]; debian = any(p.endswith('dist-packages') for p in sys.path); print('lib/python%s/dist-packages' % v if debian else sysconfig.get_path('platlib', 'posix_prefix', vars={'platbase': '', 'base': ''}).lstrip('/'))"
    OUTPUT_VARIABLE TRIAX_PYTHON_INSTALL_DIR OUTPUT_STRIP_TRAILING_WHITESPACE)
endif()
install(TARGETS _triax LIBRARY DESTINATION ${TRIAX_PYTHON_INSTALL_DIR}/triax)
foreach(f ${TRIAX_PY_FILES})
  get_filename_component(sub ${f} DIRECTORY)
  install(FILES triax/${f} DESTINATION ${TRIAX_PYTHON_INSTALL_DIR}/triax/${sub})
endforeach()

if(TRIAX_BUILD_TESTS)
  add_test(NAME python_tests COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_tests PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;TRIAX_BINARY=$<TARGET_FILE:triax_cli>")
  # pyproject.toml: pip installs a working package into a fresh virtual environment.
  add_test(NAME python_pip_install
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/tests/pip_install_test.sh ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}
            ${PROJECT_BINARY_DIR} ${PROJECT_BINARY_DIR}/pip-install-test)
  set_tests_properties(python_pip_install PROPERTIES TIMEOUT 300)
  # The fleet page (python3 -m triax.fleet report) in the browser test's Chromium.
  triax_browser_test(browser_fleet_report fleet.test.mjs ${Python3_EXECUTABLE} $<TARGET_FILE:triax_cli>
                     ${PROJECT_BINARY_DIR}/test-artifacts)
endif()
