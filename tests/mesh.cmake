# Gmsh MSH 4.1 reader (src/mesh/gmsh.c): meshes in meshes/, malformed input, ASCII vs binary.
cms_c_test(NAME test_gmsh SOURCES test_gmsh.c NP 1)
