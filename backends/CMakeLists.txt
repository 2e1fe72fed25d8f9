# Backends: loops, reductions, atomics and memory. The only place with #if on the backend.
add_library(ejecta_backends INTERFACE)
target_include_directories(ejecta_backends INTERFACE ${PROJECT_SOURCE_DIR})
if(EJECTA_ENABLE_OPENMP)
  target_link_libraries(ejecta_backends INTERFACE OpenMP::OpenMP_CXX)
  target_compile_definitions(ejecta_backends INTERFACE EJECTA_HAVE_OPENMP=1)
endif()
