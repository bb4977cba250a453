# Craig-Bampton on a spring chain with closed-form reduced matrices (serial and parallel).
cms_c_test(NAME test_cb_chain SOURCES test_cb_chain.c NP 1 2 ARGS -cms_progress 0)
# Craig-Bampton: the eigensolver's start block solved with the constraint modes (default) against
# solved by the eigensolver (-fixed_block_start_shared false): same results, one solve call fewer.
cms_py_test(NAME test_shared_start SCRIPT test_shared_start.py)
set_tests_properties(test_shared_start PROPERTIES PROCESSORS 2 LABELS e2e)
