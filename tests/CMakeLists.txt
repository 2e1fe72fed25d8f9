# Test tiers: everything without the "slow" label is the fast tier run by CI (.ci/run).
include(GoogleTest)

add_library(ejecta_test_support STATIC support/test_support.cpp)
target_compile_definitions(ejecta_test_support PRIVATE EJECTA_SOURCE_DIR_DEFAULT="${PROJECT_SOURCE_DIR}")
target_link_libraries(ejecta_test_support PUBLIC ejecta_core GTest::gtest GTest::gtest_main
                      PRIVATE ejecta_warnings)

# ejecta_add_test(NAME SOURCES ... [BACKENDS] [LABELS ...] [TIMEOUT s])
# BACKENDS: the test binary runs three times, on Serial and on OpenMP with 1 and 2 threads
# (EJECTA_TEST_BACKEND / OMP_NUM_THREADS), written once.
function(ejecta_add_test name)
  cmake_parse_arguments(T "BACKENDS" "TIMEOUT" "SOURCES;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ejecta_test_support ejecta_warnings)
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 600)
  endif()
  if(T_BACKENDS)
    set(variants "serial:1" "openmp:1" "openmp:2")
  else()
    set(variants "default:0")
  endif()
  foreach(v IN LISTS variants)
    string(REPLACE ":" ";" parts ${v})
    list(GET parts 0 backend)
    list(GET parts 1 nthreads)
    set(test_name ${name})
    set(env "")
    if(T_BACKENDS)
      set(test_name ${name}.${backend}x${nthreads})
      set(env "EJECTA_TEST_BACKEND=${backend};OMP_NUM_THREADS=${nthreads}")
    endif()
    add_test(NAME ${test_name} COMMAND ${name} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(${test_name} PROPERTIES TIMEOUT ${T_TIMEOUT} LABELS "${T_LABELS}"
                         ENVIRONMENT "${env};EJECTA_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  endforeach()
endfunction()

ejecta_add_test(test_backends SOURCES unit/test_backends.cpp BACKENDS LABELS unit)
ejecta_add_test(test_units SOURCES unit/test_units.cpp LABELS unit)
ejecta_add_test(test_hex8 SOURCES unit/test_hex8.cpp LABELS unit)
ejecta_add_test(test_materials SOURCES unit/test_materials.cpp LABELS unit)
ejecta_add_test(test_deck_errors SOURCES unit/test_deck_errors.cpp LABELS unit)
ejecta_add_test(test_patch SOURCES verification/test_patch.cpp BACKENDS LABELS verification)
ejecta_add_test(test_objectivity SOURCES verification/test_objectivity.cpp BACKENDS
                LABELS verification)
ejecta_add_test(test_elastic_wave SOURCES verification/test_elastic_wave.cpp BACKENDS
                LABELS verification)
ejecta_add_test(test_energy SOURCES verification/test_energy.cpp BACKENDS LABELS verification)
ejecta_add_test(test_determinism SOURCES verification/test_determinism.cpp LABELS verification)
ejecta_add_test(test_taylor_bar SOURCES validation/test_taylor_bar.cpp LABELS validation)
ejecta_add_test(test_taylor_bar_fine SOURCES validation/test_taylor_bar_fine.cpp
                LABELS "validation;slow" TIMEOUT 3600)
ejecta_add_test(test_kernel_lint SOURCES unit/test_kernel_lint.cpp LABELS unit)
ejecta_add_test(test_inversion SOURCES stability/test_inversion.cpp LABELS stability)
target_link_libraries(test_inversion PRIVATE nlohmann_json::nlohmann_json)
ejecta_add_test(test_cli SOURCES unit/test_cli.cpp LABELS unit)
target_link_libraries(test_cli PRIVATE nlohmann_json::nlohmann_json)
