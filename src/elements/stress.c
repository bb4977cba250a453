/* Strains and stresses of the solid elements at their own nodes, from nodal displacements.
   The strain of an isoparametric element is the symmetric gradient of its interpolated
   displacement, eps = B(xi) u with B built from dN_b/dx = J^{-T}(xi) dN_b/dxi; here B is
   evaluated directly at the reference coordinates xi_a of each node a of the element (no
   extrapolation from the quadrature points), so a displacement field the element reproduces
   exactly (every linear field) gives its exact, constant strain at every node. The theory is in
   docs/theory/stresses.md. */
#include "cms_element.h"
#include "cms_quadrature.h"

#define NEN CMS_ELEM_MAX_NODES

/* dN_b/dxi_j at the nodes: dN_nodes[type][a][3 b + j], filled on first use */
static PetscReal dN_nodes[CMS_ELEM_WEDGE6 + 1][NEN][3 * NEN];
static PetscBool dN_nodes_ready = PETSC_FALSE;

/* A Jacobian determinant at a node below detj_rtol * h^3 (h the largest bounding-box extent of
   the element) is degenerate, as for the stiffness (src/elements/solid.c) */
static const PetscReal detj_rtol = 1e-12;

static PetscErrorCode NodeTablesSetUp(void)
{
  PetscFunctionBeginUser;
  if (dN_nodes_ready) PetscFunctionReturn(PETSC_SUCCESS);
  for (PetscInt t = 0; t <= CMS_ELEM_WEDGE6; t++) {
    const PetscReal *xi;
    PetscReal        N[NEN];
    PetscInt         nen = CmsElemNumNodes((CmsElemType)t);

    PetscCall(CmsElemReferenceNodes((CmsElemType)t, &xi));
    for (PetscInt a = 0; a < nen; a++) PetscCall(CmsElemShapeFunctions((CmsElemType)t, &xi[3 * a], N, dN_nodes[t][a]));
  }
  dN_nodes_ready = PETSC_TRUE;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode CmsElemSolidNodalGradients(CmsElemType type, const PetscReal x[], PetscReal G[])
{
  PetscInt  nen;
  PetscReal det_min;

  PetscFunctionBeginUser;
  PetscCheck(type >= 0 && type <= CMS_ELEM_WEDGE6, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "strains at the nodes: %s is not a solid element type", type >= 0 && type < CMS_ELEM_NTYPES ? CmsElemTypeNames[type] : "(invalid)");
  PetscCall(NodeTablesSetUp());
  nen     = CmsElemNumNodes(type);
  det_min = detj_rtol * CmsElemSizeCubed(nen, x);
  for (PetscInt a = 0; a < nen; a++) {
    const PetscReal *dN = dN_nodes[type][a];
    PetscReal        J[3][3] = {{0.0}}, Ji[3][3], det, idet;

    /* J_ij = dx_i/dxi_j = sum_b x_bi dN_b/dxi_j */
    for (PetscInt b = 0; b < nen; b++)
      for (PetscInt i = 0; i < 3; i++)
        for (PetscInt j = 0; j < 3; j++) J[i][j] += x[3 * b + i] * dN[3 * b + j];
    det = J[0][0] * (J[1][1] * J[2][2] - J[1][2] * J[2][1]) - J[0][1] * (J[1][0] * J[2][2] - J[1][2] * J[2][0]) + J[0][2] * (J[1][0] * J[2][1] - J[1][1] * J[2][0]);
    PetscCheck(det > det_min, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "inverted or degenerate %s element (det J = %g at its node %" PetscInt_FMT ", threshold %g)", CmsElemTypeNames[type], (double)det, a, (double)det_min);
    idet     = 1.0 / det;
    CmsElemInverse3((const PetscReal(*)[3])J, idet, Ji);
    /* dN_b/dx_k = sum_j dN_b/dxi_j (J^{-1})_jk */
    for (PetscInt b = 0; b < nen; b++)
      for (PetscInt k = 0; k < 3; k++) G[(a * nen + b) * 3 + k] = dN[3 * b] * Ji[0][k] + dN[3 * b + 1] * Ji[1][k] + dN[3 * b + 2] * Ji[2][k];
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

void CmsElemStrainFromGradients(PetscInt nen, const PetscReal Ga[], const PetscReal u[], PetscReal eps[6])
{
  PetscReal H[3][3] = {{0.0}}; /* displacement gradient du_i/dx_k */

  for (PetscInt b = 0; b < nen; b++)
    for (PetscInt i = 0; i < 3; i++)
      for (PetscInt k = 0; k < 3; k++) H[i][k] += u[3 * b + i] * Ga[3 * b + k];
  eps[0] = H[0][0];
  eps[1] = H[1][1];
  eps[2] = H[2][2];
  eps[3] = H[0][1] + H[1][0]; /* engineering shear strains gamma = 2 eps_ij */
  eps[4] = H[1][2] + H[2][1];
  eps[5] = H[2][0] + H[0][2];
}

PetscErrorCode CmsElemSolidNodalStrain(CmsElemType type, const PetscReal x[], const PetscReal u[], PetscReal eps[])
{
  PetscReal G[NEN * NEN * 3];
  PetscInt  nen;

  PetscFunctionBeginUser;
  PetscCall(CmsElemSolidNodalGradients(type, x, G));
  nen = CmsElemNumNodes(type);
  for (PetscInt a = 0; a < nen; a++) CmsElemStrainFromGradients(nen, &G[a * nen * 3], u, &eps[6 * a]);
  PetscFunctionReturn(PETSC_SUCCESS);
}

void CmsElemStressFromStrain(const CmsMaterial *mat, const PetscReal eps[6], PetscReal sig[6])
{
  const PetscReal lambda = mat->E * mat->nu / ((1.0 + mat->nu) * (1.0 - 2.0 * mat->nu)), mu = 0.5 * mat->E / (1.0 + mat->nu);
  const PetscReal tr = eps[0] + eps[1] + eps[2];

  /* sigma = lambda tr(eps) I + 2 mu eps; with engineering shears tau = mu gamma */
  for (PetscInt i = 0; i < 3; i++) sig[i] = lambda * tr + 2.0 * mu * eps[i];
  for (PetscInt i = 3; i < 6; i++) sig[i] = mu * eps[i];
}

PetscReal CmsElemVonMises(const PetscReal s[6])
{
  const PetscReal d0 = s[0] - s[1], d1 = s[1] - s[2], d2 = s[2] - s[0];

  return PetscSqrtReal(0.5 * (d0 * d0 + d1 * d1 + d2 * d2) + 3.0 * (s[3] * s[3] + s[4] * s[4] + s[5] * s[5]));
}
