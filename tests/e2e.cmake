# End-to-end checks: the flexcms executable against analytic solutions, published benchmark
# values and invariants of the reduction (tests/test_*.py, helpers in tests/flexcms_run.py).
# Each script runs flexcms under mpiexec with --np ranks; test_parallel runs 1, 2 and 3 itself.
foreach(case cantilever cube_exact fv52 cb_properties static_exactness)
  foreach(np 1 2)
    cms_py_test(NAME test_${case}_np${np} SCRIPT test_${case}.py ARGS --np ${np})
    set_tests_properties(test_${case}_np${np} PROPERTIES PROCESSORS ${np} LABELS e2e)
  endforeach()
endforeach()
cms_py_test(NAME test_parallel SCRIPT test_parallel.py)
set_tests_properties(test_parallel PROPERTIES PROCESSORS 3 LABELS e2e)
