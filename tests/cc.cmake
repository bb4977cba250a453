# Craig-Chang: exactness, bounds, statics, rigid counts, mechanism, CB vs CC.
cms_py_test(NAME cc_np1 SCRIPT test_cc.py ARGS --np 1)
cms_py_test(NAME cc_np2 SCRIPT test_cc.py ARGS --np 2)
