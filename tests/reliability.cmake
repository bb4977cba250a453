# Reliability: malformed meshes end to end (fuzzing, fixed seed), interrupted runs (SIGTERM,
# SIGINT, SIGKILL) keep the previous result intact, no leaks (PETSc -malloc_dump) and no invalid
# memory accesses (valgrind, if installed). Each uses up to 2 cores (serial runs in parallel, or
# mpiexec -n 2); about 1.5, 1 and 0.5 minutes on 2 shared cores.
cms_py_test(NAME reliability_fuzz SCRIPT test_fuzz.py ARGS --cases 300 --mpi-cases 20 --seed 20240611)
cms_py_test(NAME reliability_interrupt SCRIPT test_interrupt.py)
# Every catchable signal, a closed log reader, a file-size limit, temporary files of killed runs.
cms_py_test(NAME reliability_signals SCRIPT test_signals.py)
cms_py_test(NAME reliability_signal_masks SCRIPT test_signal_masks.py)
cms_py_test(NAME reliability_leaks SCRIPT test_leaks.py)
# Fuzzing (fixed seeds, outcomes printed, failing cases kept under fuzz_failures/): options files
# and options (random bytes, includes, YAML shapes, near-miss names, wrong values), output paths
# (inputs under other names, FIFOs, sockets, directories, long and odd names), and the ending
# signals at random times of every stage (single processes and under mpiexec -n 2). Runs of the
# tiny cantilever, 3 to 4 at a time: about 1 minute each on 2 shared cores.
cms_py_test(NAME reliability_fuzz_options SCRIPT test_fuzz_options.py ARGS --cases 300 --seed 20261222)
cms_py_test(NAME reliability_fuzz_outputs SCRIPT test_fuzz_outputs.py ARGS --cases 250 --mpi-cases 12 --seed 20261222)
cms_py_test(NAME reliability_fuzz_signals SCRIPT test_fuzz_signals.py ARGS --cases 240 --mpi-cases 16 --seed 20261222)
# timing-sensitive (signals at fixed times) and mpiexec -n 2: keep 2 cores for each
set_tests_properties(reliability_fuzz reliability_interrupt reliability_signals reliability_leaks PROPERTIES PROCESSORS 2 TIMEOUT 600)
set_tests_properties(reliability_fuzz_options reliability_fuzz_outputs reliability_fuzz_signals PROPERTIES PROCESSORS 2 TIMEOUT 400)
