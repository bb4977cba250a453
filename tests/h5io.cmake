# Parallel HDF5 writing layer (src/output/h5io.c).
cms_c_test(NAME test_h5io SOURCES test_h5io.c NP 1 2 3)

# The file written on 3 ranks (one of them owning no columns), read with h5py.
cms_py_test(NAME check_h5io SCRIPT check_h5io.py ARGS h5io_np3/results.h5)
set_tests_properties(test_h5io_np3 PROPERTIES FIXTURES_SETUP h5io_np3_file)
set_tests_properties(check_h5io PROPERTIES FIXTURES_REQUIRED h5io_np3_file SKIP_RETURN_CODE 77)
