# kernels/: device-callable physics (header-only). Never allocates, throws, or does I/O.
add_library(ejecta_kernels INTERFACE)
target_link_libraries(ejecta_kernels INTERFACE ejecta_backends)

# Portability guard: every header compiled by nvcc as device code (compile only, no GPU needed),
# plus one translation unit that instantiates each kernel functor in a __global__ function.
# nvcc reports host-only calls (std::vector, std::string, ...), exceptions and virtual dispatch in
# EJ_HD code; warnings are errors.
find_program(EJECTA_NVCC nvcc HINTS /usr/local/cuda/bin ENV CUDA_PATH PATH_SUFFIXES bin)
if(EJECTA_ENABLE_CUDA_GUARD AND EJECTA_NVCC)
  file(GLOB_RECURSE kernel_headers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.hpp)
  set(guard_dir ${CMAKE_BINARY_DIR}/cuda_guard)
  set(guard_objects)
  set(nvcc_flags -std=c++20 -x cu -arch=sm_80 -Werror all-warnings -I${PROJECT_SOURCE_DIR})
  foreach(hdr IN LISTS kernel_headers ITEMS ${CMAKE_CURRENT_SOURCE_DIR}/guard/instantiate_kernels.cu)
    file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR} ${hdr})
    string(MAKE_C_IDENTIFIER ${rel} stem)
    if(hdr MATCHES "\\.cu$")
      set(src ${hdr})
    else()
      set(src ${guard_dir}/${stem}.cu)
      file(CONFIGURE OUTPUT ${src} CONTENT "// generated: device-compile check\n#include \"${rel}\"\n")
    endif()
    set(obj ${guard_dir}/${stem}.o)
    add_custom_command(OUTPUT ${obj}
      COMMAND ${EJECTA_NVCC} ${nvcc_flags} -MD -MF ${obj}.d -c ${src} -o ${obj}
      DEPENDS ${src} DEPFILE ${obj}.d
      COMMENT "nvcc device-code guard: ${rel}" VERBATIM)
    list(APPEND guard_objects ${obj})
  endforeach()
  add_custom_target(ejecta_cuda_guard ALL DEPENDS ${guard_objects})
  set(EJECTA_CUDA_GUARD_ACTIVE ON)
  set(EJECTA_CUDA_GUARD_ACTIVE ON PARENT_SCOPE)
  message(STATUS "CUDA portability guard: ${EJECTA_NVCC}")
else()
  message(STATUS "CUDA portability guard: off (nvcc not found or EJECTA_ENABLE_CUDA_GUARD=OFF)")
endif()
add_feature_info(CudaGuard EJECTA_CUDA_GUARD_ACTIVE "kernels/ compiled as CUDA device code by nvcc")
