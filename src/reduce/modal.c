/* Standard modal reduction (eqs. 9-13): the lowest normal modes of the free or supported model.
   A free part has zero-frequency modes and a singular K, so the factorization is of K - sigma M
   with a small negative shift sigma (never of K itself). */
#include "flexcms.h"

/* sigma = -shift_rel * mean_j(K_jj / M_jj): the mean diagonal ratio is of the order of the
   highest eigenvalue of the mesh, so the shifted matrix is safely positive definite while the
   shift stays far below the elastic eigenvalues of interest. */
PetscErrorCode CmsReductionAutoShift(CmsReduction red, PetscReal *sigma)
{
  Vec                dk, dm;
  const PetscScalar *k, *m;
  PetscInt           n, N;
  PetscReal          s = 0;
  PetscInt           nm = 0;

  PetscFunctionBeginUser;
  PetscCall(MatCreateVecs(red->K, &dk, NULL));
  PetscCall(VecDuplicate(dk, &dm));
  PetscCall(MatGetDiagonal(red->K, dk));
  PetscCall(MatGetDiagonal(red->M, dm));
  PetscCall(VecGetLocalSize(dk, &n));
  PetscCall(VecGetSize(dk, &N));
  PetscCall(VecGetArrayRead(dk, &k));
  PetscCall(VecGetArrayRead(dm, &m));
  for (PetscInt i = 0; i < n; i++) {
    PetscCheck(PetscRealPart(m[i]) >= 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "mass matrix has a negative diagonal entry at equation %" PetscInt_FMT, i);
    if (PetscRealPart(m[i]) == 0) continue; /* massless: RBE3 multipliers and reference nodes */
    s += PetscRealPart(k[i]) / PetscRealPart(m[i]);
    nm++;
  }
  PetscCall(VecRestoreArrayRead(dk, &k));
  PetscCall(VecRestoreArrayRead(dm, &m));
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, &s, 1, MPIU_REAL, MPIU_SUM, red->comm));
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, &nm, 1, MPIU_INT, MPI_SUM, red->comm));
  PetscCheck(nm > 0, red->comm, PETSC_ERR_USER_INPUT, "the mass matrix has no positive diagonal entry (of %" PetscInt_FMT " equations)", N);
  *sigma = -red->shift_rel * s / nm;
  PetscCall(VecDestroy(&dk));
  PetscCall(VecDestroy(&dm));
  PetscFunctionReturn(0);
}

/* A = K - sigma M and its factorization. */
PetscErrorCode CmsReductionFactorAt(CmsReduction red, PetscReal sigma, CmsTimer *timer, Mat *A, CmsFactor *f)
{
  PetscInt N;

  PetscFunctionBeginUser;
  PetscCall(MatGetSize(red->K, &N, NULL));
  PetscCall(CmsMatShifted(red->K, red->M, sigma, A));
  PetscCall(CmsFactorCreate(*A, "factor_", red->nlag, timer, f));
  PetscCall(CmsProgress(red->comm, "factorization of K - sigma M (%" PetscInt_FMT " DOF, sigma = %g): %.2f s", N, (double)sigma, f->times.total));
  PetscFunctionReturn(0);
}

/* The one factorization of A = K - sigma M with the automatic shift (modal, cc). */
PetscErrorCode CmsReductionFactorShifted(CmsReduction red, CmsTimer *timer, Mat *A, CmsFactor *f)
{
  PetscFunctionBeginUser;
  PetscCall(CmsReductionAutoShift(red, &red->shift));
  PetscCall(CmsReductionFactorAt(red, red->shift, timer, A, f));
  PetscFunctionReturn(0);
}

/* The rigid-body modes of a free (or partly supported) part are not searched by the eigensolver:
   they are the geometric motions that K annihilates (exact, and independent of the partition),
   deflated from the shifted eigenproblem, which then finds the elastic modes only. Zero modes
   beyond them (declared mechanisms) are still found by the eigensolver. */
