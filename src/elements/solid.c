/* Isoparametric solid elements in Gmsh node order: tet4, tet10, hex8, hex20 (serendipity),
   wedge6. Isotropic linear elasticity, small strain, 3 DOF per node (dof 3a + i):
     Ke = int B^T D B dV,   Me = int rho N^T N dV   (consistent mass).
   Shape functions and their reference derivatives are tabulated once per type at the
   quadrature points (on first use); per element only the Jacobians are computed. See
   docs/elements.md for the node orderings and the choice of quadrature. */
#include <math.h>
#include "cms_element.h"
#include "cms_quadrature.h"

const char *const CmsElemTypeNames[] = {"tet4", "tet10", "hex8", "hex20", "wedge6", "beam2", "point", "rbe3", "tri3", "quad4", "CmsElemType", "CMS_ELEM_", NULL};

/* Largest Gmsh element type number (MSH_MAX_NUM in Gmsh's GmshDefines.h) */
#define GMSH_MAX_TYPE 140
/* A Jacobian determinant below detj_rtol * h^3, h the largest bounding-box extent of the
   element's nodes, is degenerate (the reference measures are O(1)) */
static const PetscReal detj_rtol = 1e-12;

#define NEN CMS_ELEM_MAX_NODES
#define NQ  CMS_QUAD_MAX_POINTS

static const PetscInt elem_num_nodes[CMS_ELEM_NTYPES] = {4, 10, 8, 20, 6, 2, 1, 0, 3, 4};

/* Reference node coordinates, Gmsh order (Gmsh reference manual, "Node ordering") */
static const PetscReal ref_tet10[10][3] = {
  {0.0, 0.0, 0.0},
  {1.0, 0.0, 0.0},
  {0.0, 1.0, 0.0},
  {0.0, 0.0, 1.0},
  {0.5, 0.0, 0.0}, /* 4: edge 0-1 */
  {0.5, 0.5, 0.0}, /* 5: edge 1-2 */
  {0.0, 0.5, 0.0}, /* 6: edge 2-0 */
  {0.0, 0.0, 0.5}, /* 7: edge 3-0 */
  {0.0, 0.5, 0.5}, /* 8: edge 3-2 */
  {0.5, 0.0, 0.5}  /* 9: edge 3-1 */
};
/* vertex pairs of the tet10 edge nodes 4..9 */
static const PetscInt tet10_edges[6][2] = {
  {0, 1},
  {1, 2},
  {2, 0},
  {3, 0},
  {3, 2},
  {3, 1}
};
static const PetscReal ref_hex20[20][3] = {
  {-1, -1, -1},
  {1,  -1, -1},
  {1,  1,  -1},
  {-1, 1,  -1},
  {-1, -1, 1 },
  {1,  -1, 1 },
  {1,  1,  1 },
  {-1, 1,  1 },
  {0,  -1, -1}, /*  8: edge 0-1 */
  {-1, 0,  -1}, /*  9: edge 0-3 */
  {-1, -1, 0 }, /* 10: edge 0-4 */
  {1,  0,  -1}, /* 11: edge 1-2 */
  {1,  -1, 0 }, /* 12: edge 1-5 */
  {0,  1,  -1}, /* 13: edge 2-3 */
  {1,  1,  0 }, /* 14: edge 2-6 */
  {-1, 1,  0 }, /* 15: edge 3-7 */
  {0,  -1, 1 }, /* 16: edge 4-5 */
  {-1, 0,  1 }, /* 17: edge 4-7 */
  {1,  0,  1 }, /* 18: edge 5-6 */
  {0,  1,  1 }  /* 19: edge 6-7 */
};
/* vertex pairs of the hex20 edge nodes 8..19 (the order of ref_hex20) */
static const PetscInt hex20_edges[12][2] = {
  {0, 1},
  {0, 3},
  {0, 4},
  {1, 2},
  {1, 5},
  {2, 3},
  {2, 6},
  {3, 7},
  {4, 5},
  {4, 7},
  {5, 6},
  {6, 7}
};
static const PetscReal ref_wedge6[6][3] = {
  {0, 0, -1},
  {1, 0, -1},
  {0, 1, -1},
  {0, 0, 1 },
  {1, 0, 1 },
  {0, 1, 1 }
};

