# Numerical robustness against the scale and the conditioning of the model (the unit of length
# from 1e-12 to 1e12, stiffness contrast, thin plates, a needle, -cms_fmax out of range):
# tests/test_numerics.py.
cms_py_test(NAME numerics_np1 SCRIPT test_numerics.py ARGS --np 1)
cms_py_test(NAME numerics_np2 SCRIPT test_numerics.py ARGS --np 2)
