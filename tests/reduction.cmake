# Craig-Bampton on a spring chain with closed-form reduced matrices (serial and parallel).
cms_c_test(NAME test_cb_chain SOURCES test_cb_chain.c NP 1 2 ARGS -cms_progress 0)
