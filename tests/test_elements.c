/* Unit tests of the solid element kernels (src/elements): quadrature exactness, shape
   functions in Gmsh node order, and for every element type on a reference, an affine
   (rotated, scaled, sheared, translated) and a distorted/curved element: symmetry, exactly six
   rigid-body zero modes, the constant-strain patch test (strain energy), volume, rigid-body
   translational and rotational kinetic energy of the consistent mass, error paths, and
   elements read from gmsh-generated meshes (tests/data/elements, made from the .geo files
   there with gmsh 4.8: `gmsh -3 [-order 2] X.geo -format msh22`).
   Options: -data_dir DIR (default $FLEXCMS_MESHES/../tests/data/elements). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <petscsys.h>
#include <petsctime.h>
#include <petscblaslapack.h>
#include "cms_element.h"
#include "../src/elements/cms_quadrature.h"

/* Named relative tolerances */
static const PetscReal quad_tol      = 1e-13; /* quadrature monomial moments */
static const PetscReal shape_tol     = 1e-13; /* Kronecker/partition of unity */
static const PetscReal fd_tol        = 1e-7;  /* shape derivatives vs central differences */
static const PetscReal sym_tol       = 1e-15; /* |K - K^T| / max |K| */
static const PetscReal entry_tol     = 1e-12; /* Ke, Me entries vs the textbook integrals (affine) */
static const PetscReal zero_rtol     = 1e-10; /* |lambda_i| / lambda_max, i < 6: rigid modes */
static const PetscReal nonzero_rtol  = 1e-6;  /* lambda_6 / lambda_max: no spurious mode */
static const PetscReal rigid_tol     = 1e-12; /* |K u_rigid| / (lambda_max |u_rigid|) */
static const PetscReal exact_tol     = 1e-12; /* volume, energy, inertia where exact */
static const PetscReal midpoint_tol  = 1e-10; /* straight gmsh edge nodes at edge midpoints (gmsh places them to ~1e-12) */
static const PetscReal curved_vtol   = 2e-4;  /* curved mesh volume vs the exact pi/4 */
static const PetscReal curved_ptol   = 1e-4;  /* patch-test energy on a curved tet10 (4-point rule) */

#include "cms_check.h"

#define NDOF CMS_ELEM_MAX_DOFS

/* Gmsh reference nodes, typed in independently from the Gmsh manual ("Node ordering") */
static const PetscReal gmsh_tet10[10][3] = {
  {0,   0,   0  },
  {1,   0,   0  },
  {0,   1,   0  },
  {0,   0,   1  },
  {0.5, 0,   0  },
  {0.5, 0.5, 0  },
  {0,   0.5, 0  },
  {0,   0,   0.5},
  {0,   0.5, 0.5},
  {0.5, 0,   0.5}
};
static const PetscReal gmsh_hex20[20][3] = {
  {-1, -1, -1},
  {1,  -1, -1},
  {1,  1,  -1},
  {-1, 1,  -1},
  {-1, -1, 1 },
  {1,  -1, 1 },
  {1,  1,  1 },
  {-1, 1,  1 },
  {0,  -1, -1},
  {-1, 0,  -1},
  {-1, -1, 0 },
  {1,  0,  -1},
  {1,  -1, 0 },
  {0,  1,  -1},
  {1,  1,  0 },
  {-1, 1,  0 },
  {0,  -1, 1 },
  {-1, 0,  1 },
  {1,  0,  1 },
  {0,  1,  1 }
};
static const PetscReal gmsh_wedge6[6][3] = {
  {0, 0, -1},
  {1, 0, -1},
  {0, 1, -1},
  {0, 0, 1 },
  {1, 0, 1 },
  {0, 1, 1 }
};
/* Gmsh edge vertex pairs of the second-order nodes (manual: tet edges 1-2 2-3 3-1 4-1 4-3 4-2;
   hex edges 1-2 1-4 1-5 2-3 2-6 3-4 3-7 4-8 5-6 5-8 6-7 7-8, 1-based) */
static const PetscInt gmsh_tet10_edges[6][2]  = {
  {0, 1},
  {1, 2},
  {2, 0},
  {3, 0},
  {3, 2},
  {3, 1}
};
static const PetscInt gmsh_hex20_edges[12][2] = {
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
/* Gmsh hex faces (manual: 1 4 3 2, 1 2 6 5, 1 5 8 4, 2 3 7 6, 3 4 8 7, 5 6 7 8), outward */
static const PetscInt gmsh_hex_faces[6][4] = {
  {0, 3, 2, 1},
  {0, 1, 5, 4},
  {0, 4, 7, 3},
  {1, 2, 6, 5},
  {2, 3, 7, 6},
  {4, 5, 6, 7}
};

static const PetscReal *RefNodes(CmsElemType t)
{
  switch (t) {
  case CMS_ELEM_TET4:
  case CMS_ELEM_TET10:
    return &gmsh_tet10[0][0];
  case CMS_ELEM_HEX8:
  case CMS_ELEM_HEX20:
    return &gmsh_hex20[0][0];
  default:
    return &gmsh_wedge6[0][0];
  }
}

/* Reference-domain moments: S0 = int 1, S1 = int xi, S2 = int xi xi^T */
static void RefMoments(CmsElemType t, PetscReal *S0, PetscReal S1[3], PetscReal S2[3][3])
{
  for (PetscInt i = 0; i < 3; i++)
    for (PetscInt j = 0; j < 3; j++) S2[i][j] = 0;
  if (t == CMS_ELEM_TET4 || t == CMS_ELEM_TET10) {
    *S0 = 1.0 / 6.0;
    for (PetscInt i = 0; i < 3; i++) {
      S1[i] = 1.0 / 24.0;
      for (PetscInt j = 0; j < 3; j++) S2[i][j] = i == j ? 1.0 / 60.0 : 1.0 / 120.0;
    }
  } else if (t == CMS_ELEM_HEX8 || t == CMS_ELEM_HEX20) {
    *S0 = 8.0;
    for (PetscInt i = 0; i < 3; i++) {
      S1[i]    = 0.0;
      S2[i][i] = 8.0 / 3.0;
    }
  } else { /* triangle x [-1,1] */
    *S0      = 1.0;
    S1[0]    = S1[1] = 1.0 / 3.0;
    S1[2]    = 0.0;
    S2[0][0] = S2[1][1] = 1.0 / 6.0;
    S2[0][1] = S2[1][0] = 1.0 / 12.0;
    S2[2][2]            = 1.0 / 3.0;
  }
}

/* Deterministic generator (fixed seed) */
static unsigned long long rng_state = 0x9E3779B97F4A7C15ULL;
static PetscReal          Uniform(PetscReal lo, PetscReal hi)
{
  rng_state ^= rng_state << 13;
  rng_state ^= rng_state >> 7;
  rng_state ^= rng_state << 17;
  return lo + (hi - lo) * (PetscReal)(rng_state >> 11) / 9007199254740992.0;
}

static PetscReal Det3(const PetscReal A[3][3])
{
  return A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) - A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) + A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
}

