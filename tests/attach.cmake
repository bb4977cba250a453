# Beams, RBE2 spiders and point masses end to end (tests/test_beams.py, test_spiders.py,
# test_pointmass.py): beam theory and NAFEMS FV5/FV2, exact static shapes of the Craig-Bampton
# constraint modes, rigid spider motion, rigid modes and CB convergence with spiders, tip-mass
# cantilevers and rigid-body mass with point masses; each on 1 and 2 ranks.
foreach(case beams spiders pointmass rbe3)
  foreach(np 1 2)
    cms_py_test(NAME test_${case}_np${np} SCRIPT test_${case}.py ARGS --np ${np})
    set_tests_properties(test_${case}_np${np} PROPERTIES PROCESSORS ${np} LABELS e2e)
  endforeach()
endforeach()
# RBE3 kernels (src/elements/rbe3.c): rigid fit exact for rigid motion and uniform stretch, faces.
cms_c_test(NAME test_rbe3_fit SOURCES test_rbe3_fit.c NP 1)
