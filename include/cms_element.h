#pragma once
/* Element kernels: shape functions, quadrature, element stiffness and consistent mass.
   Plain arrays only: nothing here knows about MPI or PETSc objects. */
#include "cms_compat.h"

typedef enum {
  CMS_ELEM_TET4,
  CMS_ELEM_TET10,
  CMS_ELEM_HEX8,
  CMS_ELEM_HEX20,
  CMS_ELEM_WEDGE6,
  CMS_ELEM_BEAM2, /* 2-node 3D beam, 6 DOF per node */
  CMS_ELEM_POINT, /* point mass at one node */
  CMS_ELEM_RBE3,  /* RBE3 constraint rows: (node, multipliers) couplings, no mass */
  CMS_ELEM_TRI3,  /* 3-node flat shell, 6 DOF per node */
  CMS_ELEM_QUAD4, /* 4-node flat shell, 6 DOF per node */
  CMS_ELEM_NTYPES
} CmsElemType;

#define CMS_ELEM_MAX_NODES 20
#define CMS_ELEM_MAX_DOFS  (3 * CMS_ELEM_MAX_NODES)

/* "tet4", "tet10", "hex8", "hex20", "wedge6", followed by the PETSc enum trailer
   ("CmsElemType", "CMS_ELEM_", NULL) so it can be passed to PetscOptionsEnum(). */
extern const char *const CmsElemTypeNames[];

/* Isotropic linear elastic material: Young's modulus E (stress units), Poisson ratio nu (-),
   density rho (mass/volume), all in the mesh's own consistent unit system. */
typedef struct {
  PetscReal E, nu, rho;
} CmsMaterial;

PetscInt       CmsElemNumNodes(CmsElemType type);
/* Gmsh element type number (MSH format) of a solid element, e.g. 4 -> tet4, 11 -> tet10.
   Any other Gmsh type (1..140) gives is_solid = PETSC_FALSE and no error, including 3D types
   flexcms does not support (pyramids, hex27, prism15/18, ...): the reader must reject those
   using the block's entity dimension. Numbers outside 1..140 are PETSC_ERR_USER_INPUT. */
PetscErrorCode CmsElemTypeFromGmsh(PetscInt gmsh_type, CmsElemType *type, PetscBool *is_solid);

/* Reference coordinates [nen][3] of the nodes, in Gmsh order: tetrahedra on the unit simplex
   {xi, eta, zeta >= 0, xi + eta + zeta <= 1}, hexahedra on [-1,1]^3, the wedge on
   triangle(xi, eta) x [-1,1](zeta). */
PetscErrorCode CmsElemReferenceNodes(CmsElemType type, const PetscReal *xi[]);
/* Shape functions N[nen] and reference derivatives dN[nen][3] (dN[3a+j] = dN_a/dxi_j, may be
   NULL) at the reference point xi[3]. */
PetscErrorCode CmsElemShapeFunctions(CmsElemType type, const PetscReal xi[], PetscReal N[], PetscReal dN[]);

/* Element matrices in Gmsh node order.
   x:  [nen][3] node coordinates
   Ke: [3 nen][3 nen] row-major stiffness, dof index 3*a + i (node a, component i) (may be NULL)
   Me: [3 nen][3 nen] row-major consistent mass, same layout (may be NULL)
   volume: element volume (may be NULL)
   Every entry of Ke and Me is written (no accumulation); both are exactly symmetric.
   Fails with PETSC_ERR_USER_INPUT on a non-positive Jacobian (inverted or degenerate element)
   and on an inadmissible material (E <= 0, nu <= -1 or nu >= 0.5, rho < 0).
   No allocation: safe to call once per element in assembly loops. */
PetscErrorCode CmsElemSolidMatrices(CmsElemType type, const PetscReal x[], const CmsMaterial *mat, PetscReal Ke[], PetscReal Me[], PetscReal *volume);

/* ---- Beams and point masses (src/elements/beam.c, docs/beams.md): 6 DOF per node ---- */

