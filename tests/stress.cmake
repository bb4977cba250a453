# Numerical stress tests (units, material contrast, thin plates, repeated eigenvalues, many
# boundary DOF, near-mechanism): tests/test_stress.py.
cms_py_test(NAME stress_np1 SCRIPT test_stress.py ARGS --np 1)
cms_py_test(NAME stress_np2 SCRIPT test_stress.py ARGS --np 2)
