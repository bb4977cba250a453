# Tests: C unit tests linking the library, and end-to-end checks (Python) that run the flexcms
# executable and compare its HDF5 output against analytic or published values.
# The checks need Debian's python3-numpy/h5py: prefer the system interpreter over any pyenv one.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(CMS_MPIEXEC ${MPIEXEC_EXECUTABLE} --oversubscribe)
set(CMS_TEST_ENV "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1;OPENBLAS_NUM_THREADS=1;FLEXCMS=$<TARGET_FILE:flexcms>;FLEXCMS_MESHES=${PROJECT_SOURCE_DIR}/meshes;FLEXCMS_OPTIONS=${PROJECT_SOURCE_DIR}/options")

# cms_c_test(NAME name SOURCES ... [NP 1 2 ...] [ARGS ...])
function(cms_c_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;NP;ARGS" ${ARGN})
  if(NOT T_NP)
    set(T_NP 1)
  endif()
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE flexcms_core)
  target_compile_options(${T_NAME} PRIVATE -Wall -Wextra)
  foreach(np ${T_NP})
    add_test(NAME ${T_NAME}_np${np} COMMAND ${CMS_MPIEXEC} -n ${np} $<TARGET_FILE:${T_NAME}> ${T_ARGS}
             WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(${T_NAME}_np${np} PROPERTIES ENVIRONMENT "${CMS_TEST_ENV}" PROCESSORS ${np} TIMEOUT 600)
  endforeach()
endfunction()

# cms_py_test(NAME name SCRIPT file [ARGS ...]): an end-to-end check driving the executable.
function(cms_py_test)
  cmake_parse_arguments(T "" "NAME;SCRIPT" "ARGS" ${ARGN})
  add_test(NAME ${T_NAME} COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/${T_SCRIPT} ${T_ARGS}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(${T_NAME} PROPERTIES ENVIRONMENT "${CMS_TEST_ENV};PYTHONPATH=${CMAKE_CURRENT_SOURCE_DIR}" TIMEOUT 900)
endfunction()

file(GLOB CMS_TEST_CMAKE CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(f ${CMS_TEST_CMAKE})
  include(${f})
endforeach()
