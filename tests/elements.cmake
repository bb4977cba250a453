# Element kernels: quadrature, shape functions in Gmsh order, stiffness/mass invariants, and
# elements of gmsh-generated meshes (tests/data/elements).
cms_c_test(NAME test_elements SOURCES test_elements.c NP 1 ARGS -data_dir ${CMAKE_CURRENT_SOURCE_DIR}/data/elements)
