# Test tiers: everything without the "slow" label is the fast tier run by CI (.ci/run).
include(GoogleTest)

add_library(ejecta_test_support STATIC support/test_support.cpp)
target_compile_definitions(ejecta_test_support PRIVATE EJECTA_SOURCE_DIR_DEFAULT="${PROJECT_SOURCE_DIR}")
target_link_libraries(ejecta_test_support PUBLIC ejecta_core GTest::gtest GTest::gtest_main
                      PRIVATE ejecta_warnings)

# ejecta_add_test(NAME SOURCES ... [BACKENDS] [THREADS n] [LABELS ...] [TIMEOUT s])
# BACKENDS: the test binary runs three times, on Serial and on OpenMP with 1 and 2 threads
# (EJECTA_TEST_BACKEND / OMP_NUM_THREADS), written once. Without BACKENDS the test runs on one
# OpenMP thread unless THREADS says more (test_determinism picks its own counts: THREADS 2).
# Each test reserves as many of ctest's job slots (PROCESSORS) as it runs threads: `ctest -j2`
# with two 2-thread OpenMP tests side by side on 2 cores made every barrier wait for a
# descheduled thread, and the land mine tests ran 7x (here) to 30x (CI) slower than alone.
function(ejecta_add_test name)
  cmake_parse_arguments(T "BACKENDS" "TIMEOUT;THREADS" "SOURCES;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ejecta_test_support ejecta_warnings)
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 600)
  endif()
  if(NOT T_THREADS)
    set(T_THREADS 1)
  endif()
  if(T_BACKENDS)
    set(variants "serial:1" "openmp:1" "openmp:2")
  else()
    set(variants "default:${T_THREADS}")
  endif()
  foreach(v IN LISTS variants)
    string(REPLACE ":" ";" parts ${v})
    list(GET parts 0 backend)
    list(GET parts 1 nthreads)
    set(test_name ${name})
    set(env "OMP_NUM_THREADS=${nthreads}")
    if(T_BACKENDS)
      set(test_name ${name}.${backend}x${nthreads})
      list(APPEND env "EJECTA_TEST_BACKEND=${backend}")
    endif()
    add_test(NAME ${test_name} COMMAND ${name} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(${test_name} PROPERTIES TIMEOUT ${T_TIMEOUT} LABELS "${T_LABELS}"
                         PROCESSORS ${nthreads}
                         ENVIRONMENT "${env};EJECTA_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  endforeach()
endfunction()

ejecta_add_test(test_backends SOURCES unit/test_backends.cpp BACKENDS LABELS unit)
ejecta_add_test(test_contact_gather SOURCES unit/test_contact_gather.cpp BACKENDS LABELS unit)
ejecta_add_test(test_contact_geometry SOURCES unit/test_contact_geometry.cpp LABELS unit)
ejecta_add_test(test_field_output SOURCES unit/test_field_output.cpp LABELS unit)
ejecta_add_test(test_buried_charge_mesh SOURCES unit/test_buried_charge_mesh.cpp LABELS unit)
ejecta_add_test(test_paraview SOURCES validation/test_paraview.cpp LABELS slow)
target_compile_definitions(test_field_output PRIVATE EJECTA_BINARY="$<TARGET_FILE:ejecta>")
add_dependencies(test_field_output ejecta)
ejecta_add_test(test_units SOURCES unit/test_units.cpp LABELS unit)
ejecta_add_test(test_decomposition SOURCES unit/test_decomposition.cpp LABELS unit)

# The distributed layer under mpirun (root needs the OMPI_ALLOW_RUN_AS_ROOT* variables, and
# more ranks than cores --oversubscribe): 2 ranks in the fast tier; 3 and 4 ranks x 1 and x 2
# threads, and 2 ranks x 2 threads, in the slow tier. Each rank reserves its threads' ctest slots.
if(EJECTA_ENABLE_MPI)
  add_executable(test_mpi parallel/test_mpi.cpp)
  target_link_libraries(test_mpi PRIVATE ejecta_test_support ejecta_warnings)
  foreach(v "2:1:unit" "3:1:slow" "4:1:slow" "2:2:slow" "3:2:slow" "4:2:slow")
    string(REPLACE ":" ";" parts ${v})
    list(GET parts 0 ranks)
    list(GET parts 1 nthreads)
    list(GET parts 2 label)
    set(name test_mpi.${ranks}ranksx${nthreads})
    add_test(NAME ${name}
             COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe ${MPIEXEC_NUMPROC_FLAG} ${ranks}
                     $<TARGET_FILE:test_mpi>
             WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    math(EXPR slots "${ranks} * ${nthreads}")
    if(slots GREATER 2)
      set(slots 2)
    endif()
    # Passive OpenMP waits: more threads than cores spin otherwise (4 ranks x 2 threads on 2
    # cores took over 600 s spinning, 35 s passive; the results do not depend on it).
    set_tests_properties(${name} PROPERTIES TIMEOUT 600 LABELS "${label}" PROCESSORS ${slots}
                         ENVIRONMENT "OMP_NUM_THREADS=${nthreads};OMP_WAIT_POLICY=passive;EJECTA_SOURCE_DIR=${PROJECT_SOURCE_DIR};OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
  endforeach()
  ejecta_add_test(test_mpi_cli SOURCES parallel/test_mpi_cli.cpp THREADS 2 LABELS verification)
  target_compile_definitions(test_mpi_cli PRIVATE EJECTA_BINARY="$<TARGET_FILE:ejecta>"
                             EJECTA_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  target_link_libraries(test_mpi_cli PRIVATE nlohmann_json::nlohmann_json)
  add_dependencies(test_mpi_cli ejecta)
  set_property(TEST test_mpi_cli APPEND PROPERTY ENVIRONMENT
               "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
endif()
ejecta_add_test(test_hex8 SOURCES unit/test_hex8.cpp LABELS unit)
ejecta_add_test(test_materials SOURCES unit/test_materials.cpp LABELS unit)
ejecta_add_test(test_eos SOURCES unit/test_eos.cpp LABELS unit)
ejecta_add_test(test_neighbors SOURCES unit/test_neighbors.cpp BACKENDS LABELS unit)
ejecta_add_test(test_sph_kernel SOURCES unit/test_sph_kernel.cpp LABELS unit)
ejecta_add_test(test_soil_builder SOURCES unit/test_soil_builder.cpp LABELS unit)
ejecta_add_test(test_deck_errors SOURCES unit/test_deck_errors.cpp LABELS unit)
ejecta_add_test(test_patch SOURCES verification/test_patch.cpp BACKENDS LABELS verification)
ejecta_add_test(test_objectivity SOURCES verification/test_objectivity.cpp BACKENDS
                LABELS verification)
ejecta_add_test(test_elastic_wave SOURCES verification/test_elastic_wave.cpp BACKENDS
                LABELS verification)
ejecta_add_test(test_energy SOURCES verification/test_energy.cpp BACKENDS LABELS verification)
ejecta_add_test(test_noh SOURCES verification/test_noh.cpp THREADS 2 LABELS verification)
# The same source plus the spherical SPH octant at three resolutions (slow tier; the binary
# repeats the fast cases, about 35 s).
ejecta_add_test(test_noh_slow SOURCES verification/test_noh.cpp THREADS 2 LABELS "verification;slow")
target_compile_definitions(test_noh_slow PRIVATE EJECTA_NOH_SLOW)
ejecta_add_test(test_sedov SOURCES verification/test_sedov.cpp LABELS verification)
# The same source, its finer-mesh case only (slow tier).
ejecta_add_test(test_sedov_slow SOURCES verification/test_sedov.cpp LABELS "verification;slow")
target_compile_definitions(test_sedov_slow PRIVATE EJECTA_SEDOV_SLOW)
ejecta_add_test(test_sod SOURCES verification/test_sod.cpp THREADS 2 LABELS verification)
# The same source at dx = 1/100 and 1/200 (slow tier).
ejecta_add_test(test_sod_slow SOURCES verification/test_sod.cpp THREADS 2 LABELS "verification;slow")
target_compile_definitions(test_sod_slow PRIVATE EJECTA_SOD_SLOW)
ejecta_add_test(test_sph_solid SOURCES verification/test_sph_solid.cpp BACKENDS LABELS verification)
ejecta_add_test(test_sph_anisotropic SOURCES verification/test_sph_anisotropic.cpp BACKENDS
                LABELS verification)
ejecta_add_test(test_contact SOURCES verification/test_contact.cpp BACKENDS LABELS verification)
ejecta_add_test(test_restart SOURCES verification/test_restart.cpp BACKENDS LABELS verification)
ejecta_add_test(test_determinism SOURCES verification/test_determinism.cpp THREADS 2
                LABELS verification)
ejecta_add_test(test_shock_columns SOURCES validation/test_shock_columns.cpp LABELS validation)
ejecta_add_test(test_detonation SOURCES validation/test_detonation.cpp LABELS validation)
ejecta_add_test(test_conversion_energy SOURCES validation/test_conversion_energy.cpp LABELS validation)
ejecta_add_test(test_landmine_findings SOURCES validation/test_landmine_findings.cpp LABELS validation)
# The same source with finding (3) at NQ = 1 and 2 (slow tier).
ejecta_add_test(test_landmine_findings_slow SOURCES validation/test_landmine_findings.cpp
                THREADS 2 LABELS "validation;slow" TIMEOUT 1800)
target_compile_definitions(test_landmine_findings_slow PRIVATE EJECTA_FINDINGS_SLOW)
ejecta_add_test(test_landmine_cor SOURCES validation/test_landmine_cor.cpp LABELS validation)
ejecta_add_test(test_landmine_phases SOURCES validation/test_landmine_phases.cpp LABELS validation)
ejecta_add_test(test_landmine_containment SOURCES validation/test_landmine_containment.cpp LABELS validation)
ejecta_add_test(test_landmine_momentum SOURCES validation/test_landmine_momentum.cpp
                LABELS validation)
ejecta_add_test(test_landmine_full_scale SOURCES validation/test_landmine_full_scale.cpp THREADS 2
                LABELS validation)
ejecta_add_test(test_landmine_full_scale_slow SOURCES validation/test_landmine_full_scale.cpp
                THREADS 2 LABELS "validation;slow")
target_compile_definitions(test_landmine_full_scale_slow PRIVATE EJECTA_FULL_SCALE_SLOW)
ejecta_add_test(test_landmine_fine SOURCES validation/test_landmine_fine.cpp THREADS 2 LABELS "validation;slow")
ejecta_add_test(test_geostatic SOURCES verification/test_geostatic.cpp LABELS verification)
ejecta_add_test(test_rubber_rings SOURCES validation/test_rubber_rings.cpp LABELS "validation;slow"
                TIMEOUT 3600)
ejecta_add_test(test_taylor_bar SOURCES validation/test_taylor_bar.cpp LABELS validation)
ejecta_add_test(test_taylor_bar_fine SOURCES validation/test_taylor_bar_fine.cpp
                LABELS "validation;slow" TIMEOUT 3600)
ejecta_add_test(test_kernel_lint SOURCES unit/test_kernel_lint.cpp LABELS unit)
ejecta_add_test(test_inversion SOURCES stability/test_inversion.cpp LABELS stability)
target_link_libraries(test_inversion PRIVATE nlohmann_json::nlohmann_json)
ejecta_add_test(test_health SOURCES stability/test_health.cpp LABELS stability)
ejecta_add_test(test_stability_scenes SOURCES stability/test_stability_scenes.cpp THREADS 2
                LABELS "stability;slow" TIMEOUT 1800)
target_link_libraries(test_health PRIVATE nlohmann_json::nlohmann_json)
ejecta_add_test(test_cli SOURCES unit/test_cli.cpp LABELS unit)
target_link_libraries(test_cli PRIVATE nlohmann_json::nlohmann_json)
ejecta_add_test(test_state_hashes SOURCES verification/test_state_hashes.cpp LABELS verification)
if(CMAKE_BUILD_TYPE STREQUAL "Release" AND NOT EJECTA_NATIVE AND NOT CMAKE_CXX_FLAGS MATCHES "sanitize")
  target_compile_definitions(test_state_hashes PRIVATE EJECTA_PORTABLE_RELEASE)
endif()
ejecta_add_test(test_births SOURCES verification/test_births.cpp BACKENDS LABELS verification)
ejecta_add_test(test_conversion SOURCES verification/test_conversion.cpp BACKENDS LABELS verification)
ejecta_add_test(test_bonded SOURCES verification/test_bonded.cpp BACKENDS LABELS verification)
ejecta_add_test(test_phases SOURCES verification/test_phases.cpp BACKENDS LABELS verification)
ejecta_add_test(test_symmetry SOURCES verification/test_symmetry.cpp BACKENDS LABELS verification)
ejecta_add_test(test_output_schedule SOURCES unit/test_output_schedule.cpp LABELS unit)

# Fuzzing (tests/fuzz/README.md). The corpus replay runs the fuzz target over the landed decks
# and the regression corpus with the normal compiler (fast tier); the coverage-guided fuzzer
# itself needs clang's libFuzzer (preset "fuzz", EJECTA_FUZZ=ON) and runs 60 s in the slow tier.
add_executable(test_fuzz_replay fuzz/replay_main.cpp fuzz/fuzz_deck.cpp)
target_link_libraries(test_fuzz_replay PRIVATE ejecta_core ejecta_warnings)
add_test(NAME test_fuzz_replay
         COMMAND test_fuzz_replay ${PROJECT_SOURCE_DIR}/inputs ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus)
set_tests_properties(test_fuzz_replay PROPERTIES TIMEOUT 600 LABELS unit)
if(EJECTA_FUZZ)
  add_executable(fuzz_deck fuzz/fuzz_deck.cpp)
  target_link_libraries(fuzz_deck PRIVATE ejecta_core)
  target_link_options(fuzz_deck PRIVATE -fsanitize=fuzzer)
  set(fuzz_work ${CMAKE_CURRENT_BINARY_DIR}/fuzz_corpus)
  file(MAKE_DIRECTORY ${fuzz_work})
  add_test(NAME fuzz_deck_60s
           COMMAND fuzz_deck -max_total_time=60 -timeout=20 -rss_limit_mb=4096
                   -dict=${PROJECT_SOURCE_DIR}/tests/fuzz/deck.dict ${fuzz_work}
                   ${PROJECT_SOURCE_DIR}/inputs/verification ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus)
  set_tests_properties(fuzz_deck_60s PROPERTIES TIMEOUT 300 LABELS "slow;fuzz")
endif()

# The element pass's instruction-set copies give the same bits (D-83; needs qemu-user, slow tier).
add_test(NAME isa_clones_same_bits
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/verification/isa_clones.sh $<TARGET_FILE:ejecta>
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(isa_clones_same_bits PROPERTIES LABELS "verification;slow" SKIP_RETURN_CODE 77
                     TIMEOUT 300)