/* 2-node 3D beam section (consistent units of the mesh). */
typedef struct {
  PetscReal A, Iy, Iz, J; /* area, second moments about the local y and z axes, torsion constant */
  PetscReal ky, kz;       /* shear correction factors (Timoshenko); 0 = Euler-Bernoulli (no shear deformation).
                             ky: shear along local y (x-y bending plane, Iz); kz: shear along local z (x-z plane, Iy) */
  PetscReal v[3];         /* orientation vector: local y axis = component of v normal to the beam axis */
} CmsBeamSection;

/* 12x12 row-major stiffness and consistent mass (translational + rotary inertia) in GLOBAL
   axes; dof order per node: ux uy uz rx ry rz (node 0 then node 1). Ke or Me may be NULL.
   x: the two nodes' coordinates; length: element length (may be NULL).
   Errors (PETSC_ERR_USER_INPUT): zero length, v parallel to the axis, non-positive A/Iy/Iz/J,
   negative ky/kz, E <= 0, rho < 0, nu out of (-1, 0.5). */
PetscErrorCode CmsElemBeamMatrices(const PetscReal x[6], const CmsMaterial *mat, const CmsBeamSection *sec, PetscReal Ke[], PetscReal Me[], PetscReal *length);
/* The section forces at both ends of a beam from its nodal displacements u[12] (global axes, dof
   order of CmsElemBeamMatrices): F[6 a + i], a = node 0, 1, i = N, Vy, Vz, T, My, Mz in the
   element's local axes (x along the element, y from the orientation vector): the force and moment
   resultants on the cross-section face of outward normal +x (N > 0 in tension), from the element
   end loads f = Ke u (exact for an unloaded element: the two-node beam is exact in statics).
   Errors as CmsElemBeamMatrices. */
PetscErrorCode CmsElemBeamSectionForces(const PetscReal x[6], const CmsMaterial *mat, const CmsBeamSection *sec, const PetscReal u[12], PetscReal F[12]);
/* 6x6 row-major mass of a point mass (Nastran CONM2-like) at a 6-DOF node: mass m with its
   centre at the offset r = offset[3] from the node (NULL = at the node), rigidly tied to it, and
   the inertia tensor (3x3 row-major, about the mass centre; NULL = zero):
   [m I3, -m [r]x; m [r]x, inertia + m (|r|^2 I - r r^T)]. (Not named I: complex.h, included by
   PETSc, defines I.)
   Errors (PETSC_ERR_USER_INPUT): m < 0, inertia not symmetric or not positive semi-definite,
   offset not finite. */
PetscErrorCode CmsElemPointMass(PetscReal m, const PetscReal inertia[9], const PetscReal offset[3], PetscReal Me[]);

/* ---- RBE3 interpolation spiders (src/elements/rbe3.c) ---- */

/* The weighted least-squares rigid fit of n nodes x[n][3] with weights w[n] (>= 0) about the
   point xs: A = sum_d w_d B_d^T B_d (6x6), B_d = [I, -[r_d]x], r_d = x_d - xs, and Ainv =
   A^{-1} (row-major). *wsum = sum w_d; *radius = the weighted radius of gyration about the
   weighted centroid. Fails (PETSC_ERR_USER_INPUT, message naming what) when the weights are
   not positive in total or the nodes with weight are collinear (a rotation of the reference
   node would not be determined). */
PetscErrorCode CmsElemRbe3Fit(PetscInt n, const PetscReal x[], const PetscReal w[], const PetscReal xs[3], const char what[], PetscReal Ainv[36], PetscReal *wsum, PetscReal *radius);
/* The same with a weight per node and translation component, w[n][3] (0: the component does not
   enter the fit, as a Nastran RBE3 Ci without it): A = sum_d B_d^T W_d B_d, W_d = diag(w[d]).
   *wsum = the mean over the components of their weight sums; *radius from the rotational
   stiffness with the translations free (the Schur complement of A's translation block). Also
   fails when a translation component has no weight. */
