# The manual against the program: every option flexcms -help prints is in docs/user/options.md
# with its default and value type, every documented option is printed (or marked as read but not
# printed), and the options written in README.md and docs/ are documented. A few seconds.
cms_py_test(NAME docs_options SCRIPT test_docs_options.py)

# The benchmarks' reading of the summary against a real run and its HDF5 file.
cms_py_test(NAME bench_summary SCRIPT test_bench_summary.py ARGS --np 2)