/* Shape functions N[nen] and reference derivatives dN[nen][3] at xi (dN may be NULL) */
static void ShapeTet(PetscInt order, const PetscReal xi[], PetscReal N[], PetscReal dN[])
{
  /* barycentric coordinates L0 = 1 - xi - eta - zeta, L1 = xi, L2 = eta, L3 = zeta */
  const PetscReal L[4] = {1.0 - xi[0] - xi[1] - xi[2], xi[0], xi[1], xi[2]};
  const PetscReal dL[4][3] = {
    {-1, -1, -1},
    {1,  0,  0 },
    {0,  1,  0 },
    {0,  0,  1 }
  };

  if (order == 1) {
    for (PetscInt a = 0; a < 4; a++) {
      N[a] = L[a];
      if (dN)
        for (PetscInt j = 0; j < 3; j++) dN[3 * a + j] = dL[a][j];
    }
    return;
  }
  /* vertices L_a (2 L_a - 1), edge nodes 4 L_i L_j */
  for (PetscInt a = 0; a < 4; a++) {
    N[a] = L[a] * (2.0 * L[a] - 1.0);
    if (dN)
      for (PetscInt j = 0; j < 3; j++) dN[3 * a + j] = (4.0 * L[a] - 1.0) * dL[a][j];
  }
  for (PetscInt e = 0; e < 6; e++) {
    const PetscInt i = tet10_edges[e][0], k = tet10_edges[e][1], a = 4 + e;
    N[a] = 4.0 * L[i] * L[k];
    if (dN)
      for (PetscInt j = 0; j < 3; j++) dN[3 * a + j] = 4.0 * (L[k] * dL[i][j] + L[i] * dL[k][j]);
  }
}

static void ShapeHex(PetscInt nen, const PetscReal xi[], PetscReal N[], PetscReal dN[])
{
  for (PetscInt a = 0; a < nen; a++) {
    const PetscReal *r = ref_hex20[a];
    PetscReal        f[3];

    for (PetscInt j = 0; j < 3; j++) f[j] = 1.0 + xi[j] * r[j];
    if (nen == 8) {
      /* trilinear: N = 1/8 (1 + xi xi_a)(1 + eta eta_a)(1 + zeta zeta_a) */
      N[a] = 0.125 * f[0] * f[1] * f[2];
      if (dN) {
        dN[3 * a + 0] = 0.125 * r[0] * f[1] * f[2];
        dN[3 * a + 1] = 0.125 * f[0] * r[1] * f[2];
        dN[3 * a + 2] = 0.125 * f[0] * f[1] * r[2];
      }
    } else if (a < 8) {
      /* serendipity vertex: N = 1/8 f0 f1 f2 (s - 2), s = xi xi_a + eta eta_a + zeta zeta_a */
      const PetscReal s = xi[0] * r[0] + xi[1] * r[1] + xi[2] * r[2];

      N[a] = 0.125 * f[0] * f[1] * f[2] * (s - 2.0);
      if (dN) {
        dN[3 * a + 0] = 0.125 * r[0] * f[1] * f[2] * (s - 2.0 + f[0]);
        dN[3 * a + 1] = 0.125 * r[1] * f[0] * f[2] * (s - 2.0 + f[1]);
        dN[3 * a + 2] = 0.125 * r[2] * f[0] * f[1] * (s - 2.0 + f[2]);
      }
    } else {
      /* serendipity edge node along direction d (r_d = 0): N = 1/4 (1 - xi_d^2) f_p f_q */
      const PetscInt  d = r[0] == 0.0 ? 0 : (r[1] == 0.0 ? 1 : 2), p = (d + 1) % 3, q = (d + 2) % 3;
      const PetscReal bub = 1.0 - xi[d] * xi[d];

      N[a] = 0.25 * bub * f[p] * f[q];
      if (dN) {
        dN[3 * a + d] = -0.5 * xi[d] * f[p] * f[q];
        dN[3 * a + p] = 0.25 * bub * r[p] * f[q];
        dN[3 * a + q] = 0.25 * bub * f[p] * r[q];
      }
    }
  }
}

