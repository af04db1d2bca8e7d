# Finds SUNDIALS (6.4 or newer 6.x) and returns in <out> the imported targets that
# cablestiff::sundials links: cvode, arkode, nvecserial, sunmatrixdense, sunlinsoldense.
# SUNDIALS 6 exports them as SUNDIALS::<name>_shared / _static, later versions as
# SUNDIALS::<name>; the shared form is preferred.
macro(cablestiff_find_sundials out)
  if(NOT SUNDIALS_FOUND)
    find_package(SUNDIALS 6.4 REQUIRED CONFIG)
  endif()
  set(${out})
  foreach(_c cvode arkode nvecserial sunmatrixdense sunlinsoldense)
    if(TARGET SUNDIALS::${_c})
      list(APPEND ${out} SUNDIALS::${_c})
    elseif(TARGET SUNDIALS::${_c}_shared)
      list(APPEND ${out} SUNDIALS::${_c}_shared)
    elseif(TARGET SUNDIALS::${_c}_static)
      list(APPEND ${out} SUNDIALS::${_c}_static)
    else()
      message(FATAL_ERROR "cablestiff: SUNDIALS was found but provides no target for ${_c}")
    endif()
  endforeach()
endmacro()
