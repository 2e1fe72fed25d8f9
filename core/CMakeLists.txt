# core/: host side. Owns memory, parses, validates, launches kernels.
add_library(ejecta_core
  io/units.cpp
  io/deck.cpp
  io/histories.cpp
  io/h5.cpp
  io/field_output.cpp
  io/field_index.cpp
  io/run_report.cpp
  scene/material_params.cpp
  scene/three_spring_soil.cpp
  scene/mesh_generators.cpp
  scene/buried_charge_mesh.cpp
  scene/mesh_quality.cpp
  scene/scene_builder.cpp
  scene/gauge_reader.cpp
  scene/part_reader.cpp
  scene/phase_reader.cpp
  scene/contact_reader.cpp
  scene/mesh_reader.cpp
  scene/symmetry.cpp
  fields/initial_state.cpp
  diagnostics/energies.cpp
  diagnostics/memory_report.cpp
  fem/hex_system.cpp
  fem/conversion.cpp
  fem/node_integrator.cpp
  sph/neighbor_search.cpp
  sph/sph_system.cpp
  sph/sph_bonded.cpp
  contact/surfaces.cpp
  contact/tied_contact.cpp
  contact/rigid_target.cpp
  contact/cor_probe.cpp
  contact/contact_ranks.cpp
  contact/contact_system.cpp
  contact/contact_search.cpp
  contact/slave_changes.cpp
  driver/solver.cpp
  driver/run.cpp
  driver/cost_estimate.cpp
  driver/health.cpp
  parallel/comm.cpp
  parallel/decomposition.cpp
  parallel/halo.cpp
  parallel/particle_halo.cpp
  parallel/bonded_halo.cpp
  parallel/distributed_solver.cpp
  parallel/distributed_histories.cpp
  parallel/distributed_run.cpp
  parallel/rank_archive.cpp
  app/cli.cpp
  app/paraview_views.cpp
  app/plot_scripts.cpp)
target_include_directories(ejecta_core PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
add_dependencies(ejecta_core ejecta_commit)
target_link_libraries(ejecta_core
  PUBLIC ejecta_kernels tomlplusplus::tomlplusplus Eigen3::Eigen
  PRIVATE ejecta_warnings CLI11::CLI11 nlohmann_json::nlohmann_json HDF5::HDF5)

# MPI (EJECTA_ENABLE_MPI): only parallel/comm.cpp includes mpi.h; without it the same code
# runs one rank.
if(EJECTA_ENABLE_MPI)
  target_link_libraries(ejecta_core PUBLIC MPI::MPI_CXX)
  set_source_files_properties(parallel/comm.cpp PROPERTIES COMPILE_DEFINITIONS EJECTA_HAVE_MPI=1)
endif()

add_executable(ejecta app/main.cpp)
target_link_libraries(ejecta PRIVATE ejecta_core ejecta_warnings)
set_target_properties(ejecta PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