static void ShapeWedge(const PetscReal xi[], PetscReal N[], PetscReal dN[])
{
  /* triangle barycentrics L(xi, eta) times linear (1 -+ zeta)/2 */
  const PetscReal L[3]     = {1.0 - xi[0] - xi[1], xi[0], xi[1]};
  const PetscReal dL[3][2] = {
    {-1, -1},
    {1,  0 },
    {0,  1 }
  };
  const PetscReal h[2] = {0.5 * (1.0 - xi[2]), 0.5 * (1.0 + xi[2])}, dh[2] = {-0.5, 0.5};

  for (PetscInt l = 0; l < 2; l++)
    for (PetscInt t = 0; t < 3; t++) {
      const PetscInt a = 3 * l + t;
      N[a]             = L[t] * h[l];
      if (dN) {
        dN[3 * a + 0] = dL[t][0] * h[l];
        dN[3 * a + 1] = dL[t][1] * h[l];
        dN[3 * a + 2] = L[t] * dh[l];
      }
    }
}

static void Shape(CmsElemType type, const PetscReal xi[], PetscReal N[], PetscReal dN[])
{
  switch (type) {
  case CMS_ELEM_TET4:
    ShapeTet(1, xi, N, dN);
    break;
  case CMS_ELEM_TET10:
    ShapeTet(2, xi, N, dN);
    break;
  case CMS_ELEM_HEX8:
    ShapeHex(8, xi, N, dN);
    break;
  case CMS_ELEM_HEX20:
    ShapeHex(20, xi, N, dN);
    break;
  case CMS_ELEM_WEDGE6:
    ShapeWedge(xi, N, dN);
    break;
  default:
    break;
  }
}

PetscInt CmsElemNumNodes(CmsElemType type)
{
  return (type >= 0 && type < CMS_ELEM_NTYPES) ? elem_num_nodes[type] : 0;
}

