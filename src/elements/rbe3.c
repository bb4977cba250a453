/* RBE3 interpolation spiders: the weighted least-squares rigid fit that defines the reference
   node's motion from its group's nodes, and the element faces used for tributary-area weights. */
#include "cms_element.h"
#include <petscblaslapack.h>

PetscErrorCode CmsElemRbe3FitComponents(PetscInt n, const PetscReal x[], const PetscReal w[], const PetscReal xs[3], const char what[], PetscReal Ainv[36], PetscReal *wsum, PetscReal *radius)
{
  static const char *const comp[3] = {"x", "y", "z"};
  PetscReal                s[3] = {0, 0, 0}, c[3] = {0, 0, 0}, J[9] = {0}, Ac[36] = {0}, ev[3], work[64];
  PetscBLASInt             six = 6, three = 3, lwork = 64, info, ipiv[6];

  PetscFunctionBeginUser;
  for (PetscInt d = 0; d < n; d++)
    for (PetscInt k = 0; k < 3; k++) {
      PetscCheck(w[3 * d + k] >= 0 && PetscIsNormalReal(w[3 * d + k] + 1), PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "RBE3 spider %s: negative or invalid weight at its node %" PetscInt_FMT, what, d);
      s[k] += w[3 * d + k];
      c[k] += w[3 * d + k] * x[3 * d + k];
    }
  PetscCheck(s[0] > 0 || s[1] > 0 || s[2] > 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "RBE3 spider %s: the weights of its %" PetscInt_FMT " nodes sum to zero", what, n);
  for (PetscInt k = 0; k < 3; k++) PetscCheck(s[k] > 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "RBE3 spider %s: the weights of its %" PetscInt_FMT " nodes in component %s sum to zero, so that translation of the reference node is undefined", what, n, comp[k]);
  for (PetscInt k = 0; k < 3; k++) c[k] /= s[k];
  /* A about p: sum_d B_d^T W_d B_d with B_d = [I, -R_d], R_d = [r_d]x, W_d = diag(w_d):
     [W, -W R; R W, R^T W R] (R^T = -R); with W = w I: [w I, -w R; w R, w (|r|^2 I - r r^T)] */
  for (PetscInt pass = 0; pass < 2; pass++) {
    const PetscReal *p = pass ? xs : c;
    PetscReal       *A = pass ? Ainv : Ac;
    for (PetscInt k = 0; k < 36; k++) A[k] = 0;
    for (PetscInt d = 0; d < n; d++) {
      const PetscReal *wd   = &w[3 * d];
      const PetscReal  r[3] = {x[3 * d] - p[0], x[3 * d + 1] - p[1], x[3 * d + 2] - p[2]};
      const PetscReal  R[9] = {0, -r[2], r[1], r[2], 0, -r[0], -r[1], r[0], 0};
      for (PetscInt i = 0; i < 3; i++) {
        A[6 * i + i] += wd[i];
        for (PetscInt j = 0; j < 3; j++) {
          PetscReal rwr = 0;
          for (PetscInt k = 0; k < 3; k++) rwr += R[3 * k + i] * wd[k] * R[3 * k + j];
          A[6 * i + 3 + j] -= wd[i] * R[3 * i + j];
          A[6 * (3 + i) + j] += R[3 * i + j] * wd[j];
          A[6 * (3 + i) + 3 + j] += rwr;
        }
      }
    }
  }
  /* rotational stiffness of the fit with the translations free: the Schur complement
     J = A_rr - A_rt A_tt^{-1} A_tr about the weighted centroid (A_tt = diag(s)); with equal
     weights per node it is sum_d w_d (|r_d|^2 I - r_d r_d^T) there. Singular iff the weighted
     components leave a rotation undetermined (collinear nodes). */
  for (PetscInt i = 0; i < 3; i++)
    for (PetscInt j = 0; j < 3; j++) {
      J[3 * i + j] = Ac[6 * (3 + i) + 3 + j];
      for (PetscInt k = 0; k < 3; k++) J[3 * i + j] -= Ac[6 * (3 + i) + k] * Ac[6 * k + 3 + j] / s[k];
    }
  *wsum   = (s[0] + s[1] + s[2]) / 3;
  *radius = PetscSqrtReal(PetscMax(0.5 * (J[0] + J[4] + J[8]) / *wsum, 0));
  LAPACKsyev_("N", "U", &three, J, &three, ev, work, &lwork, &info);
  PetscCheck(!info && ev[2] > 0 && ev[0] > 1e-10 * ev[2], PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "RBE3 spider %s: its %" PetscInt_FMT " weighted node(s) are collinear, so the rotation of the reference node (the weighted average) is undefined; use a group that spans a surface", what, n);
  LAPACKgetrf_(&six, &six, Ainv, &six, ipiv, &info);
  PetscCheck(!info, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "RBE3 spider %s: the rigid fit of its nodes is singular", what);
  LAPACKgetri_(&six, Ainv, &six, ipiv, work, &lwork, &info);
  PetscCheck(!info, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "RBE3 spider %s: the rigid fit of its nodes is singular", what);
  /* A is symmetric: (A^{-1})^T = A^{-1}, so the column-major result is the row-major inverse */
  PetscFunctionReturn(0);
}

