# Inertia invariants against analytic block and cylinder values, orthogonality, ranks.
cms_py_test(NAME invariants_np1 SCRIPT test_invariants.py ARGS --np 1)
cms_py_test(NAME invariants_np2 SCRIPT test_invariants.py ARGS --np 2)