PetscErrorCode CmsElemTypeFromGmsh(PetscInt gmsh_type, CmsElemType *type, PetscBool *is_solid)
{
  PetscFunctionBeginUser;
  *is_solid = PETSC_TRUE;
  switch (gmsh_type) {
  case 4:
    *type = CMS_ELEM_TET4;
    break;
  case 11:
    *type = CMS_ELEM_TET10;
    break;
  case 5:
    *type = CMS_ELEM_HEX8;
    break;
  case 17:
    *type = CMS_ELEM_HEX20;
    break;
  case 6:
    *type = CMS_ELEM_WEDGE6;
    break;
  default:
    PetscCheck(gmsh_type >= 1 && gmsh_type <= GMSH_MAX_TYPE, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "unknown Gmsh element type %" PetscInt_FMT " (valid types are 1..%d)", gmsh_type, GMSH_MAX_TYPE);
    *type     = CMS_ELEM_NTYPES;
    *is_solid = PETSC_FALSE;
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode CmsElemMidEdgeNodes(CmsElemType type, PetscInt *first, PetscInt *nmid, const PetscInt (**ends)[2])
{
  PetscFunctionBeginUser;
  *first = *nmid = 0;
  *ends          = NULL;
  if (type == CMS_ELEM_TET10) {
    *first = 4;
    *nmid  = 6;
    *ends  = tet10_edges;
  } else if (type == CMS_ELEM_HEX20) {
    *first = 8;
    *nmid  = 12;
    *ends  = hex20_edges;
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode CmsElemReferenceNodes(CmsElemType type, const PetscReal *xi[])
{
  PetscFunctionBeginUser;
  switch (type) {
  case CMS_ELEM_TET4:
  case CMS_ELEM_TET10:
    *xi = &ref_tet10[0][0];
    break;
  case CMS_ELEM_HEX8:
  case CMS_ELEM_HEX20:
    *xi = &ref_hex20[0][0];
    break;
  case CMS_ELEM_WEDGE6:
    *xi = &ref_wedge6[0][0];
    break;
  default:
    SETERRQ(PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "invalid element type %d", (int)type);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode CmsElemShapeFunctions(CmsElemType type, const PetscReal xi[], PetscReal N[], PetscReal dN[])
{
  PetscFunctionBeginUser;
  PetscCheck(type >= 0 && type < CMS_ELEM_NTYPES, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "invalid element type %d", (int)type);
  Shape(type, xi, N, dN);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Per-type tables at the quadrature points: reference derivatives dN_a/dxi_j stored [q][j][a]
   (contiguous over nodes for the Jacobian), shape values for the mass stored [a][q]
   (contiguous over points for the N_a N_b sums). */
typedef struct {
  PetscInt  nen;
  PetscInt  nk, nm;        /* points of the stiffness and of the mass rule */
  PetscBool mass_on_stiff; /* the mass rule is the stiffness rule */
  PetscReal wk[NQ], wm[NQ];
  PetscReal dNk[NQ][3][NEN];
  PetscReal dNm[NQ][3][NEN];
  PetscReal Nm[NEN][NQ];
} ElemTable;

/* filled on the first call (not thread-safe then; flexcms is MPI-parallel only) */
static ElemTable elem_tables[CMS_ELEM_NTYPES];
static PetscBool elem_tables_ready = PETSC_FALSE;

static void TabulateDerivatives(CmsElemType type, PetscInt nen, const CmsQuadRule *rule, PetscReal dNt[][3][NEN])
{
  PetscReal N[NEN], dN[3 * NEN];

  for (PetscInt q = 0; q < rule->n; q++) {
    Shape(type, rule->xi[q], N, dN);
    for (PetscInt a = 0; a < nen; a++)
      for (PetscInt j = 0; j < 3; j++) dNt[q][j][a] = dN[3 * a + j];
  }
}

/* Quadrature per type (docs/elements.md): stiffness exact for affine elements (integrand
   degree 2(p-1)), mass exact for affine elements (integrand degree 2p). */
static PetscErrorCode ElemTablesSetUp(void)
{
  PetscFunctionBeginUser;
  if (elem_tables_ready) PetscFunctionReturn(PETSC_SUCCESS);
  for (PetscInt t = 0; t <= CMS_ELEM_WEDGE6; t++) { /* the solid types */
    ElemTable  *tab = &elem_tables[t];
    CmsQuadRule qk, qm;
    PetscBool   shared = PETSC_TRUE;
    PetscReal   N[NEN];

    switch ((CmsElemType)t) {
    case CMS_ELEM_TET4: /* constant gradients: 1 point; mass degree 2: 4 points */
      PetscCall(CmsQuadTet(1, &qk));
      PetscCall(CmsQuadTet(2, &qm));
      shared = PETSC_FALSE;
      break;
    case CMS_ELEM_TET10: /* gradients degree 1 -> degree 2: 4 points; mass degree 4: 14 points */
      PetscCall(CmsQuadTet(2, &qk));
      PetscCall(CmsQuadTet(4, &qm));
      shared = PETSC_FALSE;
      break;
    case CMS_ELEM_HEX8: /* degree <= 2 per direction: 2x2x2 Gauss */
      PetscCall(CmsQuadHex(2, &qk));
      qm = qk;
      break;
    case CMS_ELEM_HEX20: /* degree <= 4 per direction: 3x3x3 Gauss */
      PetscCall(CmsQuadHex(3, &qk));
      qm = qk;
      break;
    case CMS_ELEM_WEDGE6: /* degree <= 2 in (xi, eta) and in zeta: 3-point triangle x 2-point Gauss */
      PetscCall(CmsQuadWedge(2, 2, &qk));
      qm = qk;
      break;
    default:
      SETERRQ(PETSC_COMM_SELF, PETSC_ERR_PLIB, "no quadrature for element type %" PetscInt_FMT, t);
    }
    PetscCall(PetscMemzero(tab, sizeof(*tab)));
    tab->nen           = elem_num_nodes[t];
    tab->nk            = qk.n;
    tab->nm            = qm.n;
    tab->mass_on_stiff = shared;
    for (PetscInt q = 0; q < qk.n; q++) tab->wk[q] = qk.w[q];
    for (PetscInt q = 0; q < qm.n; q++) tab->wm[q] = qm.w[q];
    TabulateDerivatives((CmsElemType)t, tab->nen, &qk, tab->dNk);
    TabulateDerivatives((CmsElemType)t, tab->nen, &qm, tab->dNm);
    for (PetscInt q = 0; q < qm.n; q++) {
      Shape((CmsElemType)t, qm.xi[q], N, NULL);
      for (PetscInt a = 0; a < tab->nen; a++) tab->Nm[a][q] = N[a];
    }
  }
  elem_tables_ready = PETSC_TRUE;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* J_ij = dx_i/dxi_j = sum_a x_ai dN_a/dxi_j; returns det J */
static inline PetscReal Jacobian(PetscInt nen, const PetscReal x[], const PetscReal dN[3][NEN], PetscReal J[3][3])
{
  for (PetscInt i = 0; i < 3; i++)
    for (PetscInt j = 0; j < 3; j++) J[i][j] = 0.0;
  for (PetscInt a = 0; a < nen; a++) {
    const PetscReal *xa = &x[3 * a];
    for (PetscInt j = 0; j < 3; j++) {
      const PetscReal d = dN[j][a];
      J[0][j] += xa[0] * d;
      J[1][j] += xa[1] * d;
      J[2][j] += xa[2] * d;
    }
  }
  return J[0][0] * (J[1][1] * J[2][2] - J[1][2] * J[2][1]) - J[0][1] * (J[1][0] * J[2][2] - J[1][2] * J[2][0]) + J[0][2] * (J[1][0] * J[2][1] - J[1][1] * J[2][0]);
}

/* Ji = J^{-1} from the cofactors of J and idet = 1 / det J */
void CmsElemInverse3(const PetscReal J[3][3], PetscReal idet, PetscReal Ji[3][3])
{
  Ji[0][0] = (J[1][1] * J[2][2] - J[1][2] * J[2][1]) * idet;
  Ji[0][1] = (J[0][2] * J[2][1] - J[0][1] * J[2][2]) * idet;
  Ji[0][2] = (J[0][1] * J[1][2] - J[0][2] * J[1][1]) * idet;
  Ji[1][0] = (J[1][2] * J[2][0] - J[1][0] * J[2][2]) * idet;
  Ji[1][1] = (J[0][0] * J[2][2] - J[0][2] * J[2][0]) * idet;
  Ji[1][2] = (J[0][2] * J[1][0] - J[0][0] * J[1][2]) * idet;
  Ji[2][0] = (J[1][0] * J[2][1] - J[1][1] * J[2][0]) * idet;
  Ji[2][1] = (J[0][1] * J[2][0] - J[0][0] * J[2][1]) * idet;
  Ji[2][2] = (J[0][0] * J[1][1] - J[0][1] * J[1][0]) * idet;
}

/* Characteristic size^3 of the element: cube of the largest bounding-box extent (the scale of
   the Jacobian determinant's relative check) */
PetscReal CmsElemSizeCubed(PetscInt nen, const PetscReal x[])
{
  PetscReal lo[3], hi[3], h = 0.0;

  for (PetscInt i = 0; i < 3; i++) lo[i] = hi[i] = x[i];
  for (PetscInt a = 1; a < nen; a++)
    for (PetscInt i = 0; i < 3; i++) {
      lo[i] = PetscMin(lo[i], x[3 * a + i]);
      hi[i] = PetscMax(hi[i], x[3 * a + i]);
    }
  for (PetscInt i = 0; i < 3; i++) h = PetscMax(h, hi[i] - lo[i]);
  return h * h * h;
}

PetscErrorCode CmsElemSolidMatrices(CmsElemType type, const PetscReal x[], const CmsMaterial *mat, PetscReal Ke[], PetscReal Me[], PetscReal *volume)
{
  const ElemTable *tab;
  PetscInt         nen, ndof;
  PetscReal        lambda, mu, det_min;
  PetscReal        wdet_k[NQ], wdet_m[NQ];
  PetscReal        G[NEN][NQ][3], Gw[NEN][NQ][3]; /* physical gradients dN_a/dx_k at point q; Gw = w det J G */

  PetscFunctionBeginUser;
  PetscCheck(type >= 0 && type <= CMS_ELEM_WEDGE6, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "invalid element type %d", (int)type);
  PetscCheck(mat->E > 0.0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "Young's modulus E = %g must be positive", (double)mat->E);
  PetscCheck(mat->nu > -1.0 && mat->nu < 0.5, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "Poisson ratio nu = %g must lie in (-1, 0.5)", (double)mat->nu);
  PetscCheck(mat->rho >= 0.0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "density rho = %g must be non-negative", (double)mat->rho);
  PetscCall(ElemTablesSetUp());
  tab     = &elem_tables[type];
  nen     = tab->nen;
  ndof    = 3 * nen;
  det_min = detj_rtol * CmsElemSizeCubed(nen, x);
  lambda  = mat->E * mat->nu / ((1.0 + mat->nu) * (1.0 - 2.0 * mat->nu));
  mu      = 0.5 * mat->E / (1.0 + mat->nu);

  if (Ke) {
    const PetscInt nq = tab->nk;

    for (PetscInt q = 0; q < nq; q++) {
      PetscReal J[3][3], Ji[3][3], det = Jacobian(nen, x, tab->dNk[q], J), idet;

      PetscCheck(det > det_min, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "inverted or degenerate %s element (det J = %g at stiffness quadrature point %" PetscInt_FMT ", threshold %g)", CmsElemTypeNames[type], (double)det, q, (double)det_min);
      idet      = 1.0 / det;
      CmsElemInverse3((const PetscReal(*)[3])J, idet, Ji);
      wdet_k[q] = tab->wk[q] * det;
      /* g_a = J^{-T} grad_xi N_a, stored with and without the weight w det J */
      for (PetscInt a = 0; a < nen; a++) {
        const PetscReal d0 = tab->dNk[q][0][a], d1 = tab->dNk[q][1][a], d2 = tab->dNk[q][2][a];
        for (PetscInt k = 0; k < 3; k++) {
          G[a][q][k]  = d0 * Ji[0][k] + d1 * Ji[1][k] + d2 * Ji[2][k];
          Gw[a][q][k] = wdet_k[q] * G[a][q][k];
        }
      }
    }
    /* Node-pair blocks of B^T D B for isotropic D without forming B: with
         H_ij = sum_q w det J g_ai g_bj,   K_ab = lambda H + mu H^T + mu tr(H) I,
       i.e. lambda g_a g_b^T + mu (g_b g_a^T + (g_a . g_b) I) integrated. The nine sums of a
       block are accumulated together (register blocking). Upper blocks are computed and
       mirrored, so Ke is exactly symmetric and every entry is written. */
    for (PetscInt a = 0; a < nen; a++) {
      for (PetscInt b = a; b < nen; b++) {
        const PetscReal *ga = Gw[a][0], *gb = G[b][0];
        PetscReal        H[3][3] = {{0.0}}, tr;

        for (PetscInt q = 0; q < nq; q++, ga += 3, gb += 3) {
          H[0][0] += ga[0] * gb[0];
          H[0][1] += ga[0] * gb[1];
          H[0][2] += ga[0] * gb[2];
          H[1][0] += ga[1] * gb[0];
          H[1][1] += ga[1] * gb[1];
          H[1][2] += ga[1] * gb[2];
          H[2][0] += ga[2] * gb[0];
          H[2][1] += ga[2] * gb[1];
          H[2][2] += ga[2] * gb[2];
        }
        tr = mu * (H[0][0] + H[1][1] + H[2][2]);
        for (PetscInt i = 0; i < 3; i++)
          for (PetscInt j = (a == b ? i : 0); j < 3; j++) {
            const PetscReal k = lambda * H[i][j] + mu * H[j][i] + (i == j ? tr : 0.0);

            Ke[(3 * a + i) * ndof + 3 * b + j] = k;
            Ke[(3 * b + j) * ndof + 3 * a + i] = k;
          }
      }
    }
  }

  if (Me || volume) {
    const PetscInt nq  = tab->nm;
    PetscReal      vol = 0.0;

    if (Ke && tab->mass_on_stiff) {
      for (PetscInt q = 0; q < nq; q++) wdet_m[q] = wdet_k[q];
    } else {
      for (PetscInt q = 0; q < nq; q++) {
        PetscReal J[3][3], det = Jacobian(nen, x, tab->dNm[q], J);

        PetscCheck(det > det_min, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "inverted or degenerate %s element (det J = %g at mass quadrature point %" PetscInt_FMT ", threshold %g)", CmsElemTypeNames[type], (double)det, q, (double)det_min);
        wdet_m[q] = tab->wm[q] * det;
      }
    }
    for (PetscInt q = 0; q < nq; q++) vol += wdet_m[q];
    if (volume) *volume = vol;
    if (Me) {
      PetscReal Nw[NEN][NQ];

      /* M_ab = rho sum_q w det J N_a N_b, placed on the three component diagonals (M_ab I3) */
      PetscCall(PetscArrayzero(Me, ndof * ndof));
      for (PetscInt a = 0; a < nen; a++)
        for (PetscInt q = 0; q < nq; q++) Nw[a][q] = mat->rho * wdet_m[q] * tab->Nm[a][q];
      for (PetscInt a = 0; a < nen; a++)
        for (PetscInt b = a; b < nen; b++) {
          const PetscReal *na = Nw[a], *nb = tab->Nm[b];
          PetscReal        m  = 0.0;

          for (PetscInt q = 0; q < nq; q++) m += na[q] * nb[q];
          for (PetscInt i = 0; i < 3; i++) {
            Me[(3 * a + i) * ndof + 3 * b + i] = m;
            Me[(3 * b + i) * ndof + 3 * a + i] = m;
          }
        }
    }
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}
