# -cms_fmax with the Sturm-sequence count, serial and parallel.
cms_py_test(NAME fmax_np1 SCRIPT test_fmax.py ARGS --np 1)
cms_py_test(NAME fmax_np2 SCRIPT test_fmax.py ARGS --np 2)
