# Mode selection (/modes/enabled: band, lists, precedence, errors, raw CMS modes) and lean runs
# (no check, no shapes, selected invariants; reduced matrices equal to the full run's).
cms_py_test(NAME selection_np1 SCRIPT test_selection.py ARGS --np 1)
cms_py_test(NAME selection_np2 SCRIPT test_selection.py ARGS --np 2)
# Modal effective mass: a chain worked by hand, the bar against scipy, the warning.
cms_py_test(NAME effmass_np1 SCRIPT test_effmass.py ARGS --np 1)
cms_py_test(NAME effmass_np2 SCRIPT test_effmass.py ARGS --np 2)
# Interface compliance kept by the enabled modes: against /modes and a scipy static solve.
cms_py_test(NAME flexibility_np1 SCRIPT test_flexibility.py ARGS --np 1)
cms_py_test(NAME flexibility_np2 SCRIPT test_flexibility.py ARGS --np 2)
