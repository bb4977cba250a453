/* Unit tests of the RBE3 kernels (src/elements/rbe3.c): the weighted least-squares rigid fit
   that defines a reference node's motion, on an irregular, non-planar set of nodes with random
   positive weights and a reference point away from the nodes:
   - a rigid motion (t, theta) of the nodes gives exactly (t, theta) at the reference point;
   - a uniform stretch u = eps (x - x0) gives, at the weighted centroid, the weighted average
     translation eps (c - x0) and no rotation;
   - the couplings sum to the weighted-average rows: sum_d C_d = [I; 0] at the weighted centroid;
   - collinear nodes and zero weights are rejected (the reference rotation is undefined);
   - with a weight per node and translation component (some 0) a rigid motion is still
     reproduced exactly, equal component weights give the scalar fit, and a component without
     any weight is rejected;
   - the element faces: every face of tet4/tet10/hex8/hex20/wedge6 has 3/6/4/8/3-or-4 nodes, all
     on the face's plane in reference coordinates. */
#include <petscsys.h>
#include "cms_element.h"

#include "cms_check.h"

/* q = sum_d C_d u_d */
static void Apply(PetscInt n, const PetscReal x[], const PetscReal w[], const PetscReal xs[3], const PetscReal Ainv[36], const PetscReal u[], PetscReal q[6])
{
  for (PetscInt k = 0; k < 6; k++) q[k] = 0;
  for (PetscInt d = 0; d < n; d++) {
    const PetscReal r[3] = {x[3 * d] - xs[0], x[3 * d + 1] - xs[1], x[3 * d + 2] - xs[2]};
    PetscReal       C[18];
    CmsElemRbe3Coupling(Ainv, w[d], r, C);
    for (PetscInt k = 0; k < 6; k++)
      for (PetscInt c = 0; c < 3; c++) q[k] += C[3 * k + c] * u[3 * d + c];
  }
}

static PetscReal Rand(unsigned *s)
{
  *s = *s * 1103515245u + 12345u;
  return ((*s >> 8) & 0xFFFF) / 65536.0;
}

