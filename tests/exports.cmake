# PETSc binary dump of the reduced model against the HDF5 result.
cms_py_test(NAME exports_np1 SCRIPT test_exports.py ARGS --np 1)
cms_py_test(NAME exports_np2 SCRIPT test_exports.py ARGS --np 2)