PetscErrorCode CmsElemRbe3Fit(PetscInt n, const PetscReal x[], const PetscReal w[], const PetscReal xs[3], const char what[], PetscReal Ainv[36], PetscReal *wsum, PetscReal *radius)
{
  PetscReal     *w3;
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(3 * PetscMax(n, 1), &w3));
  for (PetscInt d = 0; d < n; d++) w3[3 * d] = w3[3 * d + 1] = w3[3 * d + 2] = w[d];
  ierr = CmsElemRbe3FitComponents(n, x, w3, xs, what, Ainv, wsum, radius);
  PetscCall(PetscFree(w3));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

void CmsElemRbe3CouplingComponents(const PetscReal Ainv[36], const PetscReal w[3], const PetscReal r[3], PetscReal C[18])
{
  const PetscReal R[9] = {0, -r[2], r[1], r[2], 0, -r[0], -r[1], r[0], 0};

  /* C = Ainv B^T W: C_kc = w_c (Ainv_kc + sum_j Ainv_k,3+j R_jc) */
  for (PetscInt k = 0; k < 6; k++)
    for (PetscInt c = 0; c < 3; c++) {
      PetscReal v = Ainv[6 * k + c];
      for (PetscInt j = 0; j < 3; j++) v += Ainv[6 * k + 3 + j] * R[3 * j + c];
      C[3 * k + c] = w[c] * v;
    }
}

void CmsElemRbe3Coupling(const PetscReal Ainv[36], PetscReal w, const PetscReal r[3], PetscReal C[18])
{
  const PetscReal w3[3] = {w, w, w};
  CmsElemRbe3CouplingComponents(Ainv, w3, r, C);
}

PetscErrorCode CmsElemFaces(CmsElemType type, PetscInt *nfaces, PetscInt ncorner[6], PetscInt nfn[6], PetscInt fnodes[6][8])
{
  static const PetscInt tet[4][3] = {
    {0, 2, 1},
    {0, 1, 3},
    {0, 3, 2},
    {1, 2, 3}
  };
  static const PetscInt hex[6][4] = {
    {0, 3, 2, 1},
    {4, 5, 6, 7},
    {0, 1, 5, 4},
    {1, 2, 6, 5},
    {2, 3, 7, 6},
    {3, 0, 4, 7}
  };
  static const PetscInt wedge[5][4] = {
    {0, 2, 1, -1},
    {3, 4, 5, -1},
    {0, 1, 4, 3},
    {1, 2, 5, 4},
    {2, 0, 3, 5}
  };
  const PetscReal *xi;
  PetscInt         nen = CmsElemNumNodes(type), ncv;

  PetscFunctionBeginUser;
  switch (type) {
  case CMS_ELEM_TET4:
  case CMS_ELEM_TET10:
    *nfaces = 4;
    ncv     = 4;
    for (PetscInt f = 0; f < 4; f++) {
      ncorner[f] = 3;
      for (PetscInt k = 0; k < 3; k++) fnodes[f][k] = tet[f][k];
    }
    break;
  case CMS_ELEM_HEX8:
  case CMS_ELEM_HEX20:
    *nfaces = 6;
    ncv     = 8;
    for (PetscInt f = 0; f < 6; f++) {
      ncorner[f] = 4;
      for (PetscInt k = 0; k < 4; k++) fnodes[f][k] = hex[f][k];
    }
    break;
  case CMS_ELEM_WEDGE6:
    *nfaces = 5;
    ncv     = 6;
    for (PetscInt f = 0; f < 5; f++) {
      ncorner[f] = f < 2 ? 3 : 4;
      for (PetscInt k = 0; k < ncorner[f]; k++) fnodes[f][k] = wedge[f][k];
    }
    break;
  default:
    SETERRQ(PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "element type %d has no solid faces", (int)type);
  }
  /* mid-edge nodes: the reference midpoint of two corners of the face (consecutive in the ring) */
  PetscCall(CmsElemReferenceNodes(type, &xi));
  for (PetscInt f = 0; f < *nfaces; f++) {
    nfn[f] = ncorner[f];
    for (PetscInt m = ncv; m < nen; m++)
      for (PetscInt k = 0; k < ncorner[f]; k++) {
        PetscInt  a = fnodes[f][k], b = fnodes[f][(k + 1) % ncorner[f]];
        PetscBool mid = PETSC_TRUE;
        for (PetscInt j = 0; j < 3; j++) mid = (PetscBool)(mid && PetscAbsReal(xi[3 * m + j] - 0.5 * (xi[3 * a + j] + xi[3 * b + j])) < 1e-12);
        if (mid) fnodes[f][nfn[f]++] = m;
      }
  }
  PetscFunctionReturn(0);
}
