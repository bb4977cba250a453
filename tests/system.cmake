# The reduced body inside an assembly (scripts/cms_system.py, tests/test_system.py): the
# full-model system solve against closed-form answers and flexcms' own point masses; the soft- and
# stiff-spring limits (free-free and fixed-interface frequencies); the system from /modes/*
# against the same from the raw /reduced/* blocks and /reduced/transformation.
cms_py_test(NAME system_reference SCRIPT test_system.py ARGS --np 1 --case reference)
cms_py_test(NAME system_limits SCRIPT test_system.py ARGS --np 1 --case limits)
cms_py_test(NAME system_raw SCRIPT test_system.py ARGS --np 1 --case raw)
