# Modal stresses and strains (-output_stress, -output_strain): the element routine at the nodes
# (patch test on distorted elements, Hooke's law, von Mises), and end-to-end checks.
cms_c_test(NAME test_nodal_strain SOURCES test_nodal_strain.c NP 1)
cms_py_test(NAME modal_stress_static_np1 SCRIPT test_modal_stress_static.py ARGS --np 1)
cms_py_test(NAME modal_stress_static_np2 SCRIPT test_modal_stress_static.py ARGS --np 2)
cms_py_test(NAME modal_stress_fields_np1 SCRIPT test_modal_stress_fields.py ARGS --np 1)
cms_py_test(NAME modal_stress_fields_np2 SCRIPT test_modal_stress_fields.py ARGS --np 2)
cms_py_test(NAME modal_stress_parallel SCRIPT test_modal_stress_parallel.py)
cms_py_test(NAME modal_stress_bad_np1 SCRIPT test_modal_stress_bad.py ARGS --np 1)
cms_py_test(NAME modal_stress_bad_np2 SCRIPT test_modal_stress_bad.py ARGS --np 2)