static PetscErrorCode Eigenvalues(PetscInt n, const PetscReal A[], PetscReal ev[])
{
  PetscReal    a[NDOF * NDOF], work[64 * NDOF];
  PetscBLASInt bn, lwork = 64 * NDOF, info;

  PetscFunctionBeginUser;
  PetscCall(PetscBLASIntCast(n, &bn));
  PetscCall(PetscArraycpy(a, A, n * n));
  LAPACKsyev_("N", "U", &bn, a, &bn, ev, work, &lwork, &info);
  PetscCheck(info == 0, PETSC_COMM_SELF, PETSC_ERR_LIB, "dsyev failed: info %d", (int)info);
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscReal Quadratic(PetscInt n, const PetscReal A[], const PetscReal u[], const PetscReal v[])
{
  PetscReal s = 0;
  for (PetscInt i = 0; i < n; i++)
    for (PetscInt j = 0; j < n; j++) s += u[i] * A[i * n + j] * v[j];
  return s;
}

/* ---------------------------------------------------------------- quadrature */
static PetscReal Factorial(PetscInt n)
{
  PetscReal f = 1;
  for (PetscInt i = 2; i <= n; i++) f *= i;
  return f;
}
static PetscReal LineMoment(PetscInt p) { return p % 2 ? 0.0 : 2.0 / (p + 1); }

static PetscErrorCode TestQuadrature(void)
{
  CmsQuadRule r;
  PetscReal   err_max = 0;

  PetscFunctionBeginUser;
  /* tetrahedron: int xi^p eta^q zeta^s = p! q! s! / (p+q+s+3)! */
  for (PetscInt deg = 1; deg <= 5; deg++) {
    PetscCall(CmsQuadTet(deg, &r));
    CHECK(r.degree >= deg, "tet rule for degree %d has degree %d", (int)deg, (int)r.degree);
    for (PetscInt q = 0; q < r.n; q++) CHECK(r.w[q] > 0 && r.xi[q][0] > 0 && r.xi[q][1] > 0 && r.xi[q][2] > 0 && r.xi[q][0] + r.xi[q][1] + r.xi[q][2] < 1, "tet rule degree %d: point %d not interior or weight not positive", (int)deg, (int)q);
    for (PetscInt p = 0; p <= r.degree; p++)
      for (PetscInt q = 0; p + q <= r.degree; q++)
        for (PetscInt s = 0; p + q + s <= r.degree; s++) {
          PetscReal ex = Factorial(p) * Factorial(q) * Factorial(s) / Factorial(p + q + s + 3), v = 0;
          for (PetscInt k = 0; k < r.n; k++) v += r.w[k] * PetscPowRealInt(r.xi[k][0], p) * PetscPowRealInt(r.xi[k][1], q) * PetscPowRealInt(r.xi[k][2], s);
          err_max = PetscMax(err_max, PetscAbsReal(v - ex) / ex);
          CHECK(PetscAbsReal(v - ex) <= quad_tol * ex, "tet rule %d points: moment (%d,%d,%d) = %.17g, exact %.17g", (int)r.n, (int)p, (int)q, (int)s, (double)v, (double)ex);
        }
  }
  /* triangle: int xi^p eta^q = p! q! / (p+q+2)! */
  for (PetscInt deg = 1; deg <= 2; deg++) {
    PetscCall(CmsQuadTriangle(deg, &r));
    for (PetscInt p = 0; p <= r.degree; p++)
      for (PetscInt q = 0; p + q <= r.degree; q++) {
        PetscReal ex = Factorial(p) * Factorial(q) / Factorial(p + q + 2), v = 0;
        for (PetscInt k = 0; k < r.n; k++) v += r.w[k] * PetscPowRealInt(r.xi[k][0], p) * PetscPowRealInt(r.xi[k][1], q);
        err_max = PetscMax(err_max, PetscAbsReal(v - ex) / ex);
        CHECK(PetscAbsReal(v - ex) <= quad_tol * ex, "triangle rule %d points: moment (%d,%d) = %.17g, exact %.17g", (int)r.n, (int)p, (int)q, (double)v, (double)ex);
      }
  }
  /* Gauss-Legendre on [-1, 1]: n points integrate x^p exactly for p <= 2n - 1, and x^{2n} not
     (the rule's degree is exactly 2n - 1); positive weights summing to 2; 5 points are refused */
  for (PetscInt n = 1; n <= 4; n++) {
    PetscReal x[4], w[4];
    PetscCall(CmsQuadGaussLegendre(n, x, w));
    for (PetscInt p = 0; p <= 2 * n; p++) {
      PetscReal v = 0, ex = LineMoment(p);
      for (PetscInt k = 0; k < n; k++) v += w[k] * PetscPowRealInt(x[k], p);
      if (p < 2 * n) CHECK(PetscAbsReal(v - ex) <= quad_tol * 2, "Gauss-Legendre %d points: moment %d = %.17g, exact %.17g", (int)n, (int)p, (double)v, (double)ex);
      else CHECK(PetscAbsReal(v - ex) > 1e-3 * ex, "Gauss-Legendre %d points: moment %d = %.17g is exact: not a %d-point Gauss rule", (int)n, (int)p, (double)v, (int)n);
    }
    for (PetscInt k = 0; k < n; k++) CHECK(w[k] > 0 && (k == 0 || x[k] > x[k - 1]), "Gauss-Legendre %d points: point %d not ascending or weight not positive", (int)n, (int)k);
  }
  {
    PetscReal      x[5], w[5];
    PetscErrorCode ierr;
    PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
    ierr = CmsQuadGaussLegendre(5, x, w);
    PetscCall(PetscPopErrorHandler());
    CHECK(ierr == PETSC_ERR_ARG_OUTOFRANGE, "Gauss-Legendre with 5 points: error %d, expected PETSC_ERR_ARG_OUTOFRANGE", (int)ierr);
  }
  /* hexahedron n^3 Gauss: per-direction degree 2n-1 */
  for (PetscInt n = 1; n <= 3; n++) {
    PetscCall(CmsQuadHex(n, &r));
    for (PetscInt p = 0; p <= 2 * n - 1; p++)
      for (PetscInt q = 0; q <= 2 * n - 1; q++)
        for (PetscInt s = 0; s <= 2 * n - 1; s++) {
          PetscReal ex = LineMoment(p) * LineMoment(q) * LineMoment(s), v = 0;
          for (PetscInt k = 0; k < r.n; k++) v += r.w[k] * PetscPowRealInt(r.xi[k][0], p) * PetscPowRealInt(r.xi[k][1], q) * PetscPowRealInt(r.xi[k][2], s);
          CHECK(PetscAbsReal(v - ex) <= quad_tol * 8, "hex rule %d^3: moment (%d,%d,%d) = %.17g, exact %.17g", (int)n, (int)p, (int)q, (int)s, (double)v, (double)ex);
        }
  }
  /* wedge: triangle degree 2 x 2-point Gauss: exact for xi^p eta^q (p+q <= 2) zeta^s (s <= 3) */
  PetscCall(CmsQuadWedge(2, 2, &r));
  for (PetscInt p = 0; p <= 2; p++)
    for (PetscInt q = 0; p + q <= 2; q++)
      for (PetscInt s = 0; s <= 3; s++) {
        PetscReal ex = Factorial(p) * Factorial(q) / Factorial(p + q + 2) * LineMoment(s), v = 0;
        for (PetscInt k = 0; k < r.n; k++) v += r.w[k] * PetscPowRealInt(r.xi[k][0], p) * PetscPowRealInt(r.xi[k][1], q) * PetscPowRealInt(r.xi[k][2], s);
        CHECK(PetscAbsReal(v - ex) <= quad_tol, "wedge rule: moment (%d,%d,%d) = %.17g, exact %.17g", (int)p, (int)q, (int)s, (double)v, (double)ex);
      }
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "quadrature: simplex moments exact to %.1e (relative)\n", (double)err_max));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* ---------------------------------------------------------------- Gmsh types, shapes */
static PetscErrorCode TestGmshTypes(void)
{
  const PetscInt    gt[5] = {4, 11, 5, 17, 6};
  const CmsElemType et[5] = {CMS_ELEM_TET4, CMS_ELEM_TET10, CMS_ELEM_HEX8, CMS_ELEM_HEX20, CMS_ELEM_WEDGE6};
  const PetscInt    nonsolid[6] = {1, 2, 3, 15, 12, 140};
  CmsElemType       t;
  PetscBool         s;
  PetscErrorCode    ierr;

  PetscFunctionBeginUser;
  for (PetscInt k = 0; k < 5; k++) {
    PetscCall(CmsElemTypeFromGmsh(gt[k], &t, &s));
    CHECK(s && t == et[k], "Gmsh type %d -> %d (solid %d)", (int)gt[k], (int)t, (int)s);
  }
  for (PetscInt k = 0; k < 6; k++) {
    PetscCall(CmsElemTypeFromGmsh(nonsolid[k], &t, &s));
    CHECK(!s, "Gmsh type %d reported as a supported solid", (int)nonsolid[k]);
  }
  PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
  ierr = CmsElemTypeFromGmsh(0, &t, &s);
  CHECK(ierr == PETSC_ERR_USER_INPUT, "Gmsh type 0 accepted");
  ierr = CmsElemTypeFromGmsh(141, &t, &s);
  CHECK(ierr == PETSC_ERR_USER_INPUT, "Gmsh type 141 accepted");
  PetscCall(PetscPopErrorHandler());
  CHECK(CmsElemNumNodes(CMS_ELEM_TET4) == 4 && CmsElemNumNodes(CMS_ELEM_TET10) == 10 && CmsElemNumNodes(CMS_ELEM_HEX8) == 8 && CmsElemNumNodes(CMS_ELEM_HEX20) == 20 && CmsElemNumNodes(CMS_ELEM_WEDGE6) == 6, "CmsElemNumNodes");
  CHECK(!strcmp(CmsElemTypeNames[CMS_ELEM_TET10], "tet10") && !strcmp(CmsElemTypeNames[CMS_ELEM_HEX20], "hex20") && !strcmp(CmsElemTypeNames[CMS_ELEM_WEDGE6], "wedge6"), "CmsElemTypeNames");
  /* the mid-edge nodes the vertex ordering uses: Gmsh's edges (the manual's table above) */
  for (PetscInt k = 0; k < 5; k++) {
    PetscInt first, nmid;
    const PetscInt(*ends)[2];
    PetscCall(CmsElemMidEdgeNodes(et[k], &first, &nmid, &ends));
    if (et[k] == CMS_ELEM_TET10 || et[k] == CMS_ELEM_HEX20) {
      const PetscInt(*gmsh)[2] = et[k] == CMS_ELEM_TET10 ? gmsh_tet10_edges : gmsh_hex20_edges;
      CHECK(first == (et[k] == CMS_ELEM_TET10 ? 4 : 8) && nmid == (et[k] == CMS_ELEM_TET10 ? 6 : 12), "%s: mid-edge nodes from %d, %d of them", CmsElemTypeNames[et[k]], (int)first, (int)nmid);
      for (PetscInt e = 0; e < nmid && first + nmid == CmsElemNumNodes(et[k]); e++) CHECK(ends[e][0] == gmsh[e][0] && ends[e][1] == gmsh[e][1], "%s: mid-edge node %d on edge %d-%d, Gmsh %d-%d", CmsElemTypeNames[et[k]], (int)(first + e), (int)ends[e][0], (int)ends[e][1], (int)gmsh[e][0], (int)gmsh[e][1]);
    } else CHECK(nmid == 0, "%s: %d mid-edge nodes reported", CmsElemTypeNames[et[k]], (int)nmid);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode TestShapes(CmsElemType t)
{
  const PetscInt   nen = CmsElemNumNodes(t);
  const PetscReal *ref = RefNodes(t), *lib;
  PetscReal        N[CMS_ELEM_MAX_NODES], dN[NDOF], Np[CMS_ELEM_MAX_NODES], Nm[CMS_ELEM_MAX_NODES], fd_err = 0;

  PetscFunctionBeginUser;
  PetscCall(CmsElemReferenceNodes(t, &lib));
  for (PetscInt k = 0; k < 3 * nen; k++) CHECK(lib[k] == ref[k], "%s: library reference node %d differs from Gmsh's", CmsElemTypeNames[t], (int)(k / 3));
  /* Kronecker property at the Gmsh reference nodes */
  for (PetscInt b = 0; b < nen; b++) {
    PetscCall(CmsElemShapeFunctions(t, &ref[3 * b], N, NULL));
    for (PetscInt a = 0; a < nen; a++) CHECK(PetscAbsReal(N[a] - (a == b)) < shape_tol, "%s: N_%d(node %d) = %g", CmsElemTypeNames[t], (int)a, (int)b, (double)N[a]);
  }
  /* partition of unity, linear completeness, derivatives vs central differences */
  for (PetscInt k = 0; k < 20; k++) {
    PetscReal xi[3], sum = 0, dsum[3] = {0, 0, 0}, x[3] = {0, 0, 0};
    if (t == CMS_ELEM_HEX8 || t == CMS_ELEM_HEX20) {
      for (PetscInt j = 0; j < 3; j++) xi[j] = Uniform(-1, 1);
    } else {
      xi[0] = Uniform(0, 0.5);
      xi[1] = Uniform(0, 0.5);
      xi[2] = t == CMS_ELEM_WEDGE6 ? Uniform(-1, 1) : Uniform(0, 1 - xi[0] - xi[1]);
    }
    PetscCall(CmsElemShapeFunctions(t, xi, N, dN));
    for (PetscInt a = 0; a < nen; a++) {
      sum += N[a];
      for (PetscInt j = 0; j < 3; j++) {
        dsum[j] += dN[3 * a + j];
        x[j] += N[a] * ref[3 * a + j];
      }
    }
    CHECK(PetscAbsReal(sum - 1) < shape_tol && PetscAbsReal(dsum[0]) + PetscAbsReal(dsum[1]) + PetscAbsReal(dsum[2]) < 10 * shape_tol, "%s: partition of unity", CmsElemTypeNames[t]);
    for (PetscInt j = 0; j < 3; j++) CHECK(PetscAbsReal(x[j] - xi[j]) < shape_tol, "%s: sum N_a xi_a != xi", CmsElemTypeNames[t]);
    for (PetscInt j = 0; j < 3; j++) {
      const PetscReal h = 1e-6;
      PetscReal       xp[3] = {xi[0], xi[1], xi[2]}, xm[3] = {xi[0], xi[1], xi[2]};
      xp[j] += h;
      xm[j] -= h;
      PetscCall(CmsElemShapeFunctions(t, xp, Np, NULL));
      PetscCall(CmsElemShapeFunctions(t, xm, Nm, NULL));
      for (PetscInt a = 0; a < nen; a++) fd_err = PetscMax(fd_err, PetscAbsReal((Np[a] - Nm[a]) / (2 * h) - dN[3 * a + j]));
    }
  }
  CHECK(fd_err < fd_tol, "%s: shape derivatives differ from finite differences by %g", CmsElemTypeNames[t], (double)fd_err);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* ---------------------------------------------------------------- element checks */
typedef struct {
  PetscReal zero_ratio, gap_ratio, rigid_res, patch_err, mass_err, entry_err;
  PetscInt  ncases;
} Stats;
static Stats stats[CMS_ELEM_NTYPES];

/* Independent product rule on the reference domain: 5-point Gauss per direction (exact to
   degree 9), Duffy-collapsed on the simplices; exact for every polynomial integrand here. */
#define NFINE 125
static void FinePoints(CmsElemType t, PetscReal xi[NFINE][3], PetscReal wt[NFINE])
{
  PetscReal g[5], w[5];
  PetscInt  n = 0;

  g[0] = 0;
  g[1] = PetscSqrtReal(5 - 2 * PetscSqrtReal(10.0 / 7.0)) / 3;
  g[2] = -g[1];
  g[3] = PetscSqrtReal(5 + 2 * PetscSqrtReal(10.0 / 7.0)) / 3;
  g[4] = -g[3];
  w[0] = 128.0 / 225;
  w[1] = w[2] = (322 + 13 * PetscSqrtReal(70.0)) / 900;
  w[3] = w[4] = (322 - 13 * PetscSqrtReal(70.0)) / 900;
  for (PetscInt i = 0; i < 5; i++)
    for (PetscInt j = 0; j < 5; j++)
      for (PetscInt k = 0; k < 5; k++, n++) {
        wt[n] = w[i] * w[j] * w[k];
        if (t == CMS_ELEM_HEX8 || t == CMS_ELEM_HEX20) {
          xi[n][0] = g[i];
          xi[n][1] = g[j];
          xi[n][2] = g[k];
        } else {
          const PetscReal u = 0.5 * (1 + g[i]), v = 0.5 * (1 + g[j]), s = 0.5 * (1 + g[k]);
          xi[n][0] = u;
          xi[n][1] = v * (1 - u);
          if (t == CMS_ELEM_WEDGE6) {
            xi[n][2] = g[k];
            wt[n] *= 0.25 * (1 - u);
          } else {
            xi[n][2] = s * (1 - u) * (1 - v);
            wt[n] *= 0.125 * (1 - u) * (1 - u) * (1 - v);
          }
        }
      }
}

/* Isoparametric map at xi: X = x(xi), J = dx/dxi, N, dN; returns det J */
static PetscErrorCode MapPoint(CmsElemType t, const PetscReal x[], const PetscReal xi[3], PetscReal X[3], PetscReal J[3][3], PetscReal N[], PetscReal dN[], PetscReal *det)
{
  const PetscInt nen = CmsElemNumNodes(t);

  PetscFunctionBeginUser;
  PetscCall(CmsElemShapeFunctions(t, xi, N, dN));
  for (PetscInt r = 0; r < 3; r++) {
    X[r] = 0;
    for (PetscInt c = 0; c < 3; c++) J[r][c] = 0;
  }
  for (PetscInt a = 0; a < nen; a++)
    for (PetscInt r = 0; r < 3; r++) {
      X[r] += N[a] * x[3 * a + r];
      for (PetscInt c = 0; c < 3; c++) J[r][c] += x[3 * a + r] * dN[3 * a + c];
    }
  *det = Det3(J);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Volume and second moment S = int x x^T dV of the isoparametric element by the fine rule */
static PetscErrorCode FineMoments(CmsElemType t, const PetscReal x[], PetscReal *vol, PetscReal S[3][3])
{
  PetscReal xi[NFINE][3], wt[NFINE], N[CMS_ELEM_MAX_NODES], dN[NDOF], X[3], J[3][3], det;

  PetscFunctionBeginUser;
  FinePoints(t, xi, wt);
  *vol = 0;
  for (PetscInt i = 0; i < 3; i++)
    for (PetscInt j = 0; j < 3; j++) S[i][j] = 0;
  for (PetscInt p = 0; p < NFINE; p++) {
    PetscCall(MapPoint(t, x, xi[p], X, J, N, dN, &det));
    *vol += wt[p] * det;
    for (PetscInt r = 0; r < 3; r++)
      for (PetscInt c = 0; c < 3; c++) S[r][c] += wt[p] * det * X[r] * X[c];
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Textbook K = int B^T D B dV (explicit 6 x 3n B, Voigt D) and M = int rho N^T N dV by the
   fine rule: an independent implementation, exact for affine elements */
static PetscErrorCode FineMatrices(CmsElemType t, const PetscReal x[], const CmsMaterial *mat, PetscReal K[], PetscReal M[])
{
  const PetscInt  nen = CmsElemNumNodes(t), n = 3 * nen;
  const PetscReal lam = mat->E * mat->nu / ((1 + mat->nu) * (1 - 2 * mat->nu)), mu = mat->E / (2 * (1 + mat->nu));
  PetscReal       xi[NFINE][3], wt[NFINE], N[CMS_ELEM_MAX_NODES], dN[NDOF], X[3], J[3][3], Ji[3][3], det, D[6][6] = {{0}}, B[6][NDOF], DB[6][NDOF];

  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < 3; i++) {
    for (PetscInt j = 0; j < 3; j++) D[i][j] = lam;
    D[i][i] += 2 * mu;
    D[3 + i][3 + i] = mu;
  }
  PetscCall(PetscArrayzero(K, n * n));
  PetscCall(PetscArrayzero(M, n * n));
  FinePoints(t, xi, wt);
  for (PetscInt p = 0; p < NFINE; p++) {
    PetscCall(MapPoint(t, x, xi[p], X, J, N, dN, &det));
    /* J^{-1} by cofactors */
    for (PetscInt r = 0; r < 3; r++)
      for (PetscInt c = 0; c < 3; c++) {
        const PetscInt r1 = (c + 1) % 3, r2 = (c + 2) % 3, c1 = (r + 1) % 3, c2 = (r + 2) % 3;
        Ji[r][c] = (J[r1][c1] * J[r2][c2] - J[r1][c2] * J[r2][c1]) / det;
      }
    PetscCall(PetscArrayzero(&B[0][0], 6 * NDOF));
    for (PetscInt a = 0; a < nen; a++) {
      PetscReal g[3];
      for (PetscInt k = 0; k < 3; k++) g[k] = dN[3 * a] * Ji[0][k] + dN[3 * a + 1] * Ji[1][k] + dN[3 * a + 2] * Ji[2][k];
      /* Voigt order xx, yy, zz, yz, xz, xy with engineering shear strains */
      B[0][3 * a] = g[0], B[1][3 * a + 1] = g[1], B[2][3 * a + 2] = g[2];
      B[3][3 * a + 1] = g[2], B[3][3 * a + 2] = g[1];
      B[4][3 * a + 0] = g[2], B[4][3 * a + 2] = g[0];
      B[5][3 * a + 0] = g[1], B[5][3 * a + 1] = g[0];
    }
    for (PetscInt r = 0; r < 6; r++)
      for (PetscInt c = 0; c < n; c++) {
        DB[r][c] = 0;
        for (PetscInt k = 0; k < 6; k++) DB[r][c] += D[r][k] * B[k][c];
      }
    for (PetscInt i = 0; i < n; i++)
      for (PetscInt j = 0; j < n; j++)
        for (PetscInt k = 0; k < 6; k++) K[i * n + j] += wt[p] * det * B[k][i] * DB[k][j];
    for (PetscInt a = 0; a < nen; a++)
      for (PetscInt b = 0; b < nen; b++)
        for (PetscInt i = 0; i < 3; i++) M[(3 * a + i) * n + 3 * b + i] += wt[p] * det * mat->rho * N[a] * N[b];
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Checks on one element. exact_vol/exact_S: independent volume and second moment (from the
   affine map or FineMoments); stiff_exact: the stiffness rule integrates this element's
   constant-strain energy exactly; mass_exact: the mass rule is exact (affine element). */
static PetscErrorCode CheckElement(const char *label, CmsElemType t, const PetscReal x[], PetscReal exact_vol, PetscReal exact_S[3][3], PetscBool stiff_exact, PetscBool mass_exact)
{
  const PetscInt    nen = CmsElemNumNodes(t), n = 3 * nen;
  const CmsMaterial mat = {210e3, 0.3, 7.85e-9}; /* steel in N, mm, t */
  const PetscReal   lam = mat.E * mat.nu / ((1 + mat.nu) * (1 - 2 * mat.nu)), mu = mat.E / (2 * (1 + mat.nu));
  PetscReal         K[NDOF * NDOF], M[NDOF * NDOF], K2[NDOF * NDOF], M2[NDOF * NDOF], ev[NDOF], vol, vol2, kmax = 0, mmax = 0, asym = 0, masym = 0;
  PetscReal         u[NDOF], Ku[NDOF], kev_max, entry_err = 0, zero_ratio = 0, gap, rigid_res = 0, patch_err = 0, mass_err = 0, msum = 0, cross = 0;
  Stats            *st = &stats[t];

  PetscFunctionBeginUser;
  PetscCall(CmsElemSolidMatrices(t, x, &mat, K, M, &vol));
  /* partial requests give the same numbers */
  PetscCall(CmsElemSolidMatrices(t, x, &mat, K2, NULL, NULL));
  PetscCall(CmsElemSolidMatrices(t, x, &mat, NULL, M2, &vol2));
  for (PetscInt k = 0; k < n * n; k++) CHECK(K2[k] == K[k] && M2[k] == M[k], "%s %s: partial request differs at %d", CmsElemTypeNames[t], label, (int)k);
  CHECK(vol2 == vol, "%s %s: volume of partial request differs", CmsElemTypeNames[t], label);

  /* affine elements: every entry equals the independent textbook B^T D B / N^T N integral */
  /* (distorted elements: the difference is the quadrature error, printed for information) */
  {
    PetscReal kd = 0, md = 0;
    PetscCall(FineMatrices(t, x, &mat, K2, M2));
    for (PetscInt k = 0; k < n * n; k++) {
      kd = PetscMax(kd, PetscAbsReal(K[k] - K2[k]));
      md = PetscMax(md, PetscAbsReal(M[k] - M2[k]));
    }
    entry_err = PetscMax(kd / K2[0], md / M2[0]);
    if (mass_exact && stiff_exact) CHECK(entry_err < entry_tol, "%s %s: Ke/Me differ from the textbook integrals by %g / %g (relative)", CmsElemTypeNames[t], label, (double)(kd / K2[0]), (double)(md / M2[0]));
  }

  /* symmetry */
  for (PetscInt i = 0; i < n; i++)
    for (PetscInt j = 0; j < n; j++) {
      kmax  = PetscMax(kmax, PetscAbsReal(K[i * n + j]));
      mmax  = PetscMax(mmax, PetscAbsReal(M[i * n + j]));
      asym  = PetscMax(asym, PetscAbsReal(K[i * n + j] - K[j * n + i]));
      masym = PetscMax(masym, PetscAbsReal(M[i * n + j] - M[j * n + i]));
    }
  CHECK(asym <= sym_tol * kmax && masym <= sym_tol * mmax, "%s %s: asymmetry K %g M %g", CmsElemTypeNames[t], label, (double)(asym / kmax), (double)(masym / mmax));

  /* spectrum: exactly 6 zero modes, all eigenvalues non-negative */
  PetscCall(Eigenvalues(n, K, ev));
  for (PetscInt i = 0; i < 6; i++) zero_ratio = PetscMax(zero_ratio, PetscAbsReal(ev[i]) / ev[n - 1]);
  gap = ev[6] / ev[n - 1];
  CHECK(zero_ratio < zero_rtol, "%s %s: 6 smallest |eigenvalues| up to %g lambda_max (want < %g)", CmsElemTypeNames[t], label, (double)zero_ratio, (double)zero_rtol);
  CHECK(gap > nonzero_rtol, "%s %s: 7th eigenvalue %g lambda_max: spurious zero-energy mode", CmsElemTypeNames[t], label, (double)gap);
  CHECK(ev[0] >= -zero_rtol * ev[n - 1], "%s %s: negative eigenvalue %g", CmsElemTypeNames[t], label, (double)ev[0]);
  kev_max = ev[n - 1];
  PetscCall(Eigenvalues(n, M, ev));
  CHECK(ev[0] > 0, "%s %s: consistent mass not positive definite (min eigenvalue %g)", CmsElemTypeNames[t], label, (double)ev[0]);

  /* rigid motions: translations e_r, rotations e_r x x */
  for (PetscInt r = 0; r < 6; r++) {
    PetscReal un = 0, kn = 0;
    for (PetscInt a = 0; a < nen; a++) {
      const PetscReal *xa = &x[3 * a];
      for (PetscInt i = 0; i < 3; i++) u[3 * a + i] = r < 3 ? (PetscReal)(i == r) : 0.0;
      if (r == 3) u[3 * a + 1] = -xa[2], u[3 * a + 2] = xa[1];
      if (r == 4) u[3 * a + 2] = -xa[0], u[3 * a + 0] = xa[2];
      if (r == 5) u[3 * a + 0] = -xa[1], u[3 * a + 1] = xa[0];
    }
    for (PetscInt i = 0; i < n; i++) {
      Ku[i] = 0;
      for (PetscInt j = 0; j < n; j++) Ku[i] += K[i * n + j] * u[j];
      un += u[i] * u[i];
      kn += Ku[i] * Ku[i];
    }
    rigid_res = PetscMax(rigid_res, PetscSqrtReal(kn / un) / kev_max);
  }
  CHECK(rigid_res < rigid_tol, "%s %s: |K u_rigid| / (lambda_max |u|) = %g", CmsElemTypeNames[t], label, (double)rigid_res);

  /* constant-strain patch test: u = (E_k + W) x + c for the 6 unit strains E_k plus a random
     rotation W and translation c; u_k^T K u_l = V eps_k : D : eps_l for all k, l */
  {
    PetscReal U[6][NDOF], W[3][3], c[3], eps[6][3][3];
    const PetscInt pi[6] = {0, 1, 2, 0, 1, 0}, pj[6] = {0, 1, 2, 1, 2, 2};
    const PetscReal vref = stiff_exact ? exact_vol : vol;

    for (PetscInt k = 0; k < 6; k++) {
      for (PetscInt i = 0; i < 3; i++)
        for (PetscInt j = 0; j < 3; j++) eps[k][i][j] = 0;
      eps[k][pi[k]][pj[k]] = eps[k][pj[k]][pi[k]] = 1e-3;
      W[0][0] = W[1][1] = W[2][2] = 0;
      W[0][1] = Uniform(-1e-3, 1e-3), W[0][2] = Uniform(-1e-3, 1e-3), W[1][2] = Uniform(-1e-3, 1e-3);
      W[1][0] = -W[0][1], W[2][0] = -W[0][2], W[2][1] = -W[1][2];
      for (PetscInt i = 0; i < 3; i++) c[i] = Uniform(-1e-3, 1e-3);
      for (PetscInt a = 0; a < nen; a++)
        for (PetscInt i = 0; i < 3; i++) {
          U[k][3 * a + i] = c[i];
          for (PetscInt j = 0; j < 3; j++) U[k][3 * a + i] += (eps[k][i][j] + W[i][j]) * x[3 * a + j];
        }
    }
    for (PetscInt k = 0; k < 6; k++)
      for (PetscInt l = 0; l < 6; l++) {
        /* eps_k : D : eps_l = lambda tr(eps_k) tr(eps_l) + 2 mu eps_k : eps_l */
        PetscReal trk = eps[k][0][0] + eps[k][1][1] + eps[k][2][2], trl = eps[l][0][0] + eps[l][1][1] + eps[l][2][2], dd = 0, e, ex;
        for (PetscInt i = 0; i < 3; i++)
          for (PetscInt j = 0; j < 3; j++) dd += eps[k][i][j] * eps[l][i][j];
        ex        = vref * (lam * trk * trl + 2 * mu * dd);
        e         = Quadratic(n, K, U[k], U[l]);
        patch_err = PetscMax(patch_err, PetscAbsReal(e - ex) / (vref * 2 * mu * 1e-6));
      }
    CHECK(patch_err < (stiff_exact ? exact_tol * 10 : curved_ptol), "%s %s: constant-strain energy off by %g (relative)", CmsElemTypeNames[t], label, (double)patch_err);
  }

  /* volume */
  CHECK(PetscAbsReal(vol - exact_vol) <= exact_tol * exact_vol, "%s %s: volume %.17g, exact %.17g", CmsElemTypeNames[t], label, (double)vol, (double)exact_vol);

  /* mass: rigid translation gives rho V, components uncoupled; rigid rotation gives the
     moment of inertia rho (tr(S) I - S) */
  for (PetscInt a = 0; a < nen; a++)
    for (PetscInt b = 0; b < nen; b++) {
      msum += M[(3 * a) * n + 3 * b];
      for (PetscInt i = 0; i < 3; i++)
        for (PetscInt j = 0; j < 3; j++)
          if (i != j) cross = PetscMax(cross, PetscAbsReal(M[(3 * a + i) * n + 3 * b + j]));
    }
  CHECK(PetscAbsReal(msum - mat.rho * exact_vol) <= exact_tol * mat.rho * exact_vol, "%s %s: translational mass %.17g, rho V %.17g", CmsElemTypeNames[t], label, (double)msum, (double)(mat.rho * exact_vol));
  CHECK(cross == 0, "%s %s: mass couples components", CmsElemTypeNames[t], label);
  if (mass_exact) {
    for (PetscInt r = 0; r < 4; r++) {
      PetscReal om[3], I3, tr = exact_S[0][0] + exact_S[1][1] + exact_S[2][2], T;
      if (r < 3) om[0] = r == 0, om[1] = r == 1, om[2] = r == 2;
      else om[0] = Uniform(-1, 1), om[1] = Uniform(-1, 1), om[2] = Uniform(-1, 1);
      /* omega^T I omega = rho (tr S |omega|^2 - omega^T S omega) */
      I3 = tr * (om[0] * om[0] + om[1] * om[1] + om[2] * om[2]);
      for (PetscInt i = 0; i < 3; i++)
        for (PetscInt j = 0; j < 3; j++) I3 -= om[i] * exact_S[i][j] * om[j];
      I3 *= mat.rho;
      for (PetscInt a = 0; a < nen; a++) {
        const PetscReal *xa = &x[3 * a];
        u[3 * a + 0]        = om[1] * xa[2] - om[2] * xa[1];
        u[3 * a + 1]        = om[2] * xa[0] - om[0] * xa[2];
        u[3 * a + 2]        = om[0] * xa[1] - om[1] * xa[0];
      }
      T        = Quadratic(n, M, u, u);
      mass_err = PetscMax(mass_err, PetscAbsReal(T - I3) / I3);
    }
    CHECK(mass_err < exact_tol, "%s %s: rotational kinetic energy off by %g (relative)", CmsElemTypeNames[t], label, (double)mass_err);
  }
  st->zero_ratio = PetscMax(st->zero_ratio, zero_ratio);
  st->gap_ratio  = st->ncases ? PetscMin(st->gap_ratio, gap) : gap;
  st->rigid_res  = PetscMax(st->rigid_res, rigid_res);
  st->patch_err  = stiff_exact ? PetscMax(st->patch_err, patch_err) : st->patch_err;
  st->mass_err   = PetscMax(st->mass_err, mass_err);
  if (mass_exact && stiff_exact) st->entry_err = PetscMax(st->entry_err, entry_err);
  st->ncases++;
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "  %-6s %-9s V %-12.6g zero %.1e  7th %.1e  rigid %.1e  patch %.1e%s  inertia %.1e%s  entries %.1e%s\n", CmsElemTypeNames[t], label, (double)vol, (double)zero_ratio, (double)gap, (double)rigid_res, (double)patch_err, stiff_exact ? "" : " (inexact rule)", (double)mass_err, mass_exact ? "" : " (not checked)", (double)entry_err, mass_exact && stiff_exact ? "" : " (quadrature error)"));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Reference, affine and distorted elements of one type */
static PetscErrorCode TestElementType(CmsElemType t)
{
  const PetscInt   nen = CmsElemNumNodes(t);
  const PetscReal *ref = RefNodes(t);
  PetscReal        x[NDOF], F[3][3], R[3][3], A[3][3], c[3], S0, S1[3], S2[3][3], S[3][3], q[4], qn = 0, s, detF, vol;

  PetscFunctionBeginUser;
  /* (a) reference element */
  RefMoments(t, &S0, S1, S2);
  PetscCall(CheckElement("reference", t, ref, S0, S2, PETSC_TRUE, PETSC_TRUE));

  /* (b) x = F xi + c, F = s R A: random rotation R (unit quaternion), scale s, mild shear A */
  for (PetscInt i = 0; i < 4; i++) {
    q[i] = Uniform(-1, 1);
    qn += q[i] * q[i];
  }
  for (PetscInt i = 0; i < 4; i++) q[i] /= PetscSqrtReal(qn);
  R[0][0] = 1 - 2 * (q[2] * q[2] + q[3] * q[3]), R[0][1] = 2 * (q[1] * q[2] - q[0] * q[3]), R[0][2] = 2 * (q[1] * q[3] + q[0] * q[2]);
  R[1][0] = 2 * (q[1] * q[2] + q[0] * q[3]), R[1][1] = 1 - 2 * (q[1] * q[1] + q[3] * q[3]), R[1][2] = 2 * (q[2] * q[3] - q[0] * q[1]);
  R[2][0] = 2 * (q[1] * q[3] - q[0] * q[2]), R[2][1] = 2 * (q[2] * q[3] + q[0] * q[1]), R[2][2] = 1 - 2 * (q[1] * q[1] + q[2] * q[2]);
  s = Uniform(0.3, 3.0);
  for (PetscInt i = 0; i < 3; i++) {
    c[i] = Uniform(-10, 10);
    for (PetscInt j = 0; j < 3; j++) A[i][j] = (i == j) + Uniform(-0.2, 0.2);
  }
  for (PetscInt i = 0; i < 3; i++)
    for (PetscInt j = 0; j < 3; j++) {
      F[i][j] = 0;
      for (PetscInt k = 0; k < 3; k++) F[i][j] += s * R[i][k] * A[k][j];
    }
  detF = Det3(F);
  PetscCheck(detF > 0, PETSC_COMM_SELF, PETSC_ERR_PLIB, "test set-up: det F = %g", (double)detF);
  for (PetscInt a = 0; a < nen; a++)
    for (PetscInt i = 0; i < 3; i++) {
      x[3 * a + i] = c[i];
      for (PetscInt j = 0; j < 3; j++) x[3 * a + i] += F[i][j] * ref[3 * a + j];
    }
  /* int x x^T dV = det F (F S2 F^T + F S1 c^T + c (F S1)^T + S0 c c^T) */
  {
    PetscReal FS1[3];
    for (PetscInt i = 0; i < 3; i++) {
      FS1[i] = 0;
      for (PetscInt k = 0; k < 3; k++) FS1[i] += F[i][k] * S1[k];
    }
    for (PetscInt i = 0; i < 3; i++)
      for (PetscInt j = 0; j < 3; j++) {
        PetscReal v = 0;
        for (PetscInt k = 0; k < 3; k++)
          for (PetscInt l = 0; l < 3; l++) v += F[i][k] * S2[k][l] * F[j][l];
        S[i][j] = detF * (v + FS1[i] * c[j] + c[i] * FS1[j] + S0 * c[i] * c[j]);
      }
  }
  PetscCall(CheckElement("affine", t, x, detF * S0, S, PETSC_TRUE, PETSC_TRUE));

  /* (c) distorted: every node moved by up to 5% of the scale (curved edges for tet10/hex20);
     the volume is compared with an independent fine quadrature of det J */
  for (PetscInt k = 0; k < 3 * nen; k++) x[k] += 0.05 * s * Uniform(-1, 1);
  PetscCall(FineMoments(t, x, &vol, S));
  PetscCall(CheckElement("distorted", t, x, vol, S, (PetscBool)(t != CMS_ELEM_TET10), (PetscBool)(t == CMS_ELEM_TET4)));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* ---------------------------------------------------------------- error paths */
static PetscErrorCode ExpectError(const char *what, PetscErrorCode ierr, const char *needle)
{
  const char *text;
  char       *specific = NULL;

  PetscFunctionBeginUser;
  CHECK(ierr == PETSC_ERR_USER_INPUT, "%s: error code %d, expected PETSC_ERR_USER_INPUT", what, (int)ierr);
  if (ierr) {
    PetscCall(PetscErrorMessage(ierr, &text, &specific));
    CHECK(specific && strstr(specific, needle), "%s: message \"%s\" lacks \"%s\"", what, specific ? specific : "", needle);
    PetscCall(PetscPrintf(PETSC_COMM_SELF, "  %-24s -> %s\n", what, specific ? specific : ""));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode TestErrors(void)
{
  const CmsMaterial steel = {210e3, 0.3, 7.85e-9};
  PetscReal         K[NDOF * NDOF], M[NDOF * NDOF], x[NDOF], vol;
  PetscErrorCode    ierr;

  PetscFunctionBeginUser;
  PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
  /* inverted tet4: two vertices swapped */
  PetscCall(PetscArraycpy(x, &gmsh_tet10[0][0], 12));
  for (PetscInt i = 0; i < 3; i++) {
    PetscReal tmp = x[3 + i];
    x[3 + i]      = x[6 + i];
    x[6 + i]      = tmp;
  }
  ierr = CmsElemSolidMatrices(CMS_ELEM_TET4, x, &steel, K, M, &vol);
  PetscCall(ExpectError("inverted tet4", ierr, "inverted or degenerate tet4 element (det J = "));
  /* inverted hex20: mirrored through z = 0 */
  PetscCall(PetscArraycpy(x, &gmsh_hex20[0][0], 60));
  for (PetscInt a = 0; a < 20; a++) x[3 * a + 2] = -x[3 * a + 2];
  ierr = CmsElemSolidMatrices(CMS_ELEM_HEX20, x, &steel, K, NULL, NULL);
  PetscCall(ExpectError("mirrored hex20", ierr, "inverted or degenerate hex20 element (det J = "));
  /* tet10 with one edge node pulled far outside: det J < 0 near a vertex (mass points only) */
  PetscCall(PetscArraycpy(x, &gmsh_tet10[0][0], 30));
  x[3 * 4 + 0] = 1.2; /* dx/dxi = 3.8 - 5.6 xi < 0 for xi > 0.68 along edge 0-1 */
  ierr         = CmsElemSolidMatrices(CMS_ELEM_TET10, x, &steel, NULL, M, NULL);
  PetscCall(ExpectError("folded tet10", ierr, "inverted or degenerate tet10 element (det J = "));
  /* flat wedge: all nodes in one plane */
  PetscCall(PetscArraycpy(x, &gmsh_wedge6[0][0], 18));
  for (PetscInt a = 0; a < 6; a++) x[3 * a + 2] = 0.0;
  ierr = CmsElemSolidMatrices(CMS_ELEM_WEDGE6, x, &steel, K, M, &vol);
  PetscCall(ExpectError("flat wedge6", ierr, "inverted or degenerate wedge6 element (det J = "));
  /* collapsed hex8 (top face on the bottom face) */
  PetscCall(PetscArraycpy(x, &gmsh_hex20[0][0], 24));
  for (PetscInt a = 4; a < 8; a++) x[3 * a + 2] = -1.0 + 1e-14;
  ierr = CmsElemSolidMatrices(CMS_ELEM_HEX8, x, &steel, K, M, &vol);
  PetscCall(ExpectError("collapsed hex8", ierr, "inverted or degenerate hex8 element (det J = "));
  /* materials */
  PetscCall(PetscArraycpy(x, &gmsh_tet10[0][0], 12));
  {
    const CmsMaterial bad[4]  = {
      {210e3, 0.5,  7.85e-9 },
      {210e3, -1.0, 7.85e-9 },
      {0.0,   0.3,  7.85e-9 },
      {210e3, 0.3,  -7.85e-9}
    };
    const char *needle[4] = {"Poisson ratio nu = 0.5", "Poisson ratio nu = -1", "Young's modulus E = 0", "density rho = -7.85e-09"};
    for (PetscInt k = 0; k < 4; k++) {
      ierr = CmsElemSolidMatrices(CMS_ELEM_TET4, x, &bad[k], K, M, &vol);
      PetscCall(ExpectError("bad material", ierr, needle[k]));
    }
  }
  PetscCall(PetscPopErrorHandler());
  /* a tiny but valid element (1e-6 units) is not degenerate: the threshold is relative */
  for (PetscInt a = 0; a < 4; a++)
    for (PetscInt i = 0; i < 3; i++) x[3 * a + i] = 1e-6 * gmsh_tet10[a][i];
  PetscCall(CmsElemSolidMatrices(CMS_ELEM_TET4, x, &steel, K, M, &vol));
  CHECK(PetscAbsReal(vol - 1e-18 / 6) < 1e-12 * 1e-18, "tiny tet4 volume %g", (double)vol);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* ---------------------------------------------------------------- gmsh meshes */
typedef struct {
  PetscInt     nnodes, maxid, *index; /* index[gmsh node id] -> row of xyz, -1 when absent */
  PetscReal   *xyz;
  PetscInt     nelems;
  CmsElemType *type;
  PetscInt    *conn; /* [nelems][CMS_ELEM_MAX_NODES] rows of xyz */
} MiniMesh;

/* Tiny reader of ASCII MSH 2.2 (nodes and the supported solid elements only) */
static PetscErrorCode MiniMeshRead(const char path[], MiniMesh *m)
{
  FILE *fp;
  char  line[4096];

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(m, sizeof(*m)));
  fp = fopen(path, "r");
  PetscCheck(fp, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot open %s", path);
  while (fgets(line, sizeof(line), fp)) {
    if (!strncmp(line, "$Nodes", 6)) {
      long n;
      PetscCheck(fscanf(fp, "%ld", &n) == 1, PETSC_COMM_SELF, PETSC_ERR_FILE_READ, "%s: bad $Nodes", path);
      m->nnodes = (PetscInt)n;
      PetscCall(PetscMalloc1(3 * n, &m->xyz));
      {
        long      *ids;
        PetscCall(PetscMalloc1(n, &ids));
        for (long i = 0; i < n; i++) {
          double xx, yy, zz;
          PetscCheck(fscanf(fp, "%ld %lf %lf %lf", &ids[i], &xx, &yy, &zz) == 4, PETSC_COMM_SELF, PETSC_ERR_FILE_READ, "%s: bad node line %ld", path, i);
          m->xyz[3 * i] = xx, m->xyz[3 * i + 1] = yy, m->xyz[3 * i + 2] = zz;
          m->maxid = PetscMax(m->maxid, (PetscInt)ids[i]);
        }
        PetscCall(PetscMalloc1(m->maxid + 1, &m->index));
        for (PetscInt i = 0; i <= m->maxid; i++) m->index[i] = -1;
        for (long i = 0; i < n; i++) m->index[ids[i]] = (PetscInt)i;
        PetscCall(PetscFree(ids));
      }
    } else if (!strncmp(line, "$Elements", 9)) {
      long n;
      PetscCheck(m->index, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: $Elements before $Nodes", path);
      PetscCheck(fscanf(fp, "%ld", &n) == 1, PETSC_COMM_SELF, PETSC_ERR_FILE_READ, "%s: bad $Elements", path);
      PetscCall(PetscMalloc1(n, &m->type));
      PetscCall(PetscMalloc1(n * CMS_ELEM_MAX_NODES, &m->conn));
      for (long e = 0; e < n; e++) {
        long        id, gt, ntags, tag, node;
        CmsElemType t;
        PetscBool   solid;
        PetscCheck(fscanf(fp, "%ld %ld %ld", &id, &gt, &ntags) == 3, PETSC_COMM_SELF, PETSC_ERR_FILE_READ, "%s: bad element %ld", path, e);
        for (long k = 0; k < ntags; k++) PetscCheck(fscanf(fp, "%ld", &tag) == 1, PETSC_COMM_SELF, PETSC_ERR_FILE_READ, "%s: bad element tags", path);
        PetscCall(CmsElemTypeFromGmsh((PetscInt)gt, &t, &solid));
        if (!solid) {
          PetscCheck(fgets(line, sizeof(line), fp), PETSC_COMM_SELF, PETSC_ERR_FILE_READ, "%s: truncated", path);
          continue;
        }
        for (PetscInt a = 0; a < CmsElemNumNodes(t); a++) {
          PetscCheck(fscanf(fp, "%ld", &node) == 1 && node >= 0 && node <= m->maxid && m->index[node] >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_READ, "%s: bad node of element %ld", path, id);
          m->conn[m->nelems * CMS_ELEM_MAX_NODES + a] = m->index[node];
        }
        m->type[m->nelems++] = t;
      }
    }
  }
  fclose(fp);
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode MiniMeshDestroy(MiniMesh *m)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree(m->xyz));
  PetscCall(PetscFree(m->index));
  PetscCall(PetscFree(m->type));
  PetscCall(PetscFree(m->conn));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Volume of a hexahedron bounded by bilinear faces, V = 1/3 sum_faces int x . (x_u x x_v) du dv
   (2x2 Gauss is exact), from its 8 vertices in Gmsh order */
static PetscReal HexFaceVolume(const PetscReal v[8][3])
{
  const PetscReal g[2] = {0.5 - 0.5 / PetscSqrtReal(3.0), 0.5 + 0.5 / PetscSqrtReal(3.0)};
  PetscReal       V    = 0;

  for (PetscInt f = 0; f < 6; f++)
    for (PetscInt i = 0; i < 2; i++)
      for (PetscInt j = 0; j < 2; j++) {
        const PetscReal  u = g[i], w = g[j];
        const PetscReal *p0 = v[gmsh_hex_faces[f][0]], *p1 = v[gmsh_hex_faces[f][1]], *p2 = v[gmsh_hex_faces[f][2]], *p3 = v[gmsh_hex_faces[f][3]];
        PetscReal        X[3], Xu[3], Xw[3];
        for (PetscInt k = 0; k < 3; k++) {
          X[k]  = (1 - u) * (1 - w) * p0[k] + u * (1 - w) * p1[k] + u * w * p2[k] + (1 - u) * w * p3[k];
          Xu[k] = (1 - w) * (p1[k] - p0[k]) + w * (p2[k] - p3[k]);
          Xw[k] = (1 - u) * (p3[k] - p0[k]) + u * (p2[k] - p1[k]);
        }
        V += 0.25 / 3.0 * (X[0] * (Xu[1] * Xw[2] - Xu[2] * Xw[1]) + X[1] * (Xu[2] * Xw[0] - Xu[0] * Xw[2]) + X[2] * (Xu[0] * Xw[1] - Xu[1] * Xw[0]));
      }
  return V;
}

/* Every element of a gmsh mesh: positive volume, 6 zero modes, rigid modes; straight meshes:
   edge nodes at the midpoints of their Gmsh edges; total volume against exact_vol */
static PetscErrorCode TestGmshMesh(const char dir[], const char file[], CmsElemType expect, PetscBool straight, PetscReal exact_vol, PetscReal vtol)
{
  const CmsMaterial mat = {1.0, 0.25, 1.0};
  char              path[PETSC_MAX_PATH_LEN];
  MiniMesh          m;
  PetscReal         K[NDOF * NDOF], ev[NDOF], vol, total = 0, zero_ratio = 0, gap = 1, mid_err = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/%s", dir, file));
  PetscCall(MiniMeshRead(path, &m));
  CHECK(m.nelems > 0, "%s: no solid element", file);
  for (PetscInt e = 0; e < m.nelems; e++) {
    const CmsElemType t = m.type[e];
    const PetscInt    nen = CmsElemNumNodes(t), n = 3 * nen;
    PetscReal         x[NDOF];

    CHECK(t == expect, "%s: element %d is %s, expected %s", file, (int)e, CmsElemTypeNames[t], CmsElemTypeNames[expect]);
    for (PetscInt a = 0; a < nen; a++)
      for (PetscInt i = 0; i < 3; i++) x[3 * a + i] = m.xyz[3 * m.conn[e * CMS_ELEM_MAX_NODES + a] + i];
    if (straight && (t == CMS_ELEM_TET10 || t == CMS_ELEM_HEX20)) {
      const PetscInt ne = t == CMS_ELEM_TET10 ? 6 : 12, nv = t == CMS_ELEM_TET10 ? 4 : 8;
      for (PetscInt k = 0; k < ne; k++) {
        const PetscInt *ed = t == CMS_ELEM_TET10 ? gmsh_tet10_edges[k] : gmsh_hex20_edges[k];
        for (PetscInt i = 0; i < 3; i++) mid_err = PetscMax(mid_err, PetscAbsReal(x[3 * (nv + k) + i] - 0.5 * (x[3 * ed[0] + i] + x[3 * ed[1] + i])));
      }
    }
    PetscCall(CmsElemSolidMatrices(t, x, &mat, K, NULL, &vol));
    CHECK(vol > 0, "%s: element %d volume %g", file, (int)e, (double)vol);
    total += vol;
    PetscCall(Eigenvalues(n, K, ev));
    for (PetscInt i = 0; i < 6; i++) zero_ratio = PetscMax(zero_ratio, PetscAbsReal(ev[i]) / ev[n - 1]);
    gap = PetscMin(gap, ev[6] / ev[n - 1]);
    CHECK(ev[0] >= -zero_rtol * ev[n - 1], "%s: element %d negative eigenvalue", file, (int)e);
  }
  CHECK(zero_ratio < zero_rtol && gap > nonzero_rtol, "%s: zero modes %g, 7th eigenvalue %g (relative)", file, (double)zero_ratio, (double)gap);
  CHECK(mid_err <= midpoint_tol, "%s: edge node off its Gmsh edge midpoint by %g: node order", file, (double)mid_err);
  CHECK(PetscAbsReal(total - exact_vol) <= vtol * exact_vol, "%s: volume %.15g, exact %.15g", file, (double)total, (double)exact_vol);
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "  %-18s %3d x %-6s V %.12g (exact %.12g, rel. err %.1e)  zero %.1e  7th %.1e  midpoints %.1e\n", file, (int)m.nelems, CmsElemTypeNames[expect], (double)total, (double)exact_vol, (double)(PetscAbsReal(total - exact_vol) / exact_vol), (double)zero_ratio, (double)gap, (double)mid_err));
  PetscCall(MiniMeshDestroy(&m));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The checks have teeth: the straight hex20 of hex20.msh read as if the file used the
   VTK/Abaqus edge order (0-1 1-2 2-3 3-0 4-5 5-6 6-7 7-4 0-4 1-5 2-6 3-7) is rejected or has
   a wrong volume. */
static PetscErrorCode TestMisordered(const char dir[], PetscReal exact_vol)
{
  const PetscInt    vtk_edges[12][2] = {
    {0, 1},
    {1, 2},
    {2, 3},
    {3, 0},
    {4, 5},
    {5, 6},
    {6, 7},
    {7, 4},
    {0, 4},
    {1, 5},
    {2, 6},
    {3, 7}
  };
  const CmsMaterial mat = {1.0, 0.25, 1.0};
  char              path[PETSC_MAX_PATH_LEN];
  MiniMesh          m;
  PetscReal         x[60], y[60], K[NDOF * NDOF], vol = 0;
  PetscErrorCode    ierr;

  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/hex20.msh", dir));
  PetscCall(MiniMeshRead(path, &m));
  for (PetscInt a = 0; a < 20; a++)
    for (PetscInt i = 0; i < 3; i++) x[3 * a + i] = m.xyz[3 * m.conn[a] + i];
  PetscCall(PetscArraycpy(y, x, 60));
  /* slot of Gmsh edge g receives the file's node at position 8 + k, k the VTK index of edge g */
  for (PetscInt g = 0; g < 12; g++)
    for (PetscInt k = 0; k < 12; k++)
      if ((vtk_edges[k][0] == gmsh_hex20_edges[g][0] && vtk_edges[k][1] == gmsh_hex20_edges[g][1]) || (vtk_edges[k][1] == gmsh_hex20_edges[g][0] && vtk_edges[k][0] == gmsh_hex20_edges[g][1]))
        for (PetscInt i = 0; i < 3; i++) y[3 * (8 + g) + i] = x[3 * (8 + k) + i];
  PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
  ierr = CmsElemSolidMatrices(CMS_ELEM_HEX20, y, &mat, K, NULL, &vol);
  PetscCall(PetscPopErrorHandler());
  CHECK(ierr || PetscAbsReal(vol - exact_vol) > 1e-3 * exact_vol, "hex20 in VTK edge order went undetected (volume %g)", (double)vol);
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "  hex20.msh read in VTK edge order: %s\n", ierr ? "rejected (inverted)" : "wrong volume"));
  PetscCall(MiniMeshDestroy(&m));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode TestGmsh(const char dir[])
{
  /* geometry of tests/data/elements/{tet,hex,wedge}.geo, typed in from the .geo files */
  const PetscReal tp[4][3] = {
    {0.1,  -0.2, 0.05},
    {1.3,  0.1,  -0.1},
    {0.2,  1.1,  0.15},
    {0.35, 0.25, 0.95}
  };
  const PetscReal hp[8][3] = {
    {0.0,  0.0,   0.0  },
    {1.2,  0.1,   -0.05},
    {1.3,  0.9,   0.1  },
    {-0.1, 1.0,   0.05 },
    {0.1,  -0.05, 0.8  },
    {1.1,  0.05,  0.9  },
    {1.25, 1.1,   1.0  },
    {0.05, 0.95,  0.85 }
  };
  const PetscReal wp[3][3] = {
    {0.0, 0.0, 0.0 },
    {1.1, 0.2, 0.1 },
    {0.3, 0.9, -0.1}
  };
  const PetscReal wd[3] = {0.1, 0.15, 0.8};
  PetscReal       T[3][3], W[3][3], vt, vh, vw;

  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < 3; i++) {
    T[i][0] = tp[1][i] - tp[0][i], T[i][1] = tp[2][i] - tp[0][i], T[i][2] = tp[3][i] - tp[0][i];
    W[i][0] = wp[1][i] - wp[0][i], W[i][1] = wp[2][i] - wp[0][i], W[i][2] = wd[i];
  }
  vt = PetscAbsReal(Det3(T)) / 6;
  vh = HexFaceVolume(hp);
  vw = PetscAbsReal(Det3(W)) / 2;
  CHECK(PetscAbsReal(HexFaceVolume(gmsh_hex20) - 8) < 1e-14, "hex face-volume formula on the reference cube");
  PetscCall(TestGmshMesh(dir, "tet4.msh", CMS_ELEM_TET4, PETSC_TRUE, vt, exact_tol));
  PetscCall(TestGmshMesh(dir, "tet10.msh", CMS_ELEM_TET10, PETSC_TRUE, vt, exact_tol));
  PetscCall(TestGmshMesh(dir, "hex8.msh", CMS_ELEM_HEX8, PETSC_TRUE, vh, exact_tol));
  PetscCall(TestGmshMesh(dir, "hex20.msh", CMS_ELEM_HEX20, PETSC_TRUE, vh, exact_tol));
  PetscCall(TestGmshMesh(dir, "wedge6.msh", CMS_ELEM_WEDGE6, PETSC_TRUE, vw, exact_tol));
  PetscCall(TestMisordered(dir, vh));
  /* curved second-order elements of an annular sector, exact volume pi/4 */
  PetscCall(TestGmshMesh(dir, "curved_tet10.msh", CMS_ELEM_TET10, PETSC_FALSE, PETSC_PI / 4, curved_vtol));
  PetscCall(TestGmshMesh(dir, "curved_hex20.msh", CMS_ELEM_HEX20, PETSC_FALSE, PETSC_PI / 4, curved_vtol));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* ---------------------------------------------------------------- timing (information only) */
static PetscErrorCode Timing(CmsElemType t)
{
  const PetscInt    nen = CmsElemNumNodes(t), ncalls = 20000;
  const CmsMaterial mat = {1.0, 0.3, 1.0};
  PetscReal         K[NDOF * NDOF], M[NDOF * NDOF], x[NDOF], vol, sink = 0;
  PetscLogDouble    t0, t1;

  PetscFunctionBeginUser;
  for (PetscInt k = 0; k < 3 * nen; k++) x[k] = RefNodes(t)[k] + 0.01 * Uniform(-1, 1);
  PetscCall(PetscTime(&t0));
  for (PetscInt c = 0; c < ncalls; c++) {
    x[0] += 1e-9;
    PetscCall(CmsElemSolidMatrices(t, x, &mat, K, M, &vol));
    sink += K[0] + M[0];
  }
  PetscCall(PetscTime(&t1));
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "  %-6s Ke+Me %.2f us/element%s\n", CmsElemTypeNames[t], 1e6 * (t1 - t0) / ncalls, sink == 0 ? " (?)" : ""));
  PetscFunctionReturn(PETSC_SUCCESS);
}

int main(int argc, char **argv)
{
  char      dir[PETSC_MAX_PATH_LEN] = "";
  PetscBool set;

  PetscCall(PetscInitialize(&argc, &argv, NULL, "Unit tests of the solid element kernels.\n"));
  PetscCall(PetscOptionsGetString(NULL, NULL, "-data_dir", dir, sizeof(dir), &set));
  if (!set) {
    const char *meshes = getenv("FLEXCMS_MESHES");
    PetscCheck(meshes, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "give -data_dir or set FLEXCMS_MESHES");
    PetscCall(PetscSNPrintf(dir, sizeof(dir), "%s/../tests/data/elements", meshes));
  }
  PetscCall(TestQuadrature());
  PetscCall(TestGmshTypes());
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "element checks (ratios relative to lambda_max / exact values):\n"));
  for (PetscInt t = 0; t <= CMS_ELEM_WEDGE6; t++) {
    PetscCall(TestShapes((CmsElemType)t));
    PetscCall(TestElementType((CmsElemType)t));
  }
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "error paths:\n"));
  PetscCall(TestErrors());
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "gmsh meshes (%s):\n", dir));
  PetscCall(TestGmsh(dir));
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "summary per type: max zero-mode ratio, min 7th-eigenvalue ratio, max rigid residual, max exact patch error, max inertia error, max entry error vs textbook (affine)\n"));
  for (PetscInt t = 0; t <= CMS_ELEM_WEDGE6; t++) PetscCall(PetscPrintf(PETSC_COMM_SELF, "  %-6s %.1e %.1e %.1e %.1e %.1e %.1e\n", CmsElemTypeNames[t], (double)stats[t].zero_ratio, (double)stats[t].gap_ratio, (double)stats[t].rigid_res, (double)stats[t].patch_err, (double)stats[t].mass_err, (double)stats[t].entry_err));
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "timing:\n"));
  for (PetscInt t = 0; t <= CMS_ELEM_WEDGE6; t++) PetscCall(Timing((CmsElemType)t));
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "%s: %d failure(s)\n", nfail ? "FAILED" : "PASSED", nfail));
  PetscCall(PetscFinalize());
  return nfail ? 1 : 0;
}
