/* The rigid-body modes of a free (or partly supported) part from its geometric motions. */
#include "flexcms/private/reduceimpl.h"
#include <petscblaslapack.h>

/* Geometric motions whose scaled M-Gram eigenvalue is below this fraction of the largest are
   dependent (a part with fewer than 3 non-collinear nodes, or one whose DOF do not carry every
   motion). */
#define RIGID_INDEPENDENT_RTOL 1e-12

/* Rigid-body modes: the combinations of the geometric motions R that K annihilates, checked by
   ||K phi|| <= rigid_check_tol ||K||_inf ||phi||, M-orthonormal. A supported part has none (or
   fewer than 6). */
PetscErrorCode CmsReductionRigidModes(CmsReduction red, PetscReal check_tol, Mat *Phir, PetscInt *nrig)
{
  Mat       MR, Rt, KRt;
  PetscReal G[36], s[6], dg[6], Kr[36], mu[6], knorm, W[36], V[36], smax = 0, *acc;
  PetscInt  k = 0, nr = 0, n;

  PetscFunctionBeginUser;
  *Phir = NULL;
  *nrig = 0;
  if (!red->R) PetscFunctionReturn(0);
  PetscCall(MatGetLocalSize(red->R, &n, NULL));
  PetscCall(CmsMatMatMult(red->M, red->R, MAT_INITIAL_MATRIX, &MR));
  PetscCall(CmsDenseLocalGram(red->R, MR, G));
  PetscCall(MatDestroy(&MR));
  /* The translations have unit entries and the rotations entries of the size L of the part: G's
     diagonal is (m, m, m, ~m L^2, ...). Its eigenvalues are compared after the diagonal scaling
     D = diag(G)^{-1/2}, so that the test of independence does not depend on the unit of length
     (unscaled, a drop tolerance on eig(G) removes the translations of a large part and the
     rotations of a small one). W = D U S^{-1/2} from D G D = U S U^T: W^T G W = I. */
  for (PetscInt j = 0; j < 6; j++) dg[j] = G[j + 6 * j] > 0 ? 1.0 / PetscSqrtReal(G[j + 6 * j]) : 0.0;
  for (PetscInt j = 0; j < 6; j++)
    for (PetscInt i = 0; i < 6; i++) G[i + 6 * j] *= dg[i] * dg[j];
  {
    PetscBLASInt six = 6, lwork = 36, info;
    PetscReal    work[36];
    LAPACKsyev_("V", "U", &six, G, &six, s, work, &lwork, &info);
    PetscCheck(!info, PETSC_COMM_SELF, PETSC_ERR_LIB, "dsyev failed");
  }
  for (PetscInt j = 0; j < 6; j++) smax = PetscMax(smax, s[j]);
  for (PetscInt j = 0; j < 6; j++)
    if (s[j] > RIGID_INDEPENDENT_RTOL * smax) {
      for (PetscInt i = 0; i < 6; i++) W[i + 6 * k] = dg[i] * G[i + 6 * j] / PetscSqrtReal(s[j]);
      k++;
    }
  /* Rt = R W: M-orthonormal geometric motions */
  PetscCall(MatCreateDense(PetscObjectComm((PetscObject)red), n, PETSC_DECIDE, PETSC_DETERMINE, k, NULL, &Rt));
  PetscCall(MatZeroEntries(Rt));
  {
    Mat Rk;
    PetscCall(MatDenseGetSubMatrix(red->R, PETSC_DECIDE, PETSC_DECIDE, 0, 6, &Rk));
    PetscCall(CmsDenseAddProduct(Rt, 0.0, 1.0, Rk, W));
    PetscCall(MatDenseRestoreSubMatrix(red->R, &Rk));
  }
  PetscCall(CmsMatMatMult(red->K, Rt, MAT_INITIAL_MATRIX, &KRt));
  PetscCall(CmsDenseLocalGram(Rt, KRt, Kr));
  {
    PetscBLASInt bk = (PetscBLASInt)k, lwork = 36, info;
    PetscReal    work[36];
    if (k) {
      LAPACKsyev_("V", "U", &bk, Kr, &bk, mu, work, &lwork, &info);
      PetscCheck(!info, PETSC_COMM_SELF, PETSC_ERR_LIB, "dsyev failed on the rigid motions' stiffness (info %d)", (int)info);
    }
  }
  /* ||K Rt v|| for each eigenvector v of Rt^T K Rt (||Rt v||_M = 1; ||Rt v||_2 measured too) */
  PetscCall(PetscCalloc1(2 * PetscMax(k, 1), &acc));
  {
    Mat KV, V0;
    PetscCall(MatCreateDense(PetscObjectComm((PetscObject)red), n, PETSC_DECIDE, PETSC_DETERMINE, k, NULL, &KV));
    PetscCall(MatCreateDense(PetscObjectComm((PetscObject)red), n, PETSC_DECIDE, PETSC_DETERMINE, k, NULL, &V0));
    PetscCall(CmsDenseAddProduct(KV, 0.0, 1.0, KRt, Kr));
    PetscCall(CmsDenseAddProduct(V0, 0.0, 1.0, Rt, Kr));
    PetscCall(MatGetColumnNorms(KV, NORM_2, acc));
    PetscCall(MatGetColumnNorms(V0, NORM_2, acc + k));
    PetscCall(MatNorm(red->K, NORM_INFINITY, &knorm));
    for (PetscInt j = 0; j < k; j++)
      /* K phi small against ||K||, and a Rayleigh quotient that is zero against the shift (the
         threshold of the rigid classification): the first test alone accepts e.g. a rotation
         about the clamped end of a slender beam, whose energy sits in one element */
      if (acc[j] <= check_tol * knorm * acc[k + j] && (red->shift == 0 || mu[j] <= 1e-6 * PetscAbsReal(red->shift))) {
        for (PetscInt i = 0; i < k; i++) V[i + k * nr] = Kr[i + k * j];
        nr++;
      }
    PetscCall(MatDestroy(&KV));
    if (nr) {
      PetscCall(MatCreateDense(PetscObjectComm((PetscObject)red), n, PETSC_DECIDE, PETSC_DETERMINE, nr, NULL, Phir));
      PetscCall(CmsDenseAddProduct(*Phir, 0.0, 1.0, Rt, V));
    }
    PetscCall(MatDestroy(&V0));
  }
  PetscCall(CmsProgress(PetscObjectComm((PetscObject)red), "rigid-body modes: %" PetscInt_FMT " of the 6 geometric motions are in the null space of K", nr));
  PetscCall(PetscFree(acc));
  PetscCall(MatDestroy(&KRt));
  PetscCall(MatDestroy(&Rt));
  *nrig = nr;
  PetscFunctionReturn(0);
}

