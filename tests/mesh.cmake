# Gmsh MSH 4.1 reader (src/mesh/gmsh.c): meshes in meshes/, malformed input, ASCII vs binary.
cms_c_test(NAME test_gmsh SOURCES test_gmsh.c NP 1)
# Partition of the mesh (src/mesh/partition.c): vertices of second-order meshes, the mid-side rule,
# balance and locality.
cms_c_test(NAME test_partition SOURCES test_partition.c NP 1)