static PetscErrorCode BuildModal(CmsReduction red, CmsTimer *timer)
{
  MPI_Comm       comm = red->comm;
  Mat            A, Phir = NULL;
  CmsFactor      f;
  CmsEigenResult eig;
  PetscInt       N, n, nm = red->nmodes, nrig = 0, neig;
  PetscReal      sigma = 0;
  Vec           *defl = NULL;

  PetscFunctionBeginUser;
  PetscCall(MatGetSize(red->K, &N, NULL));
  PetscCall(MatGetLocalSize(red->K, &n, NULL));
  PetscCall(CmsReductionModesBelowFmax(red, red->K, red->M, 0, &nm));
  PetscCheck(nm > 0, comm, PETSC_ERR_USER_INPUT, "-cms_method modal needs -cms_nmodes > 0");
  PetscCheck(nm < N, comm, PETSC_ERR_USER_INPUT, "-cms_nmodes %" PetscInt_FMT " must be less than the %" PetscInt_FMT " free DOF", nm, N);
  PetscCall(CmsReductionFactorShifted(red, timer, &A, &f));
  sigma = red->shift;

  PetscCall(CmsStagePush(timer, CMS_STAGE_EIGEN));
  PetscCall(CmsReductionRigidModes(red, &Phir, &nrig));
  nrig = PetscMin(nrig, nm);
  neig = nm - nrig;
  if (nrig) {
    PetscCall(CmsDenseColumnsToVecs(Phir, nrig, &defl));
  }
  PetscCall(PetscMemzero(&eig, sizeof(eig)));
  if (neig) {
    PetscCall(CmsEigenSolve(&f, red->M, sigma, neig, nrig, defl, red->eig_prefix, &eig));
    PetscCall(CmsReductionCheckFmax(red, &eig));
    PetscCall(CmsBasisFixSigns(eig.V, red->sign_w, NULL));
  }
  PetscCall(CmsStagePop(timer));

  PetscCall(CmsReductionRecordRaw(red, 0, nm, nrig, neig ? &eig : NULL, &f.times));
  for (PetscInt j = 0; j < nrig; j++) red->raw_kind[j] = CMS_RAW_RIGID; /* lambda 0, residual 0 */
  PetscCall(MatDestroy(&red->T));
  PetscCall(MatCreateDense(comm, n, PETSC_DECIDE, N, nm, NULL, &red->T));
  {
    Mat dst;
    if (nrig) {
      Mat src;
      PetscCall(MatDenseGetSubMatrix(Phir, PETSC_DECIDE, PETSC_DECIDE, 0, nrig, &src));
      PetscCall(MatDenseGetSubMatrix(red->T, PETSC_DECIDE, PETSC_DECIDE, 0, nrig, &dst));
      PetscCall(MatCopy(src, dst, SAME_NONZERO_PATTERN));
      PetscCall(MatDenseRestoreSubMatrix(red->T, &dst));
      PetscCall(MatDenseRestoreSubMatrix(Phir, &src));
    }
    if (neig) {
      PetscCall(MatDenseGetSubMatrix(red->T, PETSC_DECIDE, PETSC_DECIDE, nrig, nm, &dst));
      PetscCall(MatCopy(eig.V, dst, SAME_NONZERO_PATTERN));
      PetscCall(MatDenseRestoreSubMatrix(red->T, &dst));
    }
  }
  PetscCall(PetscObjectSetName((PetscObject)red->T, "cms_basis"));
  if (!neig) red->eig_its = 0;
  for (PetscInt j = 0; j < nrig; j++) PetscCall(VecDestroy(&defl[j]));
  PetscCall(PetscFree(defl));
  PetscCall(MatDestroy(&Phir));
  PetscCall(CmsEigenResultDestroy(&eig));
  PetscCall(CmsFactorDestroy(&f));
  PetscCall(MatDestroy(&A));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsReductionCreate_Modal(CmsReduction red)
{
  PetscFunctionBeginUser;
  red->build      = BuildModal;
  red->eig_prefix = "free_";
  PetscFunctionReturn(0);
}
