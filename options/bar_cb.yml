# Main job: Craig-Bampton of a steel bar (meshes/bar_tet10.msh) attached at both ends: each end
# face is tied by an RBE2 spider to a 6-DOF attachment node, the interface (12 boundary DOF).
mesh: meshes/bar_tet10.msh
material:
  E: 2.1e11      # Pa
  nu: 0.3
  rho: 7850      # kg/m^3
spider: end_a,end_b
interface: end_a,end_b
cms:
  method: cb
  nmodes: 20
  orthonormalize: true
output: bar_cb.h5