int main(int argc, char **argv)
{
  enum { N = 57 };
  PetscReal x[3 * N], w[N], u[3 * N], Ainv[36], q[6], wsum, radius, c[3] = {0, 0, 0};
  unsigned  seed = 12345u;

  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  /* a curved patch (part of a cylinder surface, like a bolt-hole seat) with random weights */
  for (PetscInt d = 0; d < N; d++) {
    PetscReal t = 2.5 * Rand(&seed), z = 0.03 * Rand(&seed);
    x[3 * d]     = 0.4 + 0.01 * PetscCosReal(t);
    x[3 * d + 1] = -0.2 + 0.01 * PetscSinReal(t);
    x[3 * d + 2] = 0.1 + z;
    w[d]         = 0.1 + Rand(&seed);
  }
  {
    const PetscReal xs[3] = {0.43, -0.18, 0.07}; /* away from the nodes */
    const PetscReal t[3] = {0.3, -0.7, 1.1}, th[3] = {2.0, -1.5, 0.5};
    PetscCall(CmsElemRbe3Fit(N, x, w, xs, "patch", Ainv, &wsum, &radius));
    for (PetscInt d = 0; d < N; d++) {
      const PetscReal r[3] = {x[3 * d] - xs[0], x[3 * d + 1] - xs[1], x[3 * d + 2] - xs[2]};
      u[3 * d]     = t[0] + th[1] * r[2] - th[2] * r[1];
      u[3 * d + 1] = t[1] + th[2] * r[0] - th[0] * r[2];
      u[3 * d + 2] = t[2] + th[0] * r[1] - th[1] * r[0];
    }
    Apply(N, x, w, xs, Ainv, u, q);
    for (PetscInt k = 0; k < 6; k++) {
      PetscReal ref = k < 3 ? t[k] : th[k - 3];
      /* O(1) values through a fit of condition ~ (1/radius)^2 ~ 1e4: 1e-9 is round-off with margin */
      CHECK(PetscAbsReal(q[k] - ref) < 1e-9 * (1 + PetscAbsReal(ref)), "rigid motion: component %d is %.15g, expected %.15g", (int)k, (double)q[k], (double)ref);
    }
  }
  /* a weight per node and component (some components 0, as a Nastran Ci of 13 or 2): the fit
     still reproduces a rigid motion exactly, and equal component weights give the scalar fit */
  {
    const PetscReal xs[3] = {0.43, -0.18, 0.07};
    const PetscReal t[3] = {-0.4, 0.9, 0.2}, th[3] = {-1.0, 0.5, 2.5};
    PetscReal       w3[3 * N], A3[36], A1[36], ws3, rad3, q3[6] = {0};
    for (PetscInt d = 0; d < N; d++)
      for (PetscInt k = 0; k < 3; k++) w3[3 * d + k] = (d + k) % 3 ? 0.1 + Rand(&seed) : 0.0;
    PetscCall(CmsElemRbe3FitComponents(N, x, w3, xs, "patch", A3, &ws3, &rad3));
    for (PetscInt d = 0; d < N; d++) {
      const PetscReal r[3] = {x[3 * d] - xs[0], x[3 * d + 1] - xs[1], x[3 * d + 2] - xs[2]};
      PetscReal       ud[3], C[18];
      ud[0] = t[0] + th[1] * r[2] - th[2] * r[1];
      ud[1] = t[1] + th[2] * r[0] - th[0] * r[2];
      ud[2] = t[2] + th[0] * r[1] - th[1] * r[0];
      CmsElemRbe3CouplingComponents(A3, &w3[3 * d], r, C);
      for (PetscInt k = 0; k < 6; k++)
        for (PetscInt j = 0; j < 3; j++) q3[k] += C[3 * k + j] * ud[j];
    }
    for (PetscInt k = 0; k < 6; k++) {
      PetscReal ref = k < 3 ? t[k] : th[k - 3];
      CHECK(PetscAbsReal(q3[k] - ref) < 1e-9 * (1 + PetscAbsReal(ref)), "component weights, rigid motion: component %d is %.15g, expected %.15g", (int)k, (double)q3[k], (double)ref);
    }
    for (PetscInt d = 0; d < N; d++) w3[3 * d] = w3[3 * d + 1] = w3[3 * d + 2] = w[d];
    PetscCall(CmsElemRbe3FitComponents(N, x, w3, xs, "patch", A3, &ws3, &rad3));
    PetscCall(CmsElemRbe3Fit(N, x, w, xs, "patch", A1, &wsum, &radius));
    for (PetscInt k = 0; k < 36; k++) CHECK(A3[k] == A1[k], "equal component weights: A^-1 entry %d differs from the scalar fit", (int)k);
    /* a component without weight leaves its translation undefined: an input error */
    for (PetscInt d = 0; d < N; d++) w3[3 * d + 2] = 0;
    PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
    CHECK(CmsElemRbe3FitComponents(N, x, w3, xs, "patch", A3, &ws3, &rad3) == PETSC_ERR_USER_INPUT, "no weight in z: expected PETSC_ERR_USER_INPUT");
    PetscCall(PetscPopErrorHandler());
  }
  /* uniform stretch at the weighted centroid */
  for (PetscInt d = 0; d < N; d++)
    for (PetscInt k = 0; k < 3; k++) c[k] += w[d] * x[3 * d + k];
  for (PetscInt k = 0; k < 3; k++) c[k] /= wsum;
  {
    const PetscReal eps = 1e-3, x0[3] = {0.1, 0.2, -0.3};
    PetscReal       avg[3] = {0, 0, 0}, C[18], S[18] = {0};
    PetscCall(CmsElemRbe3Fit(N, x, w, c, "patch", Ainv, &wsum, &radius));
    for (PetscInt d = 0; d < N; d++)
      for (PetscInt k = 0; k < 3; k++) {
        u[3 * d + k] = eps * (x[3 * d + k] - x0[k]);
        avg[k] += w[d] * u[3 * d + k] / wsum;
      }
    Apply(N, x, w, c, Ainv, u, q);
    for (PetscInt k = 0; k < 3; k++) CHECK(PetscAbsReal(q[k] - avg[k]) < 1e-12, "stretch: translation %d is %.15g, weighted average %.15g", (int)k, (double)q[k], (double)avg[k]);
    for (PetscInt k = 3; k < 6; k++) CHECK(PetscAbsReal(q[k]) < 1e-10 * eps, "stretch: rotation %d is %g, expected 0", (int)k, (double)q[k]);
    for (PetscInt d = 0; d < N; d++) {
      const PetscReal r[3] = {x[3 * d] - c[0], x[3 * d + 1] - c[1], x[3 * d + 2] - c[2]};
      CmsElemRbe3Coupling(Ainv, w[d], r, C);
      for (PetscInt k = 0; k < 18; k++) S[k] += C[k];
    }
    for (PetscInt k = 0; k < 6; k++)
      for (PetscInt j = 0; j < 3; j++) CHECK(PetscAbsReal(S[3 * k + j] - (k == j ? 1.0 : 0.0)) < 1e-10, "sum of couplings [%d][%d] = %g", (int)k, (int)j, (double)S[3 * k + j]);
  }
  /* error paths: collinear nodes, zero weights */
  {
    PetscReal      xl[9] = {0, 0, 0, 1, 1, 1, 2, 2, 2}, wl[3] = {1, 2, 3}, w0[N] = {0}, xs[3] = {0, 0, 1};
    PetscErrorCode ierr;
    PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
    ierr = CmsElemRbe3Fit(3, xl, wl, xs, "line", Ainv, &wsum, &radius);
    CHECK(ierr == PETSC_ERR_USER_INPUT, "collinear nodes: error %d, expected PETSC_ERR_USER_INPUT", (int)ierr);
    ierr = CmsElemRbe3Fit(N, x, w0, xs, "zero", Ainv, &wsum, &radius);
    CHECK(ierr == PETSC_ERR_USER_INPUT, "zero weights: error %d, expected PETSC_ERR_USER_INPUT", (int)ierr);
    PetscCall(PetscPopErrorHandler());
  }
  /* faces */
  {
    const CmsElemType types[5] = {CMS_ELEM_TET4, CMS_ELEM_TET10, CMS_ELEM_HEX8, CMS_ELEM_HEX20, CMS_ELEM_WEDGE6};
    const PetscInt    nquad[5] = {0, 0, 6, 6, 3}, quadratic[5] = {0, 1, 0, 1, 0};
    for (PetscInt t = 0; t < 5; t++) {
      PetscInt         nf, nc[6], nfn[6], fn[6][8], nq = 0;
      const PetscReal *xi;
      PetscCall(CmsElemFaces(types[t], &nf, nc, nfn, fn));
      PetscCall(CmsElemReferenceNodes(types[t], &xi));
      for (PetscInt f = 0; f < nf; f++) {
        PetscReal n[3], a[3], b[3];
        nq += nc[f] == 4;
        CHECK(nfn[f] == (quadratic[t] ? 2 : 1) * nc[f], "%s face %d: %d nodes", CmsElemTypeNames[types[t]], (int)f, (int)nfn[f]);
        for (PetscInt k = 0; k < 3; k++) {
          a[k] = xi[3 * fn[f][1] + k] - xi[3 * fn[f][0] + k];
          b[k] = xi[3 * fn[f][2] + k] - xi[3 * fn[f][0] + k];
        }
        n[0] = a[1] * b[2] - a[2] * b[1];
        n[1] = a[2] * b[0] - a[0] * b[2];
        n[2] = a[0] * b[1] - a[1] * b[0];
        for (PetscInt k = 3; k < nfn[f]; k++) {
          PetscReal dot = 0;
          for (PetscInt j = 0; j < 3; j++) dot += n[j] * (xi[3 * fn[f][k] + j] - xi[3 * fn[f][0] + j]);
          CHECK(PetscAbsReal(dot) < 1e-12, "%s face %d: node %d off the face plane", CmsElemTypeNames[types[t]], (int)f, (int)fn[f][k]);
        }
      }
      CHECK(nq == nquad[t], "%s: %d quadrilateral faces, expected %d", CmsElemTypeNames[types[t]], (int)nq, (int)nquad[t]);
    }
  }
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "test_rbe3_fit: %s (%d failures)\n", nfail ? "FAILED" : "passed", nfail));
  PetscCall(PetscFinalize());
  return nfail ? 1 : 0;
}
