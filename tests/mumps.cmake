# flexcms' direct MUMPS interface (default) against PETSc's MATSOLVERMUMPS on 1, 2 and 3 ranks
# (SPD, shifted, RBE3 saddle point), the METIS PERM_IN ordering, the vertex ordering (default on
# 2+ ranks) against PORD, the retried MUMPS workspace, SLEPc through the shell, and
# the options the interface refuses.
cms_py_test(NAME mumps_direct_vs_petsc SCRIPT test_mumps.py)
set_tests_properties(mumps_direct_vs_petsc PROPERTIES PROCESSORS 2 LABELS e2e)
