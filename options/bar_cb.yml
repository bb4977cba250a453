# Main job: Craig-Bampton of a steel bar (meshes/bar_tet10.msh) with both end faces as interfaces.
mesh: meshes/bar_tet10.msh
material:
  E: 2.1e11      # Pa
  nu: 0.3
  rho: 7850      # kg/m^3
interface: end_a,end_b
cms:
  method: cb
  nmodes: 20
  orthonormalize: true
output: bar_cb.h5
