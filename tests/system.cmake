# The reduced body inside an assembly (scripts/cms_system.py, tests/test_system.py): the
# full-model system solve against closed-form answers and flexcms' own point masses; the soft- and
# stiff-spring limits (free-free and fixed-interface frequencies); the system from /modes/*
# against the same from the raw /reduced/* blocks and /reduced/transformation; scripts/check_system.py
# end to end (Ritz bounds of its table, bad input).
cms_py_test(NAME system_reference SCRIPT test_system.py ARGS --np 1 --case reference)
cms_py_test(NAME system_limits SCRIPT test_system.py ARGS --np 1 --case limits)
cms_py_test(NAME system_raw SCRIPT test_system.py ARGS --np 1 --case raw)
cms_py_test(NAME system_script SCRIPT test_system.py ARGS --np 1 --case script)
# The same on 2 ranks (the -write_matrices rows and the /dofs order of a partitioned model).
cms_py_test(NAME system_reference_np2 SCRIPT test_system.py ARGS --np 2 --case reference)
set_tests_properties(system_reference_np2 PROPERTIES PROCESSORS 2)