PetscErrorCode CmsElemRbe3FitComponents(PetscInt n, const PetscReal x[], const PetscReal w[], const PetscReal xs[3], const char what[], PetscReal Ainv[36], PetscReal *wsum, PetscReal *radius);
/* C (6x3 row-major): the reference node's motion (u, theta) per unit displacement of a node of
   weight w at offset r from the reference point, C = Ainv w [I; [r]x]. */
void CmsElemRbe3Coupling(const PetscReal Ainv[36], PetscReal w, const PetscReal r[3], PetscReal C[18]);
/* With component weights w[3]: C = Ainv [I; [r]x] diag(w). */
void CmsElemRbe3CouplingComponents(const PetscReal Ainv[36], const PetscReal w[3], const PetscReal r[3], PetscReal C[18]);
/* Mid-edge nodes of quadratic types: local nodes first .. first + nmid - 1, node first + k on
   the edge between vertices ends[k][0] and ends[k][1]; nmid = 0 for the other types. */
PetscErrorCode CmsElemMidEdgeNodes(CmsElemType type, PetscInt *first, PetscInt *nmid, const PetscInt (**ends)[2]);
/* Element faces (local node indices, corners first, then the mid-edge nodes of quadratic
   types): *nfaces faces with nfn[f] nodes at fnodes[f][0..nfn[f]-1]; ncorner[f] corners. */
PetscErrorCode CmsElemFaces(CmsElemType type, PetscInt *nfaces, PetscInt ncorner[6], PetscInt nfn[6], PetscInt fnodes[6][8]);

/* ---- Flat shells (src/elements/shell.c, docs/theory/shells.md): tri3 and quad4, 6 DOF per node ----
   Membrane: the ANDES optimal triangle with corner drilling rotations (OPT, Felippa 2003; the
   quad is the mean of its two triangulations). Bending: discrete Kirchhoff DKT (Batoz, Bathe &
   Ho 1980) and DKQ (Batoz & Tahar 1982): thin (Kirchhoff) plates, no transverse shear strain.
   Node order as Gmsh (counter-clockwise about the element normal n, which is the right-hand
   normal of the node order); dof index 6a + i, i = ux uy uz rx ry rz in GLOBAL axes. */

/* Section of a homogeneous isotropic shell (Nastran PSHELL with MID1 = MID2 and no offset). */
typedef struct {
  PetscReal t;           /* thickness (> 0) */
  PetscReal bend_ratio;  /* 12 I / t^3 (PSHELL 12I/T**3, default 1): D = bend_ratio E t^3 / (12 (1 - nu^2)) (> 0) */
  PetscReal shear_ratio; /* TS/T (PSHELL default 5/6); accepted (>= 0) but without effect: the
                            discrete Kirchhoff bending has no transverse shear flexibility */
  PetscBool lumped;      /* PETSC_TRUE: diagonal (row-sum) mass instead of the consistent one */
} CmsShellSection;

/* A section of thickness t with the PSHELL defaults: bend_ratio 1, shear_ratio 5/6, consistent mass. */
void CmsShellSectionDefault(PetscReal t, CmsShellSection *sec);

/* Stiffness and mass of a tri3 (nen = 3) or quad4 (nen = 4) shell in GLOBAL axes.
   x:    [nen][3] node coordinates
   Ke:   [6 nen][6 nen] row-major stiffness (may be NULL)
   Me:   [6 nen][6 nen] row-major mass (may be NULL): consistent, rho t on the translations and
         rho t^3/12 on the three rotations (the drilling one included), or with sec->lumped the
         diagonal rho t A_a, rho t^3/12 A_a (A_a = integral of node a's shape function)
   area: element area (of the mean plane of a warped quad; may be NULL)
   warp: warping angle in degrees, the larger angle between the normals of the two triangles
         either diagonal cuts a quad into; 0 for a flat quad and a triangle (may be NULL).
         A warped quad is projected onto its mean plane and joined to its nodes by rigid links
         (docs/theory/shells.md); callers warn above their own limit.
   Every entry of Ke and Me is written (no accumulation); both are exactly symmetric; no
   allocation. Errors (PETSC_ERR_USER_INPUT, the message names the fault): E <= 0, nu outside
   (-1, 0.5), rho < 0, t <= 0, bend_ratio <= 0, shear_ratio < 0; a degenerate
   element (coincident or collinear nodes); a quad with a re-entrant or inverted corner
   (concave, bow-tie or mis-ordered) in its mean plane; a quad folded by 90 degrees or more
   (warp >= 90). PETSC_ERR_ARG_WRONG for a type that is not a shell. */
PetscErrorCode CmsElemShellMatrices(CmsElemType type, const PetscReal x[], const CmsMaterial *mat, const CmsShellSection *sec, PetscReal Ke[], PetscReal Me[], PetscReal *area, PetscReal *warp);

/* Stresses at the nodes of a tri3 or quad4 shell from its nodal displacements and rotations
   u[6 nen] (global axes): S[a][f][6], node a, f = 0 bottom (z = -t/2 along the element normal n),
   1 mid-surface, 2 top (z = +t/2), the plane-stress tensor sigma = C (e + z kappa) in GLOBAL axes
   (xx yy zz xy yz zx; R^T S_local R with the frame of CmsElemShellFrame). e: the membrane strain of
   the linear (tri3) / bilinear (quad4) interpolation of the in-plane translations (the drilling
   rotations do not enter it); kappa: the DKT/DKQ curvature, both at the node
   (docs/theory/stresses.md). Errors as CmsElemShellMatrices. */
PetscErrorCode CmsElemShellNodalStress(CmsElemType type, const PetscReal x[], const CmsMaterial *mat, const CmsShellSection *sec, const PetscReal u[], PetscReal S[]);

/* The element's local frame: R (3x3 row-major) has the local axes e1, e2, n as rows in global
   components (local components = R * global), n the unit normal of the (mean) plane and e1 along
   x1 - x0 (tri3) or the diagonal x2 - x0 (quad4); centroid[3] = the mean of the nodes, the
   origin of the local axes; area and warp as in CmsElemShellMatrices. Any output may be NULL.
   The stiffness and mass of CmsElemShellMatrices are built in exactly this frame, so stresses
   recovered later from local strains rotate to global axes with R^T S R. Same geometry errors
   as CmsElemShellMatrices (no material or section checks). */
PetscErrorCode CmsElemShellFrame(CmsElemType type, const PetscReal x[], PetscReal R[9], PetscReal centroid[3], PetscReal *area, PetscReal *warp);

/* ---- Strains and stresses at the nodes of solid elements (src/elements/stress.c,
   docs/theory/stresses.md). Components in global axes, in the order xx, yy, zz, xy, yz, zx;
   shear strains are engineering strains gamma_ij = 2 eps_ij. ---- */

/* G[a][b][k] = dN_b/dx_k at the reference position of node a (nen x nen x 3, row-major), for a
   solid type and node coordinates x[nen][3]. Errors (PETSC_ERR_USER_INPUT): a non-positive
   Jacobian at a node; PETSC_ERR_ARG_OUTOFRANGE for a type that is not a solid. No allocation. */
PetscErrorCode CmsElemSolidNodalGradients(CmsElemType type, const PetscReal x[], PetscReal G[]);
/* The strain eps[6] at one node from its gradient block Ga = &G[a nen 3] and the element's
   nodal displacements u[nen][3]. */
void CmsElemStrainFromGradients(PetscInt nen, const PetscReal Ga[], const PetscReal u[], PetscReal eps[6]);
/* eps[nen][6]: the strain at every node of the element from u[nen][3]. */
PetscErrorCode CmsElemSolidNodalStrain(CmsElemType type, const PetscReal x[], const PetscReal u[], PetscReal eps[]);
/* Isotropic Hooke's law: sig = lambda tr(eps) I + 2 mu eps (tau_ij = mu gamma_ij). */
void CmsElemStressFromStrain(const CmsMaterial *mat, const PetscReal eps[6], PetscReal sig[6]);
/* The von Mises equivalent stress of sig[6]. */
PetscReal CmsElemVonMises(const PetscReal sig[6]);
